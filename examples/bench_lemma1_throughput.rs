//! Throughput of E0 Lemma 1 certificates (not a test): 1,000 distinct, deterministic
//! (gains, box) pairs, each one full [`certify`] as the library exposes it — the SDPs by
//! Clarabel, back-off, the exact rational check that makes it a certificate — and
//! its JSON text, spread over rayon's threads. (The search is one SDP, the largest ρ in closed
//! form through a power cone; the existence SDP and κ search run only when it does not
//! yield a certificate.) Prints certificates per second (median of the
//! runs) and how the outcomes split. Target: ≥ 300 certificates/s on 2 cores.
//!
//! The set: gains k1 ∈ [0.5, 2], k2 ∈ [10, 40], k3 ∈ [0.5, 2] and boxes μ ∈ [0.05, 0.3],
//! M_v ∈ [μ + 0.2, 1.1], M_ω ∈ [0, 0.7], M_σ ∈ [0.02, 0.4], on a low-discrepancy
//! (additive-recurrence) sequence, so every run certifies the same 1,000 problems.
//!
//! Run: `cargo run --release --example bench_lemma1_throughput [-- --n 1000 --runs 5]`;
//! `-- --stages` prints per-stage times on one thread; `-- --dump FILE` writes one line per
//! problem (index, outcome, certified ρ, `delta_max`, `u_b`, back-off, solves) to compare the
//! quality of two versions of the search.

use std::time::Instant;

use rayon::prelude::*;
use slipcert::{certify, Gains, Lemma1Config, Lemma1Outcome, ParamBox};

/// The `i`-th point of the additive recurrence with the `d`-dimensional golden ratio
/// (Roberts' R_d sequence): well spread and deterministic.
fn rd(i: usize, d: usize) -> Vec<f64> {
    // the unique positive root of x^(d+1) = x + 1
    let mut g = 2.0f64;
    for _ in 0..60 {
        g = (1.0 + g).powf(1.0 / (d as f64 + 1.0));
    }
    (1..=d)
        .map(|k| (0.5 + (i as f64 + 1.0) / g.powi(k as i32)).fract())
        .collect()
}

fn lerp(lo: f64, hi: f64, t: f64) -> f64 {
    lo + (hi - lo) * t
}

fn problems(n: usize) -> Vec<(Gains, ParamBox)> {
    (0..n)
        .map(|i| {
            let u = rd(i, 7);
            let gains = Gains::new(
                lerp(0.5, 2.0, u[0]),
                lerp(10.0, 40.0, u[1]),
                lerp(0.5, 2.0, u[2]),
            )
            .expect("valid gains");
            let mu = lerp(0.05, 0.3, u[3]);
            let pbox = ParamBox::new(
                mu,
                lerp(mu + 0.2, 1.1, u[4]),
                lerp(0.0, 0.7, u[5]),
                lerp(0.02, 0.4, u[6]),
            )
            .expect("valid box");
            (gains, pbox)
        })
        .collect()
}

#[derive(Default, Clone, Copy)]
struct Tally {
    certified: usize,
    no_cqlf: usize,
    inconclusive: usize,
    bytes: usize,
    solves: u64,
}

fn run(set: &[(Gains, ParamBox)], cfg: &Lemma1Config) -> Tally {
    set.par_iter()
        .map(|(g, b)| {
            let mut t = Tally::default();
            match certify(g, b, cfg).expect("valid input") {
                Lemma1Outcome::Certified(c) => {
                    t.certified = 1;
                    t.solves = u64::from(c.solver.solves);
                    t.bytes = c.to_json().len();
                }
                Lemma1Outcome::NoCertificate(no) => {
                    t.no_cqlf = 1;
                    t.bytes = no.certificate.to_json().len();
                }
                _ => t.inconclusive = 1,
            }
            t
        })
        .reduce(Tally::default, |a, b| Tally {
            certified: a.certified + b.certified,
            no_cqlf: a.no_cqlf + b.no_cqlf,
            inconclusive: a.inconclusive + b.inconclusive,
            bytes: a.bytes + b.bytes,
            solves: a.solves + b.solves,
        })
}

fn arg(name: &str, default: usize) -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map_or(default, |v| v.parse().expect("a count"))
}

/// Seconds of CPU (user + system) this process has used so far, all threads (Linux
/// `/proc/self/stat`; `None` elsewhere).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the fields after the parenthesized command name; utime and stime are 14 and 15
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ, 100 on Linux
}

/// One thread, stage by stage: the search (vertices and the one-shot SDP of
/// [`slipcert::certificate::lemma1::optimal_rho`]), the whole `certify` (so back-off + exact
/// check, and the rare fallback, are the difference), `verify` alone and the JSON text alone.
fn stages(set: &[(Gains, ParamBox)], cfg: &Lemma1Config) {
    use slipcert::certificate::lemma1::optimal_rho;
    use slipcert::embedding::VertexModel;
    let time = |f: &mut dyn FnMut()| {
        let t = Instant::now();
        f();
        t.elapsed().as_secs_f64() / set.len() as f64 * 1e3
    };
    let search = time(&mut || {
        for (g, b) in set {
            let v = VertexModel::E0.build(g, b).unwrap().vertices;
            std::hint::black_box(optimal_rho(&v).unwrap());
        }
    });
    let certs: Vec<_> = set
        .iter()
        .filter_map(|(g, b)| match certify(g, b, cfg).unwrap() {
            Lemma1Outcome::Certified(c) => Some(c),
            _ => None,
        })
        .collect();
    let whole = time(&mut || {
        for (g, b) in set {
            std::hint::black_box(certify(g, b, cfg).unwrap());
        }
    });
    let check = time(&mut || {
        for c in &certs {
            std::hint::black_box(slipcert::verify(c).unwrap());
        }
    });
    let json = time(&mut || {
        for c in &certs {
            std::hint::black_box(c.to_json());
        }
    });
    let mut backoffs: Vec<(String, usize)> = Vec::new();
    for c in &certs {
        let m = format!("{:e}", c.lemma1_claims().unwrap().margins.backoff);
        match backoffs.iter_mut().find(|(k, _)| *k == m) {
            Some(e) => e.1 += 1,
            None => backoffs.push((m, 1)),
        }
    }
    println!("back-off margins used: {backoffs:?}");
    println!(
        "per problem, one thread: one-shot SDP {search:.2} ms, whole certify {whole:.2} ms \
         (back-off + exact check + fallbacks {:.2} ms), verify alone {check:.2} ms, JSON {json:.3} ms",
        whole - search
    );
}

/// One tab-separated line per problem: index, outcome, ρ, `delta_max`, `u_b` (empty when not
/// admissible), back-off margin and SDP solves of the certificate.
fn dump(set: &[(Gains, ParamBox)], cfg: &Lemma1Config, path: &str) {
    use std::fmt::Write;
    let lines: Vec<String> = set
        .par_iter()
        .enumerate()
        .map(
            |(i, (g, b))| match certify(g, b, cfg).expect("valid input") {
                Lemma1Outcome::Certified(c) => {
                    let l = c.lemma1_claims().expect("a Lemma 1 certificate");
                    format!(
                        "{i}\tcertified\t{:e}\t{:e}\t{}\t{:e}\t{}",
                        l.rho,
                        l.delta_max,
                        l.u_b.map_or(String::new(), |u| format!("{u:e}")),
                        l.margins.backoff,
                        c.solver.solves
                    )
                }
                Lemma1Outcome::NoCertificate(_) => format!("{i}\tno_cqlf"),
                _ => format!("{i}\tinconclusive"),
            },
        )
        .collect();
    let mut out = String::from("i\toutcome\trho\tdelta_max\tu_b\tbackoff\tsolves\n");
    for l in lines {
        writeln!(out, "{l}").expect("writing to a String");
    }
    std::fs::write(path, out).expect("writable dump file");
}

fn main() {
    let n = arg("--n", 1000);
    let runs = arg("--runs", 5).max(1);
    let set = problems(n);
    let cfg = Lemma1Config {
        record_time: false,
        ..Lemma1Config::default()
    };
    let args: Vec<String> = std::env::args().collect();
    if let Some(path) = args
        .iter()
        .position(|a| a == "--dump")
        .and_then(|i| args.get(i + 1))
    {
        dump(&set, &cfg, path);
        return;
    }
    if std::env::args().any(|a| a == "--stages") {
        stages(&set, &cfg);
        return;
    }
    println!(
        "E0 Lemma 1 throughput: {n} distinct (gains, box) pairs, full certify + JSON, {} threads",
        rayon::current_num_threads()
    );
    let threads = rayon::current_num_threads() as f64;
    let mut rates = Vec::new();
    let mut cpu_rates = Vec::new();
    let mut tally = Tally::default();
    for r in 0..runs {
        let c0 = cpu_seconds();
        let t = Instant::now();
        tally = run(&set, &cfg);
        let dt = t.elapsed().as_secs_f64();
        let cpu = c0.zip(cpu_seconds()).map(|(a, b)| b - a);
        let rate = tally.certified as f64 / dt;
        // what the same CPU time gives on `threads` otherwise idle cores
        let cpu_rate = cpu.map(|c| tally.certified as f64 / c * threads);
        println!(
            "  run {}: {dt:.3} s wall, {:.0} certificates/s ({:.0} outcomes/s); CPU {} s{}",
            r + 1,
            rate,
            n as f64 / dt,
            cpu.map_or("?".into(), |c| format!("{c:.2}")),
            cpu_rate.map_or(String::new(), |c| format!(
                " = {c:.0} certificates/s on {threads} idle cores"
            ))
        );
        rates.push(rate);
        cpu_rates.extend(cpu_rate);
    }
    rates.sort_by(f64::total_cmp);
    cpu_rates.sort_by(f64::total_cmp);
    println!(
        "outcomes: {} certified ({:.1} SDP solves each on average), {} proofs that no CQLF exists, {} inconclusive; {} bytes of JSON",
        tally.certified,
        tally.solves as f64 / tally.certified.max(1) as f64,
        tally.no_cqlf,
        tally.inconclusive,
        tally.bytes
    );
    println!(
        "median {:.0} certificates/s (min {:.0}, max {:.0}; target >= 300 on 2 cores)",
        rates[rates.len() / 2],
        rates[0],
        rates[rates.len() - 1]
    );
    if !cpu_rates.is_empty() {
        println!(
            "median by CPU time: {:.0} certificates/s on {threads} idle cores (min {:.0}, max {:.0})",
            cpu_rates[cpu_rates.len() / 2],
            cpu_rates[0],
            cpu_rates[cpu_rates.len() - 1]
        );
    }
}
