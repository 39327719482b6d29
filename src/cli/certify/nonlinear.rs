//! `slipcert certify --nonlinear`: shell certificates `V = z(e)ᵀPz(e)` proven on the true
//! dynamics (docs/math.md §9), one attempt per basis, strongest first (quartic, trig, lifted,
//! quadratic).
//!
//! Candidate source: the walk of `frontier --nonlinear`
//! ([`walk`](slipcert::analysis::frontier::shell::walk), quadratic class only, with `hi` = the
//! box's `M_σ`): the E1 seed at the box's `M_σ` or halved, proven, and continued in the
//! quadratic class towards the box. Each richer basis that contains `e` linearly (quartic,
//! lifted) starts from the quadratic's last proven `V` written in its basis and continues from
//! there to the box's `M_σ` ([`stage`]) — so when the quadratic stalls below the box, the richer
//! class carries on from the stall point, as the frontier's walk does. Every basis that reaches
//! the box then gets `--shrink` rounds of bound shrinking ([`shrink`]) and is exported
//! ([`export`]: bounds, rounding, full re-verification). A basis that stops below the box is
//! reported as none found beyond the last `M_σ` it proved. The trig basis has no seed (a
//! quadratic in `e` is not a function of `sin e3`, `1 − cos e3`): reported as none found.
//! "None found" is never "none exists".

use std::process::ExitCode;

use slipcert::analysis::frontier::{
    stage, walk, walk_options, ShellFrontierConfig, ShellFrontierStatus, StageOutcome,
};
use slipcert::certificate::format::CertificateFile;
use slipcert::certificate::shell::continuation::{shrink, ContinuationOptions, Proven};
use slipcert::certificate::shell::{export, Basis, ShellExport};
use slipcert::certificate::Certificate;
use slipcert::model::{Gains, ParamBox};

use super::CertifyArgs;

/// The bases in the order tried and reported (strongest first).
pub const ORDER: [Basis; 4] = [Basis::Quartic, Basis::Trig, Basis::Lifted, Basis::Quadratic];

/// What one basis gave.
#[derive(Debug, Clone)]
pub enum KindOutcome {
    /// A certificate, proven and re-verified.
    Certified(Box<Certificate>),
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
    let best = if shrink_rounds > 0 {
        match shrink(&start, 0.0, shrink_rounds, opts) {
            Ok(r) => r.best,
            Err(e) => {
                // still a proven candidate, but not what --shrink asked for: say so
                eprintln!(
                    "note: --shrink failed for the {} basis ({e}); its unshrunk proven candidate is reported",
                    start.candidate.basis.name()
                );
                start
            }
        }
    } else {
        start
    };
    match export(&best.candidate, &opts.bnb) {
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
        Ok(ShellExport::Inconclusive(why)) => KindOutcome::Inconclusive(why),
        Err(e) => KindOutcome::Inconclusive(e.to_string()),
    }
}

/// Runs the attempts and returns them in [`ORDER`]. `Err` only for bad input to the walk.
pub fn attempts(
    gains: &Gains,
    pbox: &ParamBox,
    shrink_rounds: usize,
    reproducible: bool,
) -> anyhow::Result<Vec<(Basis, KindOutcome)>> {
    let hi = pbox.m_sigma();
    let cfg = ShellFrontierConfig {
        lift_to: None,
        ..ShellFrontierConfig::new(hi)
    };
    let quad = walk(gains, pbox, &cfg)?;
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
        ..opts.clone()
    };
    let mut out = Vec::new();
    for &basis in &ORDER {
        let o = match (&quad.best, basis) {
            (None, _) => {
                KindOutcome::NoneFound(format!("no quadratic start: {}", quad.report.reason))
            }
            (Some(q), Basis::Quadratic) => {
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
            }
            (Some(_), b) if !b.contains_e_linearly() => KindOutcome::NoneFound(format!(
                "no seed: the quadratic's V is not a function of the {} basis",
                b.name()
            )),
            (Some(q), b) => match reached(&stage(q, b, hi, &stage_opts)?, hi) {
                Ok(p) => finish(p, shrink_rounds, reproducible, &opts),
                Err(o) => o,
            },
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
    let res = attempts(gains, pbox, args.shrink, args.reproducible)?;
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
        let quad_certified = res
            .iter()
            .any(|(b, o)| *b == Basis::Quadratic && matches!(o, KindOutcome::Certified(_)));
        println!("nonlinear (shell) certificates, strongest basis first:");
        for (b, o) in &res {
            match o {
                KindOutcome::Certified(c) => {
                    let s = shell(c);
                    // without --shrink a richer basis holds the quadratic's own V (its lift)
                    // when the quadratic itself reached the box (its stage took no step)
                    let lifted = if args.shrink == 0 && *b != Basis::Quadratic && quad_certified {
                        "; the quadratic's V written in this basis (--shrink N to improve it)"
                    } else {
                        ""
                    };
                    println!(
                        "  {:<9} certified: ‖e‖ ≤ {:.6e}, |e_i| ≤ [{:.6e}, {:.6e}, {:.6e}] (α = {:.4e}, γ_b = {:.4e}{lifted})",
                        b.name(),
                        s.radius,
                        s.component_bounds[0],
                        s.component_bounds[1],
                        s.component_bounds[2],
                        s.alpha,
                        s.gamma_b
                    );
                }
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
        }
    }
    Ok(if best.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
