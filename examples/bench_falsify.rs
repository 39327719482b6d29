//! Benchmark of the falsifier (not a test): N trajectories (default 1,000) of 200 s against
//! the E0 ellipsoid of the straight box v_ref = 0.6, M_σ = 0.1, on rayon's global pool (all
//! cores; `RAYON_NUM_THREADS=2` to pin two). Prints the wall time, the integrator work per
//! adversary kind, and the tightness found.
//!
//! Run: `cargo run --release --example bench_falsify [N] [CERT.json]`.

use std::collections::BTreeMap;
use std::time::Instant;

use slipcert::analysis::falsify::{falsify, FalsifyConfig};
use slipcert::certificate::format::CertificateFile;
use slipcert::model::Gains;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args
        .next()
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000)
        .max(1);
    let path = args
        .next()
        .unwrap_or_else(|| "certificates/e0-both-straight-v0.6-msigma0.1.json".into());
    let text = std::fs::read_to_string(&path).expect("read the certificate file");
    let file = CertificateFile::from_json(&text).expect("a certificate file");
    let cert = file
        .certificates
        .iter()
        .find(|c| c.method() == "ellipsoid")
        .unwrap_or(&file.certificates[0]);
    let g = cert.guarantee();
    let gains = Gains::new(cert.gains.k1, cert.gains.k2, cert.gains.k3).expect("valid gains");
    let cfg = FalsifyConfig {
        trials: n,
        ..FalsifyConfig::default()
    };
    println!(
        "slipcert falsify benchmark: {n} trajectories of {} s, {} certificate ({}), {} threads, rtol = atol = {:e}",
        cfg.t_end,
        g.method,
        path,
        rayon::current_num_threads(),
        cfg.options.rtol
    );
    let t0 = Instant::now();
    let rep = falsify(&gains, &g, &cfg, &|| {}).expect("valid input");
    let wall = t0.elapsed().as_secs_f64();
    let mut work: BTreeMap<String, (usize, u64, u64, usize)> = BTreeMap::new();
    for r in &rep.trials {
        let w = work.entry(r.trial.adversary.kind()).or_default();
        w.0 += 1;
        w.1 += r.stats.accepted;
        w.2 += r.stats.rhs_evaluations;
        w.3 += r.segments;
    }
    println!(
        "{:<22} {:>7} {:>12} {:>14} {:>12}",
        "adversary", "trials", "steps/traj", "rhs evals/traj", "segments/traj"
    );
    for (k, (c, s, e, seg)) in &work {
        let c = *c as f64;
        println!(
            "{k:<22} {c:>7} {:>12.0} {:>14.0} {:>12.0}",
            *s as f64 / c,
            *e as f64 / c,
            *seg as f64 / c
        );
    }
    println!(
        "wall time {wall:.3} s for {n} trajectories: {:.2} ms per trajectory, {:.2} ms per trajectory per thread",
        wall * 1e3 / n as f64,
        wall * 1e3 * rayon::current_num_threads() as f64 / n as f64
    );
    if let (Some(f), Some(b)) = (rep.found_norm, g.norm_bound) {
        println!(
            "largest late |e| = {:.6} (trial {}, {}), certified {:.6}, ratio {:.4}",
            f.value,
            f.trial,
            rep.trials[f.trial].trial.adversary.describe(),
            b,
            b / f.value
        );
    }
    for k in &rep.by_kind {
        println!(
            "  {:<22} late |e| {:.6}  |e_i| [{:.6}, {:.6}, {:.6}]",
            k.kind, k.late_max_norm, k.late_max_abs[0], k.late_max_abs[1], k.late_max_abs[2]
        );
    }
    println!("verdict: {:?}", rep.verdict);
}
