//! Benchmark of the stability map (not a test): a 100 × 100 `(v_ref, σ)` map on every core —
//! the forward equilibrium and its eigenvalues at each point, the boundary bisected per column,
//! the paper's five operating points simulated (800 s at 1e−12) — min/median of N runs, then the
//! whole `slipcert stability-map` process. Target: ≤ 2 s on 2 cores.
//!
//! Run: `cargo run --release --example bench_stability_map [N]` (after `cargo build --release`
//! for the process timing).

use std::time::{Duration, Instant};

use slipcert::analysis::stability::{stability_map, MapConfig};
use slipcert::Gains;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(10)
        .max(1);
    let cfg = MapConfig::default();
    println!(
        "stability map {} x {} (v_ref {}..{}, sigma {}..{}), {} threads, {n} runs",
        cfg.v_ref.n,
        cfg.sigma.n,
        cfg.v_ref.lo,
        cfg.v_ref.hi,
        cfg.sigma.lo,
        cfg.sigma.hi,
        rayon::current_num_threads()
    );
    let mut times: Vec<Duration> = Vec::with_capacity(n);
    let mut boundary = 0;
    for _ in 0..n {
        let t = Instant::now();
        let m = stability_map(&Gains::PAPER, &cfg, &|| {}).expect("default map is valid");
        times.push(t.elapsed());
        boundary = m.boundary.len();
    }
    times.sort();
    println!(
        "library: {:.1} ms min, {:.1} ms median ({} boundary points)",
        times[0].as_secs_f64() * 1e3,
        times[n / 2].as_secs_f64() * 1e3,
        boundary
    );
    let exe = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release/slipcert");
    if exe.exists() {
        let mut p: Vec<Duration> = Vec::with_capacity(n);
        for _ in 0..n {
            let t = Instant::now();
            let out = std::process::Command::new(&exe)
                .args(["stability-map", "--quiet", "--json"])
                .output()
                .expect("run slipcert");
            assert!(out.status.success());
            p.push(t.elapsed());
        }
        p.sort();
        println!(
            "slipcert stability-map --json (whole process): {:.1} ms min, {:.1} ms median",
            p[0].as_secs_f64() * 1e3,
            p[n / 2].as_secs_f64() * 1e3
        );
    } else {
        println!("(build target/release/slipcert for the process timing)");
    }
}
