//! The homotopy search of `shell::continuation` on the paper's boxes, every reported
//! candidate proven by the rigorous verifier `bnb::verify_shell`. Per target: basis, α, γ_b,
//! `M_σ` reached, sound `‖e‖` and component bounds of `{V ≤ 1}` (`bnb::sublevel_bounds`),
//! the verifier's cells / margin / time, and the search time.
//!
//! `cargo run --release --example shell_search [--case NAME] [--trace] [--shrink N]
//!  [--rays N] [--lift] [--lift-at M] [--target M] [--no-active-set] [--out DIR]
//!  [--rho R] [--margin M] [--alpha-factors a,b,…] [--max-solves N] [--no-guards]`
//! (the last five set the `ContinuationOptions` fields of the same names)
//!
//! Per case: (1) the quadratic homotopy from the E1 seed to the target `M_σ` (or to
//! `--lift-at M`); (2) that V lifted into the quartic basis (with `--lift`, `--lift-at`, or on
//! reaching a case with a bound target) and shrunk `--shrink N` rounds (towards the case's
//! bound target at the target box; before the target box only with `--lift-at`); (3) if the
//! target is not reached, the quartic homotopy to it; (4) at the target box, `--shrink N`
//! rounds towards the case's bound. (Measured and dropped: shrinking at every box of the
//! homotopy — a V shrunk to its margin leaves no room for the next step: the 0.6 m/s line
//! stalled at M_σ ≈ 0.13 that way; lifting early, at M_σ = 0.01 on the (18) box, stalled at 0.017.)
//! (cases: line0.6, II, V, paper18; `--target M`: the `M_σ` to reach instead of the case's;
//! `--out DIR`: export the last proven candidate of each case as a certificate file
//! `DIR/shell-<basis>-<box>-msigma<M_σ>.json`, with no wall-clock field, so the search and the
//! file are reproducible; `--no-active-set`: every sampled row in every SDP.)

use slipcert::certificate::bnb::sublevel_bounds;
use slipcert::certificate::format::{CertificateFile, Claims};
use slipcert::certificate::shell::continuation::{
    continuation, e1_seed, lift, prove, shrink, ContinuationOptions, ContinuationResult, Proven,
};
use slipcert::certificate::shell::{export, ShellExport};

use slipcert::certificate::basis::Basis;
use slipcert::model::{Gains, ParamBox};
use std::time::Instant;

/// name, seed box (E1 certifies it), target M_σ, whether to shrink the bound there, target
/// bound, steady state to contain (straight line: (v, σ)).
#[derive(Clone, Copy)]
struct Case {
    name: &'static str,
    seed_box: ParamBox,
    target: f64,
    target_bound: f64,
    steady: Option<(f64, f64)>,
    /// the box's part of the certificate file name
    file_box: &'static str,
}

/// Exports `p` (the verifier re-proves it, `verify` re-checks the written file) into `dir`.
fn write_certificate(case: &Case, p: &Proven, dir: &str, opts: &ContinuationOptions) {
    let c = &p.candidate;
    let t = Instant::now();
    match export(c, &opts.bnb) {
        Ok(ShellExport::Certified(mut cert)) => {
            if let Claims::Shell(s) = &mut cert.claims {
                s.proof.time_s = None;
            }
            let name = format!(
                "{dir}/shell-{}-{}-msigma{}.json",
                c.basis.name(),
                case.file_box,
                c.pbox.m_sigma()
            );
            let file = CertificateFile {
                certificates: vec![*cert],
            };
            std::fs::write(&name, file.to_json()).expect("write the certificate");
            println!(
                "{:8} written {name} (export {:.1} s)",
                case.name,
                t.elapsed().as_secs_f64()
            );
        }
        Ok(other) => println!("{:8} export failed: {other:?}", case.name),
        Err(e) => println!("{:8} export error: {e}", case.name),
    }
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
    let mut target: Option<f64> = None;
    let mut lift_at: Option<f64> = None;
    let mut out_dir: Option<String> = None;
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
            "--target" => {
                target = Some(args[i + 1].parse().expect("--target M"));
                i += 1;
            }
            "--out" => {
                out_dir = Some(args[i + 1].clone());
                i += 1;
            }
            "--lift-at" => {
                lift_at = Some(args[i + 1].parse().expect("--lift-at M"));
                i += 1;
            }
            "--rho" => {
                opts.rho = args[i + 1].parse().expect("--rho R");
                i += 1;
            }
            "--margin" => {
                opts.margin = args[i + 1].parse().expect("--margin M");
                i += 1;
            }
            "--max-solves" => {
                opts.max_solves = args[i + 1].parse().expect("--max-solves N");
                i += 1;
            }
            "--alpha-factors" => {
                opts.alpha_factors = args[i + 1]
                    .split(',')
                    .map(|x| x.parse().expect("--alpha-factors a,b,c"))
                    .collect();
                i += 1;
            }
            "--no-guards" => opts.guards = false,
            "--no-active-set" => opts.active_set = false,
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
            file_box: "straight-v0.6",
        },
        Case {
            name: "II",
            seed_box: ParamBox::new(0.6, 0.6, 0.0, 0.05).unwrap(),
            target: 0.1,
            target_bound: 0.54,
            steady: Some((0.6, 0.1)),
            file_box: "straight-v0.6",
        },
        Case {
            name: "V",
            seed_box: ParamBox::new(0.3, 0.3, 0.0, 0.1).unwrap(),
            target: 0.5,
            target_bound: 2.0,
            steady: Some((0.3, 0.5)),
            file_box: "straight-v0.3",
        },
        Case {
            name: "paper18",
            seed_box: ParamBox::new(0.1, 0.1 + 0.3 * pi, 0.7, 0.002).unwrap(),
            target: 0.05,
            target_bound: f64::INFINITY,
            steady: None,
            file_box: "paper-box",
        },
    ];
    for case in &cases {
        if only.as_deref().is_some_and(|o| o != case.name) {
            continue;
        }
        let t0 = Instant::now();
        let case = &Case {
            target: target.unwrap_or(case.target),
            ..*case
        };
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
        // phase 1: the quadratic to `lift_at` (or the target)
        let m1 = lift_at.map_or(case.target, |m| m.min(case.target));
        let res = match continuation(&start, m1, &opts) {
            Ok(r) => r,
            Err(e) => {
                println!("{:8} error: {e}", case.name);
                continue;
            }
        };
        report(case, &res, t0.elapsed().as_secs_f64());
        let mut last = res.best.clone();
        // phase 2: the same V in the quartic basis, shrunk (towards the case's bound when
        // this is the target box, else as far as `--shrink` rounds go)
        if lift_on_stall || lift_at.is_some() || (res.reached && case.target_bound.is_finite()) {
            if let Some(pq) = lift(&last.candidate, Basis::Quartic)
                .ok()
                .and_then(|q| prove(&q, &opts.bnb).ok().flatten())
            {
                last = pq;
            }
        }
        let at_target = last.candidate.pbox.m_sigma() >= case.target;
        if shrink_rounds > 0
            && last.candidate.basis != Basis::Quadratic
            && (at_target || lift_at.is_some())
        {
            let tb = if at_target { case.target_bound } else { 0.0 };
            if tb.is_finite() {
                match shrink(&last, tb, shrink_rounds, &opts) {
                    Ok(r) => {
                        report(case, &r, t0.elapsed().as_secs_f64());
                        last = r.best;
                    }
                    Err(e) => println!("{:8} shrink error: {e}", case.name),
                }
            }
        }
        // phase 3: the quartic homotopy to the target, reshaping at every box
        if !at_target && last.candidate.basis != Basis::Quadratic {
            match continuation(&last, case.target, &opts) {
                Ok(r) => {
                    report(case, &r, t0.elapsed().as_secs_f64());
                    last = r.best;
                }
                Err(e) => println!("{:8} error: {e}", case.name),
            }
            // phase 4: at the target box, shrink towards the case's bound
            let reached = last.candidate.pbox.m_sigma() >= case.target;
            if reached && shrink_rounds > 0 && case.target_bound.is_finite() {
                match shrink(&last, case.target_bound, shrink_rounds, &opts) {
                    Ok(r) => {
                        report(case, &r, t0.elapsed().as_secs_f64());
                        last = r.best;
                    }
                    Err(e) => println!("{:8} shrink error: {e}", case.name),
                }
            }
        }
        if let Some(dir) = &out_dir {
            write_certificate(case, &last, dir, &opts);
        }
    }
}
