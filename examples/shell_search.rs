//! The homotopy search of the shell driver (`shell::certify_nonlinear`) on the paper's boxes,
//! every reported candidate proven by the rigorous verifier `bnb::verify_shell`. Per target:
//! basis, α, γ_b, `M_σ` reached, sound `‖e‖` and component bounds of `{V ≤ 1}`
//! (`bnb::sublevel_bounds`), the verifier's cells / margin / time, and the search time.
//!
//! `cargo run --release --example shell_search [--case NAME] [--trace] [--shrink N]
//!  [--rays N] [--lift] [--lift-at M] [--target M] [--no-active-set] [--out DIR]
//!  [--rho R] [--margin M] [--alpha-factors a,b,…] [--max-solves N] [--no-guards]`
//! (the last five set the search options of the same names: `step.rho`, `step.margin`,
//! `step.alpha_factors`, the plan's `budget` of SDP solves — per walk and per shrink, as the
//! old `max_solves` was per call — and `step.guards = Guards::Off`)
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
//!
//! Each homotopy is a plan of one class from a proven start (`Start::Candidate`, steps of
//! 0.01 in `M_σ` down to a floor of 0.001, no seed-relative cap on the floor); each shrink is a
//! plan whose walk is already at its target and whose one branch shrinks the bound and exports
//! (`ExportWhen::Always`): the shrunk candidate is read back from that certificate, which is
//! also the file `--out` writes when the shrink is the case's last phase. Every plan proves its
//! start again (the verifier is deterministic: the same proof).

use slipcert::certificate::basis::{Basis, ShellCandidate};
use slipcert::certificate::bnb::sublevel_bounds;
use slipcert::certificate::format::{Certificate, CertificateFile, Claims};
use slipcert::certificate::shell::seed::{e1_seed, prove};
use slipcert::certificate::shell::transform::lift;
use slipcert::certificate::shell::{
    certify_nonlinear, export, Branch, BranchStatus, Event, ExportWhen, Guards, NonlinearPlan,
    Proven, RowSelection, SearchError, SearchOptions, ShellExport, Shrink, Stage, StepFloor,
    StepSize, StopReason, WalkStatus,
};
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

/// The options of every plan of a run.
struct Run {
    /// The search options of every stage.
    options: SearchOptions,
    /// SDP solves of each homotopy and of each shrink.
    budget: usize,
    /// Print every attempted step.
    trace: bool,
}

/// A proven candidate with what its proof says (from the search's proof, or from the
/// certificate its shrink exported — the same proof: the export re-proves it with the same
/// verifier options).
struct Found {
    candidate: ShellCandidate,
    region: [f64; 3],
    cells: u64,
    margin: f64,
    verify_s: f64,
    /// The certificate of this candidate, when a shrink exported it (`--out` writes it).
    certificate: Option<(Box<Certificate>, f64)>,
}

impl Found {
    fn of_proven(p: &Proven) -> Found {
        Found {
            candidate: p.candidate.clone(),
            region: p.report.region.expect("proven candidates have a region"),
            cells: p.report.cells,
            margin: p.report.margin,
            verify_s: p.report.time_s,
            certificate: None,
        }
    }

    fn of_certificate(cert: Box<Certificate>, export_s: f64) -> Option<Found> {
        let candidate = ShellCandidate::from_certificate(&cert)?;
        let s = cert.shell_claims()?;
        Some(Found {
            candidate,
            region: s.region,
            cells: s.proof.cells,
            margin: s.proof.margin,
            verify_s: s.proof.time_s.unwrap_or(f64::NAN),
            certificate: Some((cert, export_s)),
        })
    }
}

/// What a homotopy or a shrink gave, for [`report`].
struct Phase {
    best: Found,
    reached: bool,
    solves: usize,
    reason: StopReason,
}

/// The plan of a homotopy (or, with `shrink`, of a shrink) from `start`.
fn plan(start: &ShellCandidate, target: f64, run: &Run, shrink: Option<Shrink>) -> NonlinearPlan {
    let mut options = run.options.clone();
    options.walk.first_step = StepSize::Absolute(0.01);
    options.walk.min_step = StepFloor::Scaled {
        absolute: 0.001,
        of_target: 0.0,
        at_most: f64::INFINITY,
        // no seed-relative cap: any finite multiple that cannot bind (validate refuses ∞)
        of_seed: f64::MAX,
    };
    let mut plan = NonlinearPlan::resume(start.clone(), target, options);
    plan.budget = run.budget;
    plan.export_walk = false;
    plan.branches = shrink
        .map(|s| Branch {
            basis: start.basis,
            stages: vec![Stage::Shrink(s)],
            export: ExportWhen::Always,
        })
        .into_iter()
        .collect();
    plan
}

/// The observer of a run: `--trace` prints every attempt; the export's seconds are kept.
fn observer<'a>(trace: bool, export_s: &'a mut f64) -> impl FnMut(&Event<'_>) + Send + 'a {
    move |e: &Event<'_>| match e {
        Event::Step { record, .. } if trace => eprintln!("  {record:?}"),
        Event::Exported { time_s, .. } => *export_s = *time_s,
        _ => {}
    }
}

/// The homotopy in `M_σ` from `start` (proven again) towards `target`.
fn continuation(
    start: &ShellCandidate,
    target: f64,
    run: &Run,
) -> Result<Option<Phase>, SearchError> {
    let mut export_s = 0.0;
    let out = certify_nonlinear(
        &start.gains,
        &start.pbox,
        &plan(start, target, run, None),
        observer(run.trace, &mut export_s),
    )?;
    let w = out.walk;
    Ok(w.best.as_ref().map(|b| Phase {
        best: Found::of_proven(b),
        reached: w.status == WalkStatus::Reached,
        solves: w.solves,
        reason: w.stop.clone(),
    }))
}

/// At the box of `start` (proven again), `rounds` rounds of shrinking the bound towards
/// `target_bound`; the shrunk candidate read back from the certificate its branch exported.
fn shrink(
    start: &ShellCandidate,
    target_bound: f64,
    rounds: usize,
    run: &Run,
) -> Result<Result<Phase, String>, SearchError> {
    let s = Shrink {
        rounds,
        until_bound: target_bound,
        options: run.options.clone(),
    };
    let mut export_s = 0.0;
    let out = certify_nonlinear(
        &start.gains,
        &start.pbox,
        &plan(start, start.pbox.m_sigma(), run, Some(s)),
        observer(run.trace, &mut export_s),
    )?;
    let Some(branch) = out.branches.into_iter().next() else {
        return Ok(Err("no branch ran".into()));
    };
    let Some(stage) = branch.stages.last() else {
        return Ok(Err(format!(
            "the shrink did not run ({:?}; walk: {})",
            branch.status, out.walk.stop
        )));
    };
    let (reached, solves, reason) = (
        stage.bound[1] <= target_bound,
        stage.solves,
        stage.stop.clone(),
    );
    match branch.status {
        BranchStatus::Certified(c) => match Found::of_certificate(c, export_s) {
            Some(best) => Ok(Ok(Phase {
                best,
                reached,
                solves,
                reason,
            })),
            None => Ok(Err(
                "the exported certificate is not a shell certificate".into()
            )),
        },
        BranchStatus::ExportFailed(f) => Ok(Err(format!(
            "the shrunk candidate ({solves} SDPs; {reason}) was not exported: {f}"
        ))),
        other => Ok(Err(format!("{other:?}"))),
    }
}

/// Writes the certificate of `p` into `dir`: the one its shrink exported, else exported here
/// (the verifier re-proves it, `verify` re-checks the written file).
fn write_certificate(case: &Case, p: Found, dir: &str, opts: &SearchOptions) {
    let c = p.candidate;
    let t = Instant::now();
    let exported = match p.certificate {
        Some((cert, s)) => Ok((ShellExport::Certified(cert), s)),
        None => export(&c, &opts.verifier).map(|e| (e, t.elapsed().as_secs_f64())),
    };
    match exported {
        Ok((ShellExport::Certified(mut cert), seconds)) => {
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
            println!("{:8} written {name} (export {seconds:.1} s)", case.name);
        }
        Ok((other, _)) => println!("{:8} export failed: {other:?}", case.name),
        Err(e) => println!("{:8} export error: {e}", case.name),
    }
}

fn report(case: &Case, res: &Phase, t: f64) {
    let c = &res.best.candidate;
    let b = sublevel_bounds(c.basis, &c.p, &res.best.region, 1.0, 1e-3, 400_000);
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
        res.best.cells,
        res.best.margin,
        res.best.verify_s,
        t,
        res.solves,
        res.reason
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut run = Run {
        options: SearchOptions::default(),
        budget: 400,
        trace: false,
    };
    let opts = &mut run.options;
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
                opts.sampler.rays = args[i + 1].parse().expect("--rays N");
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
                opts.step.rho = args[i + 1].parse().expect("--rho R");
                i += 1;
            }
            "--margin" => {
                opts.step.margin = args[i + 1].parse().expect("--margin M");
                i += 1;
            }
            "--max-solves" => {
                run.budget = args[i + 1].parse().expect("--max-solves N");
                i += 1;
            }
            "--alpha-factors" => {
                opts.step.alpha_factors = args[i + 1]
                    .split(',')
                    .map(|x| x.parse().expect("--alpha-factors a,b,c"))
                    .collect();
                i += 1;
            }
            "--no-guards" => opts.step.guards = Guards::Off,
            "--no-active-set" => opts.step.rows = RowSelection::All,
            "--lift" => lift_on_stall = true,
            "--trace" => run.trace = true,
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
        // phase 1: the quadratic to `lift_at` (or the target), from the seed (proven first)
        let m1 = lift_at.map_or(case.target, |m| m.min(case.target));
        let res = match continuation(&seed, m1, &run) {
            Ok(Some(r)) => r,
            Ok(None) => {
                println!("{:8} the E1 seed was not proven by the verifier", case.name);
                continue;
            }
            Err(e) => {
                println!("{:8} error: {e}", case.name);
                continue;
            }
        };
        report(case, &res, t0.elapsed().as_secs_f64());
        let reached = res.reached;
        let mut last = res.best;
        // phase 2: the same V in the quartic basis, shrunk (towards the case's bound when
        // this is the target box, else as far as `--shrink` rounds go)
        if lift_on_stall || lift_at.is_some() || (reached && case.target_bound.is_finite()) {
            if let Some(pq) = lift(&last.candidate, Basis::Quartic)
                .ok()
                .and_then(|q| prove(&q, &run.options.verifier).ok().flatten())
            {
                last = Found::of_proven(&pq);
            }
        }
        let at_target = last.candidate.pbox.m_sigma() >= case.target;
        if shrink_rounds > 0
            && last.candidate.basis != Basis::Quadratic
            && (at_target || lift_at.is_some())
        {
            let tb = if at_target { case.target_bound } else { 0.0 };
            if tb.is_finite() {
                match shrink(&last.candidate, tb, shrink_rounds, &run) {
                    Ok(Ok(r)) => {
                        report(case, &r, t0.elapsed().as_secs_f64());
                        last = r.best;
                    }
                    Ok(Err(why)) => println!("{:8} shrink: {why}", case.name),
                    Err(e) => println!("{:8} shrink error: {e}", case.name),
                }
            }
        }
        // phase 3: the quartic homotopy to the target, reshaping at every box
        if !at_target && last.candidate.basis != Basis::Quadratic {
            match continuation(&last.candidate, case.target, &run) {
                Ok(Some(r)) => {
                    report(case, &r, t0.elapsed().as_secs_f64());
                    last = r.best;
                }
                Ok(None) => println!("{:8} the quartic start was not proven", case.name),
                Err(e) => println!("{:8} error: {e}", case.name),
            }
            // phase 4: at the target box, shrink towards the case's bound
            let reached = last.candidate.pbox.m_sigma() >= case.target;
            if reached && shrink_rounds > 0 && case.target_bound.is_finite() {
                match shrink(&last.candidate, case.target_bound, shrink_rounds, &run) {
                    Ok(Ok(r)) => {
                        report(case, &r, t0.elapsed().as_secs_f64());
                        last = r.best;
                    }
                    Ok(Err(why)) => println!("{:8} shrink: {why}", case.name),
                    Err(e) => println!("{:8} shrink error: {e}", case.name),
                }
            }
        }
        if let Some(dir) = &out_dir {
            write_certificate(case, last, dir, &run.options);
        }
    }
}
