//! Benchmark of the built-in simulator (not a test): one 800 s scenario (II) at
//! rtol = atol = 1e−12, min/median over N runs with steps and RHS evaluations, then all five.
//!
//! Run: `cargo run --release --example bench_sim [N]`.

use std::time::{Duration, Instant};

use slipcert::sim::{simulate, Sampling, Scenario};

fn time_runs(
    s: Scenario,
    n: usize,
    sampling: &Sampling,
) -> (Duration, Duration, slipcert::sim::SimResult) {
    let cfg = s.config();
    let mut times = Vec::with_capacity(n);
    let mut last = None;
    for _ in 0..n {
        let t = Instant::now();
        let r = simulate(&cfg, sampling).expect("paper scenario is valid");
        times.push(t.elapsed());
        last = Some(r);
    }
    times.sort();
    (times[0], times[n / 2], last.expect("n >= 1"))
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(50)
        .max(1);
    let window_only = Sampling::default();
    println!("slipcert simulator benchmark: {n} runs each, rtol = atol = 1e-12, t_end = 800 s");
    println!(
        "window [770, 800] sampled every {} s",
        window_only.window_step
    );
    println!(
        "{:<4} {:>10} {:>10} {:>8} {:>8} {:>10} {:>9}  e(800) / note",
        "sim", "min", "median", "steps", "rejected", "rhs evals", "segments"
    );
    for s in Scenario::ALL {
        let (min, med, r) = time_runs(s, n, &window_only);
        println!(
            "{:<4} {:>8.3}ms {:>8.3}ms {:>8} {:>8} {:>10} {:>9}  [{:.3e}, {:.3e}, {:.3e}]{}",
            s.name(),
            min.as_secs_f64() * 1e3,
            med.as_secs_f64() * 1e3,
            r.stats.steps,
            r.stats.rejected,
            r.stats.rhs_evaluations,
            r.segments,
            r.final_error[0],
            r.final_error[1],
            r.final_error[2],
            r.diverged
                .as_ref()
                .map(|d| format!("  diverged: {d}"))
                .unwrap_or_default()
        );
    }
    let coarse = Sampling {
        window_step: 1e-2,
        ..Sampling::default()
    };
    let (min, med, _) = time_runs(Scenario::II, n, &coarse);
    println!(
        "II with the window sampled every 10 ms instead of 1 ms: min {:.3} ms, median {:.3} ms",
        min.as_secs_f64() * 1e3,
        med.as_secs_f64() * 1e3
    );
    let with_output = Sampling {
        output_step: Some(0.05),
        ..Sampling::default()
    };
    let (min, med, r) = time_runs(Scenario::II, n, &with_output);
    println!(
        "II with a 0.05 s output grid ({} samples): min {:.3} ms, median {:.3} ms",
        r.samples.len(),
        min.as_secs_f64() * 1e3,
        med.as_secs_f64() * 1e3
    );
}
