//! Timing of the shell verifier (`certificate::bnb`).
//!
//! Candidates made without the search: the E0 invariant ellipsoid of least `|e2|` extent on the
//! straight box `μ = M_v = 0.6`, `M_ω = 0`, `M_σ = 0.02`, scaled by `1/1.1`, `α` halved,
//! `γ_b = 1.2`; the same `V` written in the 10 × 10 quartic basis (plus `10⁻³ Σ m²` over the six
//! quadratic monomials `m`); and the E0 ellipsoid of the `M_σ = 0.05` box, which the
//! verifier refutes (a counterexample) — the quadratic breaks on the true dynamics there.
//! For each: verdict, cells, certified margin, sampled max of ψ, time of the shell proof and
//! of the sublevel bounds. Then, per committed shell certificate (`certificates/shell-*.json`):
//! the verifier's cells and certified margin, the time of the shell proof on the stated region,
//! and the time of the full `verify` (`slipcert::verify`: P ⪰ 0 exactly, faces, shell, sound
//! bounds), each the median of `--runs N` runs (default 3).
//! Run: `cargo run --release --example bench_shell_verify [--runs N] [--committed-only]`
//! (`RAYON_NUM_THREADS=1` for the single-core figure).

use slipcert::certificate::basis::{Basis, ShellCandidate};
use slipcert::certificate::bnb::{
    sublevel_bounds, verify_shell, verify_shell_in_region, BnbOptions,
};
use slipcert::certificate::ellipsoid::{search, EllipsoidSearch, Objective};
use slipcert::certificate::format::CertificateFile;
use slipcert::certificate::verify::verify;
use slipcert::embedding::e0_vertices;
use slipcert::model::{Gains, ParamBox};
use std::time::Instant;

fn e0_candidate(m_sigma: f64) -> ShellCandidate {
    let gains = Gains::PAPER;
    let pbox = ParamBox::new(0.6, 0.6, 0.0, m_sigma).expect("valid box");
    let verts = e0_vertices(&gains, &pbox);
    let EllipsoidSearch::Found(sol) =
        search(&verts, pbox.delta(), Objective::component(1), 24).expect("solver")
    else {
        panic!("no E0 ellipsoid")
    };
    let mut p = vec![0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            p[i * 3 + j] = 0.5 * (sol.p[(i, j)] + sol.p[(j, i)]) / 1.1;
        }
    }
    ShellCandidate {
        basis: Basis::Quadratic,
        p,
        alpha: 0.5 * sol.alpha,
        gamma_b: 1.2,
        gains,
        pbox,
    }
}

fn quartic(c: &ShellCandidate) -> ShellCandidate {
    let n = 10;
    let mut p = vec![0.0; n * n];
    for i in 0..3 {
        for j in 0..3 {
            p[(i + 1) * n + (j + 1)] = c.p[i * 3 + j];
        }
    }
    for k in 4..n {
        p[k * n + k] = 1e-3;
    }
    ShellCandidate {
        basis: Basis::Quartic,
        p,
        ..c.clone()
    }
}

fn run(name: &str, c: &ShellCandidate) {
    let opts = BnbOptions::default();
    let t = Instant::now();
    let rep = verify_shell(c, &opts).expect("valid candidate");
    let t_shell = t.elapsed().as_secs_f64();
    print!(
        "{name:<28} {:<14} cells {:>8} (face {:>5})  margin {:>11.3e}  sampled max {:>11.3e}  shell {:>7.3} s",
        rep.verdict.name(),
        rep.cells,
        rep.region_cells,
        rep.margin,
        rep.sampled_max,
        t_shell
    );
    if let Some(r) = rep.region {
        let t = Instant::now();
        let b = sublevel_bounds(
            c.basis,
            &c.p,
            &r,
            1.0,
            opts.bound_tolerance,
            opts.bound_max_cells,
        );
        println!(
            "  bounds {:>7.3} s ({} cells): radius {:.5}, |e_i| ≤ {:.5?}",
            t.elapsed().as_secs_f64(),
            b.cells,
            b.radius,
            b.component_bounds
        );
    } else {
        println!();
    }
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// Per committed shell certificate: cells, margin, shell-proof time, full verify time.
fn committed(runs: usize) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/certificates");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("certificates/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("shell-") && n.ends_with(".json"))
        })
        .collect();
    files.sort();
    for path in files {
        let text = std::fs::read_to_string(&path).expect("readable");
        let file = CertificateFile::from_json(&text).expect("a certificate file");
        for cert in &file.certificates {
            let Some(s) = cert.shell_claims() else {
                continue;
            };
            let cand = ShellCandidate {
                basis: s.basis,
                p: s.p.iter().flatten().copied().collect(),
                alpha: s.alpha,
                gamma_b: s.gamma_b,
                gains: Gains::new(cert.gains.k1, cert.gains.k2, cert.gains.k3).expect("gains"),
                pbox: ParamBox::new(
                    cert.param_box.mu,
                    cert.param_box.m_v,
                    cert.param_box.m_omega,
                    cert.param_box.m_sigma,
                )
                .expect("box"),
            };
            // the limits verify uses for this certificate's stated proof
            let opts = BnbOptions {
                max_cells: s.proof.verify_max_cells,
                bound_max_cells: s.proof.verify_max_cells,
                bound_tolerance: s.proof.bound_tolerance,
                max_counterexamples: 1,
                ..BnbOptions::default()
            };
            let mut shell_t = Vec::new();
            let mut verify_t = Vec::new();
            let mut last = None;
            let mut valid = true;
            for _ in 0..runs.max(1) {
                let t = Instant::now();
                let rep = verify_shell_in_region(&cand, &s.region, &opts).expect("valid");
                shell_t.push(t.elapsed().as_secs_f64());
                last = Some(rep);
                let t = Instant::now();
                valid &= verify(cert).expect("well-formed").is_valid();
                verify_t.push(t.elapsed().as_secs_f64());
            }
            let rep = last.expect("one run");
            println!(
                "{:<52} {:<9} {:<8} cells {:>8} (faces {:>6})  margin {:>10.3e}  shell {:>6.2} s  verify {:>6.2} s{}",
                path.file_name().and_then(|n| n.to_str()).unwrap_or("?"),
                s.basis.name(),
                rep.verdict.name(),
                rep.cells,
                rep.region_cells,
                rep.margin,
                median(shell_t),
                median(verify_t),
                if valid { "" } else { "  VERIFY FAILED" }
            );
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs = args
        .iter()
        .position(|a| a == "--runs")
        .map_or(3, |i| args[i + 1].parse().expect("--runs N"));
    println!("threads: {}", rayon::current_num_threads());
    if !args.iter().any(|a| a == "--committed-only") {
        synthetic();
    }
    println!("committed shell certificates (median of {runs} runs):");
    committed(runs);
}

fn synthetic() {
    let q02 = e0_candidate(0.02);
    run("quadratic, Mσ = 0.02", &q02);
    run("quartic 10×10, Mσ = 0.02", &quartic(&q02));
    let q05 = e0_candidate(0.05);
    run("quadratic, Mσ = 0.05", &q05);
    run("quartic 10×10, Mσ = 0.05", &quartic(&q05));
}
