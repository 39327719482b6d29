//! The homotopy search of `shell::continuation` on the paper's boxes, every reported
//! candidate proven by the rigorous verifier `bnb::verify_shell`. Per target: basis, α, γ_b,
//! `M_σ` reached, sound `‖e‖` and component bounds of `{V ≤ 1}` (`bnb::sublevel_bounds`),
//! the verifier's cells / margin / time, and the search time.
//!
//! `cargo run --release --example shell_search [--case NAME] [--trace] [--shrink N]
//!  [--rays N] [--lift]`
//! (`--lift`: when the quadratic class stalls, lift into the quartic basis and continue)   (cases: line0.6, II, V, paper18)

use slipcert::certificate::shell::bnb::sublevel_bounds;
use slipcert::certificate::shell::continuation::{
    continuation, e1_seed, lift, prove, shrink, ContinuationOptions, ContinuationResult, Proven,
};
use slipcert::certificate::shell::Basis;
use slipcert::model::{Gains, ParamBox};
use std::time::Instant;

/// name, seed box (E1 certifies it), target M_σ, whether to shrink the bound there, target
/// bound, steady state to contain (straight line: (v, σ)).
struct Case {
    name: &'static str,
    seed_box: ParamBox,
    target: f64,
    target_bound: f64,
    steady: Option<(f64, f64)>,
}

fn report(case: &Case, res: &ContinuationResult, t: f64) {
    let c = &res.best.candidate;
    let rep = &res.best.report;
    let r = rep.region.expect("proven candidates have a region");
    let b = sublevel_bounds(c.basis, &c.p, &r, 1.0, 1e-3, 400_000);
    let contains = case.steady.map(|(v, s)| {
        match slipcert::analysis::equilibrium::straight_line(&Gains::PAPER, v, s) {
            Ok(eq) => (0..3).all(|i| eq.e[i].abs() <= b.component_bounds[i]),
            Err(_) => false,
        }
    });
    println!(
        "{:8} {:9} alpha {:.4} gamma_b {:.4} M_sigma {:.4}/{:.4} {} |e| <= {:.4} comps [{:.4}, {:.4}, {:.4}]{} cells {} margin {:.2e} verify {:.2} s search {:.1} s ({} SDPs; {})",
        case.name,
        c.basis.name(),
        c.alpha,
        c.gamma_b,
        c.pbox.m_sigma(),
        case.target,
        if res.reached { "reached" } else { "NOT reached" },
        b.radius,
        b.component_bounds[0],
        b.component_bounds[1],
        b.component_bounds[2],
        match contains {
            Some(true) => " (contains e*)",
            Some(false) => " (MISSES e*)",
            None => "",
        },
        rep.cells,
        rep.margin,
        rep.time_s,
        t,
        res.solves,
        res.reason
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut opts = ContinuationOptions::default();
    let mut only: Option<String> = None;
    let mut shrink_rounds = 8;
    let mut lift_on_stall = false;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--case" => {
                only = Some(args[i + 1].clone());
                i += 1;
            }
            "--shrink" => {
                shrink_rounds = args[i + 1].parse().expect("--shrink N");
                i += 1;
            }
            "--rays" => {
                opts.rays = args[i + 1].parse().expect("--rays N");
                i += 1;
            }
            "--lift" => lift_on_stall = true,
            "--trace" => opts.progress = Some(|s| eprintln!("  {s:?}")),
            s => panic!("unknown argument {s}"),
        }
        i += 1;
    }
    let gains = Gains::PAPER;
    let pi = std::f64::consts::PI;
    let cases = [
        Case {
            name: "line0.6",
            seed_box: ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap(),
            target: 0.2,
            target_bound: f64::INFINITY,
            steady: None,
        },
        Case {
            name: "II",
            seed_box: ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap(),
            target: 0.1,
            target_bound: 0.54,
            steady: Some((0.6, 0.1)),
        },
        Case {
            name: "V",
            seed_box: ParamBox::new(0.3, 0.3, 0.0, 0.1).unwrap(),
            target: 0.5,
            target_bound: 2.0,
            steady: Some((0.3, 0.5)),
        },
        Case {
            name: "paper18",
            seed_box: ParamBox::new(0.1, 0.1 + 0.3 * pi, 0.7, 0.002).unwrap(),
            target: 0.05,
            target_bound: f64::INFINITY,
            steady: None,
        },
    ];
    for case in &cases {
        if only.as_deref().is_some_and(|o| o != case.name) {
            continue;
        }
        let t0 = Instant::now();
        let seed = match e1_seed(&gains, &case.seed_box) {
            Ok(Some(s)) => s,
            Ok(None) => {
                println!("{:8} no E1 seed on the seed box", case.name);
                continue;
            }
            Err(e) => {
                println!("{:8} error: {e}", case.name);
                continue;
            }
        };
        let start: Proven = match prove(&seed, &opts.bnb) {
            Ok(Some(p)) => p,
            Ok(None) => {
                println!("{:8} the E1 seed was not proven by the verifier", case.name);
                continue;
            }
            Err(e) => {
                println!("{:8} error: {e}", case.name);
                continue;
            }
        };
        let res = match continuation(&start, case.target, &opts) {
            Ok(r) => r,
            Err(e) => {
                println!("{:8} error: {e}", case.name);
                continue;
            }
        };
        report(case, &res, t0.elapsed().as_secs_f64());
        let mut res = res;
        if !res.reached && lift_on_stall {
            // the quadratic class stalled: the same V in the quartic basis, continue there
            if let Ok(q) = lift(&res.best.candidate, Basis::Quartic) {
                if let Ok(Some(pq)) = prove(&q, &opts.bnb) {
                    match continuation(&pq, case.target, &opts) {
                        Ok(r) => {
                            report(case, &r, t0.elapsed().as_secs_f64());
                            res = r;
                        }
                        Err(e) => println!("{:8} error: {e}", case.name),
                    }
                }
            }
        }
        if res.reached && case.target_bound.is_finite() && shrink_rounds > 0 {
            match shrink(&res.best, case.target_bound, shrink_rounds, &opts) {
                Ok(r2) => report(case, &r2, t0.elapsed().as_secs_f64()),
                Err(e) => println!("{:8} shrink error: {e}", case.name),
            }
            // a richer class from the proven quadratic, then shrink again
            if let Ok(q) = lift(&res.best.candidate, Basis::Quartic) {
                if let Ok(Some(pq)) = prove(&q, &opts.bnb) {
                    if let Ok(r3) = shrink(&pq, case.target_bound, shrink_rounds, &opts) {
                        report(case, &r3, t0.elapsed().as_secs_f64());
                    }
                }
            }
        }
    }
}
