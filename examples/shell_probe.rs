//! Continues a committed shell certificate's candidate (development): the fastest reproduction
//! of a frontier stall, and the bench of the options that might move it.
//!
//! `cargo run --release --example shell_probe -- FILE --target M [--gamma-b G] [--rho R]
//!  [--margin M] [--alpha-factors a,b,…] [--rays N] [--no-guards] [--step H] [--min-step H]
//!  [--max-solves N] [--bound-weight W] [--beta B] [--predictor X] [--cex-rounds N]
//!  [--points-per-ray N] [--margin-cap M] [--max-cex N] [--min-rho R] [--cex-shells K]
//!  [--cex-spread D] [--outer-guards a,b,…] [--outer-monotone] [--rays-from-minimum]
//!  [--lift BASIS] [--frontier-stage] [--out FILE] [--export-variants G:A,…]`
//!
//! FILE is a certificate file with one shell certificate; its `V`, α, γ_b, gains and box are
//! proven again by the verifier (with `--gamma-b G < γ_b` the same `V` on the thinner shell
//! `{1 ≤ V ≤ G}`, which the proof of the thicker one already covers) and continued in `M_σ`
//! towards `--target` with the search options given: a plan of one class from that start
//! (`NonlinearPlan::resume`), steps of `--step` in `M_σ` down to `--min-step` (no
//! seed-relative cap on the floor), a budget of `--max-solves` SDP solves.
//!
//! With `--frontier-stage` (and `--lift BASIS`) the class is the frontier's last instead (the
//! options of `NonlinearPlan::frontier`'s last class: the drift options, the predictor 1, steps
//! of 4.3 % of the start with a floor of half that, proofs held to `verify`'s cell cap), from
//! the file's `V` written in BASIS; of the flags above only those the drift options do not set
//! are kept (`--max-solves`, `--max-cex`, `--points-per-ray`, `--margin-cap`,
//! `--bound-weight`, `--min-rho`, `--cex-spread`, `--rays-from-minimum`, `--no-guards`).
//!
//! Prints every step (SDP status, verdict, times) and the result; `--out` exports the last
//! proven candidate.

use slipcert::certificate::basis::{Basis, ShellCandidate};
use slipcert::certificate::format::{CertificateFile, Claims, MAX_VERIFY_CELLS};
use slipcert::certificate::shell::seed::prove;
use slipcert::certificate::shell::transform::lift;
use slipcert::certificate::shell::{
    certify_nonlinear, export, Event, Guards, NonlinearOutcome, NonlinearPlan, RayOrigin,
    SearchOptions, ShellExport, StepFloor, StepSize, WalkStatus,
};
use std::time::Instant;

/// Prints one attempt, and where its counterexamples lie in the start's `V` and in `e`.
fn print_step(start: &ShellCandidate, s: &slipcert::certificate::shell::StepRecord) {
    eprintln!(
        "  M_σ {:.5} α {:.4} ρ {:.3} {} {:?} cells {} bound {:.4} sdp {:.1} s ({} rows, {} rounds) total {:.1} s",
        s.m_sigma, s.alpha, s.rho, s.sdp, s.verdict.map(|v| v.to_string()), s.cells, s.bound,
        s.sdp_s, s.sdp_rows, s.sdp_rounds, s.time_s
    );
    if !s.counterexamples.is_empty() {
        let vs: Vec<f64> = s.counterexamples.iter().map(|e| start.v(e)).collect();
        let (lo, hi) = vs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let mut m = [0.0f64; 3];
        for e in &s.counterexamples {
            for a in 0..3 {
                m[a] = m[a].max(e[a].abs());
            }
        }
        eprintln!(
            "    {} counterexamples: V_start in [{lo:.3}, {hi:.3}], max |e_i| {:.3} {:.3} {:.3}; first {:?}",
            vs.len(), m[0], m[1], m[2], s.counterexamples[0]
        );
    }
}

/// Runs `plan` from `cand`, printing every step (and, with `seeded`, the start's proof).
fn run(
    plan: &NonlinearPlan,
    cand: &ShellCandidate,
    print_start: &ShellCandidate,
    seeded: bool,
) -> NonlinearOutcome {
    let t0 = Instant::now();
    certify_nonlinear(&cand.gains, &cand.pbox, plan, |e: &Event<'_>| match e {
        Event::Seeded { m_sigma } if seeded => eprintln!(
            "start proven at M_σ = {m_sigma} (γ_b {}) in {:.1} s",
            cand.gamma_b,
            t0.elapsed().as_secs_f64()
        ),
        Event::Step { record, .. } => print_step(print_start, record),
        _ => {}
    })
    .unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = args.first().expect("FILE").clone();
    let mut opts = SearchOptions::default();
    let (mut step, mut min_step, mut max_solves) = (0.01, 0.001, 400);
    let mut outer_monotone = false;
    let mut target = None;
    let mut gamma_b = None;
    let mut out = None;
    let mut lift_to = None;
    let mut frontier_stage = false;
    let mut export_variants: Vec<(f64, f64)> = Vec::new();
    let mut i = 1;
    while i < args.len() {
        let v = || args[i + 1].clone();
        match args[i].as_str() {
            "--target" => target = Some(v().parse::<f64>().unwrap()),
            "--gamma-b" => gamma_b = Some(v().parse::<f64>().unwrap()),
            "--rho" => opts.step.rho = v().parse().unwrap(),
            "--margin" => opts.step.margin = v().parse().unwrap(),
            "--rays" => opts.sampler.rays = v().parse().unwrap(),
            "--step" => step = v().parse().unwrap(),
            "--min-step" => min_step = v().parse().unwrap(),
            "--max-solves" => max_solves = v().parse().unwrap(),
            "--bound-weight" => opts.step.bound_weight = v().parse().unwrap(),
            "--beta" => opts.sampler.beta = v().parse().unwrap(),
            "--cex-rounds" => opts.step.cex_rounds = v().parse().unwrap(),
            "--points-per-ray" => opts.sampler.points_per_ray = v().parse().unwrap(),
            "--margin-cap" => opts.step.margin_cap = v().parse().unwrap(),
            "--max-cex" => opts.verifier.max_counterexamples = v().parse().unwrap(),
            "--min-rho" => opts.step.min_rho = v().parse().unwrap(),
            "--cex-shells" => opts.sampler.cex_shells = v().parse().unwrap(),
            "--cex-spread" => opts.sampler.cex_spread = v().parse().unwrap(),
            "--outer-guards" => {
                opts.sampler.outer_guard_factors =
                    v().split(',').map(|x| x.parse().unwrap()).collect()
            }
            "--rays-from-minimum" => {
                opts.sampler.origin = RayOrigin::Minimizer;
                i -= 1;
            }
            "--outer-monotone" => {
                outer_monotone = true;
                i -= 1;
            }
            "--predictor" => opts.step.predictor = v().parse().unwrap(),
            "--alpha-factors" => {
                opts.step.alpha_factors = v().split(',').map(|x| x.parse().unwrap()).collect()
            }
            "--out" => out = Some(v()),
            "--export-variants" => {
                // g1:a1,g2:a2,…: γ_b and a factor of α
                export_variants = v()
                    .split(',')
                    .map(|x| {
                        let (g, a) = x.split_once(':').unwrap();
                        (g.parse().unwrap(), a.parse().unwrap())
                    })
                    .collect()
            }
            "--lift" => lift_to = Some(Basis::parse(&v()).unwrap()),
            "--frontier-stage" => {
                frontier_stage = true;
                i -= 1;
            }
            "--no-guards" => {
                opts.step.guards = Guards::Off;
                i -= 1;
            }
            s => panic!("unknown argument {s}"),
        }
        i += 2;
    }
    // the guards' outward rows at the outer guard points only with the guards themselves
    if outer_monotone && opts.step.guards != Guards::Off {
        opts.step.guards = Guards::BandAndOutward;
    }
    let target = target.expect("--target");
    let doc = CertificateFile::from_json(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let from = ShellCandidate::from_certificate(&doc.certificates[0]).expect("a shell certificate");
    let cand = ShellCandidate {
        gamma_b: gamma_b.unwrap_or(from.gamma_b),
        ..from
    };

    if frontier_stage {
        let basis = lift_to.expect("--frontier-stage needs --lift BASIS");
        // the frontier's last class, with the flags its drift options leave as given
        let mut o = NonlinearPlan::frontier(target)
            .walk
            .last()
            .expect("the frontier walks at least one class")
            .options
            .clone();
        o.sampler.points_per_ray = opts.sampler.points_per_ray;
        o.sampler.origin = opts.sampler.origin;
        o.sampler.cex_spread = opts.sampler.cex_spread;
        o.step.margin_cap = opts.step.margin_cap;
        o.step.bound_weight = opts.step.bound_weight;
        o.step.min_rho = opts.step.min_rho;
        o.step.rows = opts.step.rows;
        if opts.step.guards == Guards::Off {
            o.step.guards = Guards::Off;
        }
        o.verifier = slipcert::certificate::bnb::BnbOptions {
            max_cells: opts.verifier.max_cells.min(MAX_VERIFY_CELLS),
            ..opts.verifier
        };
        // the file's V is proven, then written in BASIS (proven again by the plan's start)
        let start = if cand.basis == basis {
            cand.clone()
        } else {
            prove(&cand, &opts.verifier)
                .unwrap()
                .expect("the start is proven");
            lift(&cand, basis).unwrap()
        };
        let mut plan = NonlinearPlan::resume(start.clone(), target, o);
        plan.budget = max_solves;
        plan.export_walk = out.is_some();
        let res = run(&plan, &start, &cand, false);
        match res.walk.stages.first() {
            Some(r) => println!("{r:?}"),
            None => println!("{:?}: {}", res.walk.status, res.walk.stop),
        }
        if let (Some(path), Some(c)) = (&out, &res.walk_certificate) {
            match c {
                Ok(c) => {
                    let f = CertificateFile {
                        certificates: vec![(**c).clone()],
                    };
                    std::fs::write(path, f.to_json()).unwrap();
                    println!("written {path}");
                }
                Err(f) => println!("export: {f}"),
            }
        }
        return;
    }
    let cand = match lift_to {
        Some(b) => lift(&cand, b).unwrap(),
        None => cand,
    };
    opts.walk.first_step = StepSize::Absolute(step);
    opts.walk.min_step = StepFloor::Scaled {
        absolute: min_step,
        of_target: 0.0,
        at_most: f64::INFINITY,
        // no seed-relative cap: any finite multiple that cannot bind (validate refuses ∞)
        of_seed: f64::MAX,
    };
    let mut plan = NonlinearPlan::resume(cand.clone(), target, opts.clone());
    plan.budget = max_solves;
    plan.export_walk = false;
    let res = run(&plan, &cand, &cand, true);
    let w = &res.walk;
    if w.status == WalkStatus::SeedNotProven {
        panic!("the start is proven: {}", w.stop);
    }
    let best = &w.best.as_ref().expect("a proven start").candidate;
    println!(
        "reached M_σ = {} ({}; {} SDPs, {:.1} s)",
        best.pbox.m_sigma(),
        w.stop,
        w.solves,
        w.stages.first().map_or(0.0, |s| s.time_s)
    );
    if let Some(path) = out {
        // the proven V as found; when its proof is too long for `verify`'s cell budget, the
        // same V with the thinner shells and smaller rates of `--export-variants` (each a
        // weaker claim that the found proof already implies: V ≥ 1 on the shell, so a smaller
        // α only lowers ψ; a smaller γ_b only drops shell points), the first that exports
        let mut variants = vec![(best.gamma_b, best.alpha)];
        for &(g, a) in &export_variants {
            variants.push((g.min(best.gamma_b), best.alpha * a));
        }
        for (g, a) in variants {
            let c = ShellCandidate {
                gamma_b: g,
                alpha: a,
                ..best.clone()
            };
            match export(&c, &opts.verifier).unwrap() {
                ShellExport::Certified(mut c) => {
                    if let Claims::Shell(s) = &mut c.claims {
                        s.proof.time_s = None;
                    }
                    let f = CertificateFile {
                        certificates: vec![*c],
                    };
                    std::fs::write(&path, f.to_json()).unwrap();
                    println!("written {path} (γ_b {g}, α {a})");
                    return;
                }
                other => println!("export at γ_b {g}, α {a}: {other:?}"),
            }
        }
    }
}
