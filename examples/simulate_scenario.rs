//! Simulate the paper's scenarios and compare the steady state with its Table 2 — using only
//! the crate's public re-exports.
//!
//! Each scenario is the robot and reference of eqs. (2), (3) with the paper's gains, slip
//! profile and tolerances (docs/math.md §7), integrated for 800 s; the window statistics are
//! taken over `[770, 800]` s.
//! Run: `cargo run --release --example simulate_scenario`.

use slipcert::{simulate, Sampling, Scenario};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for scenario in Scenario::ALL {
        let cfg = scenario.config();
        let t = std::time::Instant::now();
        let res = simulate(&cfg, &Sampling::default())?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        print!(
            "{:>3}: t = {:.0} s, e(t) = [{:+.3e}, {:+.3e}, {:+.3e}]",
            scenario.name(),
            res.t_reached,
            res.final_error[0],
            res.final_error[1],
            res.final_error[2]
        );
        if let Some(w) = res.window {
            print!(", window max ‖e‖ = {:.3e}", w.max_norm);
        }
        if let Some(d) = &res.diverged {
            print!(", diverged: {d}");
        }
        println!(" ({} segments, {ms:.0} ms)", res.segments);
        println!("     paper: {:?}", scenario.paper_table2());
    }
    Ok(())
}
