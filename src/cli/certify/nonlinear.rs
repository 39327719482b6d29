//! `slipcert certify --nonlinear`: shell certificates `V = z(e)ᵀPz(e)` proven on the true
//! dynamics (docs/math.md §9), one attempt per basis, strongest first (quartic, trig, lifted,
//! quadratic).
//!
//! Candidate source: the walk of `frontier --nonlinear`
//! ([`walk`](slipcert::analysis::frontier::shell::walk), quadratic class only, with `hi` = the
//! box's `M_σ`, a sample band β = [`STAGE_BETA`] and a step floor of [`QUAD_FLOOR`]·`hi`): the
//! E1 seed at the box's `M_σ` or halved, proven, and continued in the quadratic class towards
//! the box. Each richer basis that contains `e` linearly (quartic, lifted) starts from the
//! quadratic's last proven `V` written in its basis and continues from there to the box's `M_σ`
//! ([`stage`], band [`STAGE_BETA`], first step [`STAGE_STEP`]·`hi`) — so when the quadratic
//! stalls below the box, the richer class carries on from the stall point, as the frontier's
//! walk does. The quartic runs on one thread, the lifted basis and the quadratic's export on the
//! other. Every basis that reaches the box then gets `--shrink` rounds (default
//! [`DEFAULT_SHRINK`]) of bound shrinking ([`shrink`], with the wide band of
//! [`shrink_options`]) and is exported ([`export`]: bounds, rounding, full re-verification).
//! With `--shrink 0` a richer basis that took no step holds the quadratic's own `V` (the same
//! function): it is reported as such and not exported a second time. A basis that stops below
//! the box is reported as none found beyond the last `M_σ` it proved. The trig basis has no seed
//! (a quadratic in `e` is not a function of `sin e3`, `1 − cos e3`): reported as none found.
//! "None found" is never "none exists". The sextic basis is not tried (its SDPs alone take
//! 30–200 s, past the 10 s a search for one box should take); when no basis reaches the box the
//! text output says that `frontier --nonlinear`, which walks the sextic after the quartic, may
//! go further. `--verbose` prints one line per stage on stderr.

use std::process::ExitCode;
use std::time::Instant;

use slipcert::analysis::frontier::{
    stage, walk, walk_options, ShellFrontierConfig, ShellFrontierStatus, StageOutcome,
};
use slipcert::certificate::format::CertificateFile;
use slipcert::certificate::shell::continuation::{lin_bound, shrink, ContinuationOptions, Proven};
use slipcert::certificate::shell::{export, ShellExport};

use slipcert::certificate::basis::Basis;
use slipcert::certificate::Certificate;
use slipcert::model::{Gains, ParamBox};

use super::CertifyArgs;

/// The bases in the order tried and reported (strongest first).
pub const ORDER: [Basis; 4] = [Basis::Quartic, Basis::Trig, Basis::Lifted, Basis::Quadratic];

/// Default of `--shrink`: one round of the wide-band shrink ([`shrink_options`]). Measured on
/// II's box (0.6 m/s, M_σ = 0.1), from the quadratic's V (ball bound 0.614) in the quartic
/// basis: 0.501 after one round and 0.445 after two with β = 0.5 (0.557, 0.507 with β = 0.3),
/// 1.3–2 s CPU per round; with the continuation's band (β = 0.05) 22 rounds reached 0.522 (its
/// guard rows let `{V ≤ 1}` move by about β/2 per round).
pub const DEFAULT_SHRINK: usize = 1;

/// Band extension `β` of the shrink rounds: the samples cover `{0.5 ≤ V_prev ≤ 1.5 γ_b}`, so a
/// round may move `{V ≤ 1}` inwards by up to a quarter in `V` (the guard rows keep the new
/// shell inside the sampled band; with the continuation's β = 0.05 each round gained ≈ 1.3 % in
/// the bound). β = 0.7 was worse: most of its steps were refuted, the trust region halved to
/// 0.008 (23 SDPs for two rounds).
pub const SHRINK_BETA: f64 = 0.5;

/// Trust region of the shrink rounds (scaled entries; the continuation's default is 0.05,
/// which binds before the band does at [`SHRINK_BETA`]).
pub const SHRINK_RHO: f64 = 0.2;

/// Band extension `β` of the steps in `M_σ` here (the quadratic's walk and the richer classes;
/// the frontier keeps 0.05). Measured on V's box (0.3 m/s, M_σ = 0.5): the quartic from the
/// quadratic's V at M_σ = 0.4075 reached 0.5 in 2 steps of 0.05 (3 s CPU) with β = 0.15, and in
/// 16 attempts (18.5 s CPU) with β = 0.05 and steps from 0.01; the quadratic's walk took 58
/// SDPs to 0.4056 instead of 95 to 0.4075, and on II's box 22 instead of 64 to the box (its V's
/// ball bound 0.592 instead of 0.614).
pub const STAGE_BETA: f64 = 0.15;

/// The first step in `M_σ` of the richer classes, as a fraction of the box's `M_σ`.
pub const STAGE_STEP: f64 = 0.1;

/// The smallest step of the quadratic's walk, as a fraction of the box's `M_σ` (at least the
/// frontier's floor, at most half the first step, else the first failure would end the walk):
/// where the quadratic stalls the richer classes take over sooner. On V's box (β = 0.05) the
/// quadratic spent 74 SDPs to reach M_σ = 0.4075 and 103 more to crawl to 0.4194 at steps
/// down to 0.001; at a floor of 0.005 it stops at 0.4075 after 95, and the quartic goes on.
pub const QUAD_FLOOR: f64 = 0.01;

/// The continuation options of the shrink rounds ([`SHRINK_BETA`], [`SHRINK_RHO`]).
pub fn shrink_options(opts: &ContinuationOptions) -> ContinuationOptions {
    ContinuationOptions {
        beta: SHRINK_BETA,
        rho: SHRINK_RHO,
        ..opts.clone()
    }
}

/// What one basis gave.
#[derive(Debug, Clone)]
pub enum KindOutcome {
    /// A certificate, proven and re-verified.
    Certified(Box<Certificate>),
    /// The quadratic's own `V` written in this basis (no step taken, no shrink asked for): the
    /// same function, so the same certificate as the quadratic's; not exported twice.
    SameAsQuadratic,
    /// No candidate was proven (not a proof that none exists).
    NoneFound(String),
    /// A candidate could not be decided or written (budget).
    Inconclusive(String),
}

/// An `M_σ` to 6 digits (as the frontier prints it).
fn m(x: f64) -> String {
    format!("{x:.6}")
}

/// A stage that ended with a proven candidate at or beyond the box's `M_σ`, or why not.
fn reached(out: &StageOutcome, hi: f64) -> Result<Proven, KindOutcome> {
    let r = &out.report;
    match &out.best {
        Some(p) if p.candidate.pbox.m_sigma() >= hi => Ok(p.clone()),
        Some(p) => Err(KindOutcome::NoneFound(format!(
            "none found beyond M_σ = {} (from M_σ = {}; {})",
            m(p.candidate.pbox.m_sigma()),
            m(r.from_m_sigma),
            r.reason
        ))),
        None if r.solver_failure => Err(KindOutcome::Inconclusive(r.reason.clone())),
        None => Err(KindOutcome::NoneFound(r.reason.clone())),
    }
}

/// `--shrink` rounds on a candidate proven at the box, then its export.
fn finish(
    start: Proven,
    shrink_rounds: usize,
    reproducible: bool,
    opts: &ContinuationOptions,
) -> KindOutcome {
    let t = Instant::now();
    let basis = start.candidate.basis;
    let best = if shrink_rounds > 0 {
        match shrink(&start, 0.0, shrink_rounds, &shrink_options(opts)) {
            Ok(r) => {
                progress(format_args!(
                    "{}: {} shrink round{} ({} SDPs), bound {:.4} → {:.4}, {:.2} s",
                    basis.name(),
                    shrink_rounds,
                    if shrink_rounds == 1 { "" } else { "s" },
                    r.solves,
                    lin_bound(&start.candidate),
                    lin_bound(&r.best.candidate),
                    r.time_s
                ));
                r.best
            }
            Err(e) => {
                // still a proven candidate, but not what --shrink asked for: say so
                eprintln!(
                    "note: --shrink failed for the {} basis ({e}); its unshrunk proven candidate is reported",
                    basis.name()
                );
                start
            }
        }
    } else {
        start
    };
    let te = Instant::now();
    let out = match export(&best.candidate, &opts.bnb) {
        Ok(ShellExport::Certified(mut c)) => {
            if reproducible {
                if let slipcert::certificate::format::Claims::Shell(s) = &mut c.claims {
                    s.proof.time_s = None;
                }
            }
            KindOutcome::Certified(c)
        }
        Ok(ShellExport::Refuted(x)) => {
            KindOutcome::NoneFound(format!("the candidate was refuted at e = {:?}", x.e))
        }
        Ok(ShellExport::Inconclusive(why)) => KindOutcome::Inconclusive(why.to_string()),
        Ok(other) => KindOutcome::Inconclusive(format!("{other:?}")),
        Err(e) => KindOutcome::Inconclusive(e.to_string()),
    };
    progress(format_args!(
        "{}: export (proof, bounds, full re-verification) {:.2} s; basis total {:.2} s",
        basis.name(),
        te.elapsed().as_secs_f64(),
        t.elapsed().as_secs_f64()
    ));
    out
}

/// Whether `--verbose` progress lines go to stderr (set once by [`run`]).
static VERBOSE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// One progress line on stderr with `--verbose`.
fn progress(line: std::fmt::Arguments<'_>) {
    if VERBOSE.load(std::sync::atomic::Ordering::Relaxed) {
        eprintln!("[certify --nonlinear] {line}");
    }
}

/// One basis richer than the quadratic, from the quadratic's last proven `q`: its stage to
/// the box (no steps when `q` is at the box already), then [`finish`].
fn richer(
    q: &Proven,
    basis: Basis,
    hi: f64,
    shrink_rounds: usize,
    reproducible: bool,
    stage_opts: &ContinuationOptions,
    opts: &ContinuationOptions,
) -> anyhow::Result<KindOutcome> {
    if !basis.contains_e_linearly() {
        return Ok(KindOutcome::NoneFound(format!(
            "no seed: the quadratic's V is not a function of the {} basis",
            basis.name()
        )));
    }
    if q.candidate.pbox.m_sigma() >= hi && shrink_rounds == 0 {
        // the lift is the same function of e: the quadratic's certificate says it all
        return Ok(KindOutcome::SameAsQuadratic);
    }
    let out = stage(q, basis, hi, stage_opts)?;
    progress(format_args!(
        "{}: stage from M_σ = {} to {} ({} SDPs, {} attempts), {:.2} s",
        basis.name(),
        m(out.report.from_m_sigma),
        m(out.report.reached_m_sigma),
        out.report.solves,
        out.report.attempts,
        out.report.time_s
    ));
    Ok(match reached(&out, hi) {
        Ok(p) => finish(p, shrink_rounds, reproducible, opts),
        Err(o) => o,
    })
}

/// Runs the attempts and returns them in [`ORDER`]. `Err` only for bad input to the walk.
/// The quadratic's walk comes first; then the quartic and the lifted basis continue from it
/// side by side (two threads: each is deterministic on its own, so the answers do not depend
/// on the threads), and the quadratic's own candidate is shrunk and exported.
pub fn attempts(
    gains: &Gains,
    pbox: &ParamBox,
    shrink_rounds: usize,
    reproducible: bool,
) -> anyhow::Result<Vec<(Basis, KindOutcome)>> {
    let hi = pbox.m_sigma();
    let mut cfg = ShellFrontierConfig {
        lift_to: None,
        then_to: None,
        ..ShellFrontierConfig::new(hi)
    };
    // at most half the first step: the first failure must not end the walk
    cfg.options.min_step = cfg
        .options
        .min_step
        .max((QUAD_FLOOR * hi).min(0.5 * cfg.options.step));
    cfg.options.beta = STAGE_BETA;
    let quad = walk(gains, pbox, &cfg)?;
    progress(format_args!(
        "quadratic: walk from the E1 seed at M_σ = {} to {} ({} SDPs), {:.2} s",
        quad.report.seed_m_sigma.map_or("?".into(), m),
        quad.best
            .as_ref()
            .map_or("?".into(), |b| m(b.candidate.pbox.m_sigma())),
        quad.report.solves,
        quad.report.time_s
    ));
    let opts = quad
        .report
        .seed_m_sigma
        .map_or(cfg.options.clone(), |m0| walk_options(&cfg.options, m0));
    let left = cfg.options.max_solves.saturating_sub(quad.report.solves);
    // no predictor here (the frontier's lifted class has one): the dilated V reaches further
    // in M_σ but ends looser at a box the class reaches anyway — measured on V's box (0.3 m/s,
    // M_σ = 0.5): quartic ‖e‖ ≤ 1.884 with it, 1.560 without, for the same CPU time
    let stage_opts = ContinuationOptions {
        max_solves: left,
        predictor: 0.0,
        beta: STAGE_BETA,
        step: STAGE_STEP * hi,
        ..opts.clone()
    };
    let Some(q) = &quad.best else {
        let why = format!("no quadratic start: {}", quad.report.reason);
        return Ok(ORDER
            .iter()
            .map(|&b| (b, KindOutcome::NoneFound(why.clone())))
            .collect());
    };
    let quadratic = || -> KindOutcome {
        if q.candidate.pbox.m_sigma() >= hi {
            finish(q.clone(), shrink_rounds, reproducible, &opts)
        } else if quad.report.status == ShellFrontierStatus::SolverFailure {
            KindOutcome::Inconclusive(quad.report.reason.clone())
        } else {
            let s = quad.report.stages.first();
            KindOutcome::NoneFound(format!(
                "none found beyond M_σ = {} (seed at M_σ = {}; {})",
                m(q.candidate.pbox.m_sigma()),
                quad.report.seed_m_sigma.map_or("?".into(), m),
                s.map_or(quad.report.reason.as_str(), |s| s.reason.as_str())
            ))
        }
    };
    let run_richer = |b| richer(q, b, hi, shrink_rounds, reproducible, &stage_opts, &opts);
    // the quartic on one thread; the lifted basis and then the quadratic's export on the other
    let (quartic, (lifted, quad_out)) = rayon::join(
        || run_richer(Basis::Quartic),
        || (run_richer(Basis::Lifted), quadratic()),
    );
    let trig = run_richer(Basis::Trig)?;
    let (quartic, lifted) = (quartic?, lifted?);
    let mut out = Vec::new();
    for &basis in &ORDER {
        let o = match basis {
            Basis::Quartic => quartic.clone(),
            Basis::Trig => trig.clone(),
            Basis::Lifted => lifted.clone(),
            Basis::Quadratic => quad_out.clone(),
            // not in ORDER: its SDPs take 30–200 s (frontier --nonlinear walks it)
            Basis::Sextic => KindOutcome::NoneFound("not tried by certify --nonlinear".into()),
        };
        out.push((basis, o));
    }
    Ok(out)
}

fn shell(c: &Certificate) -> &slipcert::certificate::format::ShellClaims {
    c.shell_claims().expect("a shell certificate")
}

/// Prints the human summary of a shell certificate.
pub fn print_shell(cert: &Certificate) {
    let c = shell(cert);
    println!(
        "shell certificate V = z(e)ᵀPz(e), basis {} ({}×{}), embedding {} — validity: {}",
        c.basis.name(),
        c.basis.dim(),
        c.basis.dim(),
        cert.embedding,
        cert.validity
    );
    println!(
        "psi = ∇V·(f + Bw) + α (V − 1) ≤ 0 on {{1 ≤ V ≤ γ_b}} ∩ R: α = {:.6e}, γ_b = {:.6e}, w̄ = {:.6e}",
        c.alpha, c.gamma_b, c.w_bar
    );
    println!(
        "region R: |e1| ≤ {:.6e}, |e2| ≤ {:.6e}, |e3| ≤ {:.6e} (V > γ_b on ∂R)",
        c.region[0], c.region[1], c.region[2]
    );
    println!("ultimate bounds ({{V ≤ 1}} ∩ R):");
    println!("  ‖e‖ ≤ {:.6e}", c.radius);
    println!(
        "  |e1| ≤ {:.6e}   |e2| ≤ {:.6e}   |e3| ≤ {:.6e}",
        c.component_bounds[0], c.component_bounds[1], c.component_bounds[2]
    );
    println!(
        "proof: {} cells (faces {}, bounds {}), certified margin {:.3e}{}",
        c.proof.cells,
        c.proof.region_cells,
        c.proof.bound_cells,
        c.proof.margin,
        c.proof
            .time_s
            .map(|t| format!(", {t:.2} s"))
            .unwrap_or_default()
    );
    println!("re-check: passed (verify re-proves it by branch and bound)");
}

/// `certify --nonlinear`: exit 0 if any basis certified, 1 otherwise. `--out` writes the
/// certificate with the smallest `‖e‖` bound (on a tie the simpler basis).
pub fn run(args: &CertifyArgs, gains: &Gains, pbox: &ParamBox) -> anyhow::Result<ExitCode> {
    if pbox.delta() <= 0.0 {
        anyhow::bail!("--nonlinear needs M_v·M_σ > 0 (without slip the error converges to 0)");
    }
    VERBOSE.store(args.verbose, std::sync::atomic::Ordering::Relaxed);
    let shrink_rounds = args.shrink.unwrap_or(DEFAULT_SHRINK);
    let res = attempts(gains, pbox, shrink_rounds, args.reproducible)?;
    // the smallest ‖e‖ bound; on a tie the simpler basis (a lifted quadratic is the same V)
    let best = res
        .iter()
        .rev()
        .filter_map(|(_, o)| match o {
            KindOutcome::Certified(c) => Some(c),
            _ => None,
        })
        .fold(None::<&Box<Certificate>>, |acc, c| match acc {
            Some(a) if shell(a).radius <= shell(c).radius => Some(a),
            _ => Some(c),
        });
    if let (Some(path), Some(c)) = (&args.out, best) {
        let file = CertificateFile {
            certificates: vec![(**c).clone()],
        };
        super::super::io::write_atomic(path, file.to_json().as_bytes())?;
    }
    if args.json {
        let kinds: Vec<_> = res
            .iter()
            .map(|(b, o)| match o {
                KindOutcome::Certified(c) => serde_json::json!({
                    "basis": b.name(), "status": "certified", "radius": shell(c).radius,
                    "component_bounds": shell(c).component_bounds, "alpha": shell(c).alpha,
                    "gamma_b": shell(c).gamma_b}),
                KindOutcome::SameAsQuadratic => serde_json::json!({"basis": b.name(),
                    "status": "same_as_quadratic",
                    "reason": "the quadratic's V written in this basis (no step, no shrink)"}),
                KindOutcome::NoneFound(r) => {
                    serde_json::json!({"basis": b.name(), "status": "none_found", "reason": r})
                }
                KindOutcome::Inconclusive(r) => {
                    serde_json::json!({"basis": b.name(), "status": "inconclusive", "reason": r})
                }
            })
            .collect();
        let v = serde_json::json!({"kinds": kinds, "best": best.map(|c| &**c)});
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("{}", super::box_line(gains, pbox));
        println!("nonlinear (shell) certificates, strongest basis first:");
        for (b, o) in &res {
            match o {
                KindOutcome::Certified(c) => {
                    let s = shell(c);
                    println!(
                        "  {:<9} certified: ‖e‖ ≤ {:.6e}, |e_i| ≤ [{:.6e}, {:.6e}, {:.6e}] (α = {:.4e}, γ_b = {:.4e})",
                        b.name(),
                        s.radius,
                        s.component_bounds[0],
                        s.component_bounds[1],
                        s.component_bounds[2],
                        s.alpha,
                        s.gamma_b
                    );
                }
                KindOutcome::SameAsQuadratic => println!(
                    "  {:<9} the quadratic's V written in this basis (the same function: see the quadratic's line; --shrink N to improve it)",
                    b.name()
                ),
                KindOutcome::NoneFound(r) => {
                    println!(
                        "  {:<9} none found (not a proof that none exists): {r}",
                        b.name()
                    )
                }
                KindOutcome::Inconclusive(r) => println!("  {:<9} inconclusive: {r}", b.name()),
            }
        }
        if let Some(c) = best {
            println!();
            println!("best:");
            print_shell(c);
            if let Some(path) = &args.out {
                println!();
                println!("written to {}", path.display());
            }
        } else {
            println!();
            println!(
                "no basis reached the box; `slipcert frontier --nonlinear` with the same box walks \
                 the sextic basis after the quartic and may go further (minutes)"
            );
        }
    }
    Ok(if best.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
