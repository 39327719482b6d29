//! `slipcert certify --nonlinear`: shell certificates `V = z(e)ᵀPz(e)` proven on the true
//! dynamics (docs/math.md §9) — the library's [`slipcert::certify_nonlinear`] with the plan
//! [`NonlinearPlan::certify_with_shrink`], printed one line per basis, strongest first. The
//! sextic basis is not tried (its SDPs take tens of seconds each); when no basis reaches the
//! box the text says that `frontier --nonlinear`, which walks the sextic after the quartic,
//! may go further. `--verbose` prints one line per stage on stderr.

use std::process::ExitCode;

use slipcert::certificate::format::CertificateFile;
use slipcert::certificate::shell::{
    certify_nonlinear, BranchStatus, Event, Line, NonlinearOutcome, NonlinearPlan, StageKind,
    StopReason, DEFAULT_SHRINK_ROUNDS,
};
use slipcert::certificate::Certificate;
use slipcert::model::{Gains, ParamBox};

use super::CertifyArgs;

/// An `M_σ` to 6 digits (as the frontier prints it).
fn m(x: f64) -> String {
    format!("{x:.6}")
}

/// The `--verbose` line of an event, if it has one.
fn verbose_line(e: &Event<'_>) -> Option<String> {
    let name = |l: &Line| match l {
        Line::Walk => "walk".to_string(),
        Line::Branch(b) => b.name().to_string(),
    };
    match e {
        Event::Seeded { m_sigma } => Some(format!("E1 seed proven at M_σ = {}", m(*m_sigma))),
        Event::StageDone { line, report: r } => Some(match r.kind {
            StageKind::Walk => format!(
                "{}: {} from M_σ = {} to {} ({} SDPs, {} attempts; {}), {:.2} s",
                name(line),
                r.basis.name(),
                m(r.from_m_sigma),
                m(r.reached_m_sigma),
                r.solves,
                r.attempts,
                r.stop,
                r.time_s
            ),
            StageKind::Shrink => format!(
                "{}: shrink ({} SDPs), bound {:.4} → {:.4} ({}), {:.2} s",
                name(line),
                r.solves,
                r.bound[0],
                r.bound[1],
                r.stop,
                r.time_s
            ),
        }),
        Event::Exported {
            line,
            basis,
            time_s,
        } => Some(format!(
            "{}: export of the {} candidate (proof, bounds, full re-verification) {time_s:.2} s",
            name(line),
            basis.name()
        )),
        _ => None,
    }
}

/// The text of a branch that gave no certificate (`None` for a certified one).
fn not_certified(
    out: &NonlinearOutcome,
    basis: slipcert::Basis,
    s: &BranchStatus,
) -> Option<(&'static str, String)> {
    let seed = out.walk.seed_m_sigma.map_or("?".into(), m);
    Some(match s {
        BranchStatus::Certified(_) => return None,
        BranchStatus::SameAsWalk => (
            "same_as_quadratic",
            "the quadratic's V written in this basis (no step, no shrink)".into(),
        ),
        BranchStatus::NoSeed => (
            "none_found",
            format!(
                "no seed: the quadratic's V is not a function of the {} basis",
                basis.name()
            ),
        ),
        BranchStatus::NoStart(why) => ("none_found", format!("no quadratic start: {why}")),
        BranchStatus::NoneFound { stop, .. }
            if matches!(stop, StopReason::LiftNotProven { .. }) =>
        {
            ("none_found", stop.to_string())
        }
        BranchStatus::NoneFound {
            reached,
            from,
            stop,
        } => (
            "none_found",
            if from == &out.walk.seed_m_sigma.unwrap_or(f64::NAN) {
                format!(
                    "none found beyond M_σ = {} (seed at M_σ = {seed}; {stop})",
                    m(*reached)
                )
            } else {
                format!(
                    "none found beyond M_σ = {} (from M_σ = {}; {stop})",
                    m(*reached),
                    m(*from)
                )
            },
        ),
        BranchStatus::ExportFailed(f) => ("inconclusive", f.to_string()),
        _ => (
            "inconclusive",
            "an outcome this version cannot print".into(),
        ),
    })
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
    let plan = NonlinearPlan::certify_with_shrink(args.shrink.unwrap_or(DEFAULT_SHRINK_ROUNDS));
    let verbose = args.verbose;
    let mut res = certify_nonlinear(gains, pbox, &plan, |e: &Event<'_>| {
        if verbose {
            if let Some(line) = verbose_line(e) {
                eprintln!("[certify --nonlinear] {line}");
            }
        }
    })?;
    if args.reproducible {
        for b in &mut res.branches {
            if let BranchStatus::Certified(c) = &mut b.status {
                if let slipcert::certificate::format::Claims::Shell(s) = &mut c.claims {
                    s.proof.time_s = None;
                }
            }
        }
    }
    let best = res.certificate();
    if let (Some(path), Some(c)) = (&args.out, best) {
        let file = CertificateFile {
            certificates: vec![c.clone()],
        };
        super::super::io::write_atomic(path, file.to_json().as_bytes())?;
    }
    if args.json {
        let kinds: Vec<_> = res
            .branches
            .iter()
            .map(|b| match (&b.status, not_certified(&res, b.basis, &b.status)) {
                (BranchStatus::Certified(c), _) => serde_json::json!({
                    "basis": b.basis.name(), "status": "certified", "radius": shell(c).radius,
                    "component_bounds": shell(c).component_bounds, "alpha": shell(c).alpha,
                    "gamma_b": shell(c).gamma_b}),
                (_, Some((status, reason))) => {
                    serde_json::json!({"basis": b.basis.name(), "status": status, "reason": reason})
                }
                (_, None) => unreachable!("a branch is certified or not"),
            })
            .collect();
        let v = serde_json::json!({"kinds": kinds, "best": best});
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("{}", super::box_line(gains, pbox));
        println!("nonlinear (shell) certificates, strongest basis first:");
        for b in &res.branches {
            let name = b.basis.name();
            match (&b.status, not_certified(&res, b.basis, &b.status)) {
                (BranchStatus::Certified(c), _) => {
                    let s = shell(c);
                    println!(
                        "  {:<9} certified: ‖e‖ ≤ {:.6e}, |e_i| ≤ [{:.6e}, {:.6e}, {:.6e}] (α = {:.4e}, γ_b = {:.4e})",
                        name,
                        s.radius,
                        s.component_bounds[0],
                        s.component_bounds[1],
                        s.component_bounds[2],
                        s.alpha,
                        s.gamma_b
                    );
                }
                (BranchStatus::SameAsWalk, _) => println!(
                    "  {name:<9} the quadratic's V written in this basis (the same function: see the quadratic's line; --shrink N to improve it)"
                ),
                (_, Some(("inconclusive", r))) => println!("  {name:<9} inconclusive: {r}"),
                (_, Some((_, r))) => {
                    println!("  {name:<9} none found (not a proof that none exists): {r}")
                }
                (_, None) => unreachable!("a branch is certified or not"),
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
