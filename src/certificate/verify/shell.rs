//! The re-proof of a shell certificate (docs/math.md §9), independent of the search that
//! produced it: from the stated basis, `P`, `α`, `γ_b`, region `R`, gains and box alone.
//!
//! 1. `P` has the basis' shape, is exactly symmetric and `P ⪰ 0` (rational LDLᵀ);
//! 2. `α > 0`, `γ_b > 1`, `w̄ ≥ M_v·M_σ` (exact), `R`'s half-widths positive, the stated bounds
//!    `≥ 0`, and `V(0) < 1` exactly (the ultimate set holds `e = 0`: an empty or off-origin
//!    `{V ≤ 1}` would make every other claim vacuous);
//! 3. [`verify_shell_in_region`] on the stated `R`: `V > γ_b` on the six faces and `ψ ≤ 0` on
//!    the shell, within [`ShellProof::verify_max_cells`] cells (at most
//!    [`crate::certificate::format::MAX_VERIFY_CELLS`]; a larger budget is refused as
//!    malformed input, which bounds the re-proof's time and memory). A counterexample refutes;
//!    an exhausted budget is "not verified (budget)" — a failed check, never a pass;
//! 4. [`sublevel_bounds`] of `{V ≤ 1} ∩ R` recomputed (same budget and tolerance, at least
//!    [`crate::certificate::format::MIN_BOUND_TOLERANCE`]): the stated `radius` and
//!    `component_bounds` must be at least those sound bounds.

use super::exact_checks::{check_le_f64, check_psd, check_symmetric_p, exact_matrix, qf};
use super::report::{VerifyError, VerifyReport};
use crate::certificate::basis::ShellCandidate;
use crate::certificate::bnb::{
    sublevel_bounds, verify_shell_in_region, BnbOptions, Inconclusive, Verdict,
};
use crate::certificate::format::{ShellClaims, ShellProof};
use crate::exact;
use crate::model::{Gains, ParamBox};

#[cfg(test)]
mod tests;

/// What `verify` does with a shell certificate, in one sentence (for reports).
pub const SHELL_VERIFY: &str = "P symmetric and P ⪰ 0 exactly, w̄ ≥ M_v·M_σ, α > 0, γ_b > 1 \
exactly; V > γ_b on ∂R and ψ ≤ 0 on the shell re-proven by interval branch and bound within the \
stated cell budget; the stated bounds ≥ the sound bounds of {V ≤ 1} ∩ R recomputed";

/// The branch-and-bound limits `verify` uses for a certificate's stated proof settings.
fn verify_options(proof: &ShellProof) -> BnbOptions {
    BnbOptions {
        max_cells: proof.verify_max_cells,
        bound_max_cells: proof.verify_max_cells,
        bound_tolerance: proof.bound_tolerance,
        max_counterexamples: 1,
        ..BnbOptions::default()
    }
}

/// Checks `c` for `gains` and `pbox` into `report` (module docs). `Err` for malformed input
/// (a `P` of the wrong shape, a non-finite number, a tolerance outside `(0, 1)`).
pub(super) fn verify_shell_claims(
    gains: &Gains,
    pbox: &ParamBox,
    c: &ShellClaims,
    report: &mut VerifyReport,
) -> Result<(), VerifyError> {
    let n = c.basis.dim();
    if c.p.len() != n || c.p.iter().any(|row| row.len() != n) {
        return Err(VerifyError::Input(format!(
            "P of the {} basis must be {n} rows of {n} numbers",
            c.basis.name()
        )));
    }
    let pq = exact_matrix(&c.p, "p")?;
    for (name, x) in [
        ("alpha", c.alpha),
        ("w_bar", c.w_bar),
        ("gamma_b", c.gamma_b),
        ("radius", c.radius),
    ] {
        qf(x, name)?;
    }
    for x in c.region.iter().chain(&c.component_bounds) {
        qf(*x, "region / component bound")?;
    }
    if c.proof.verify_max_cells > crate::certificate::format::MAX_VERIFY_CELLS {
        return Err(VerifyError::Input(format!(
            "proof.verify_max_cells = {} exceeds the limit {} of verify's re-proof",
            c.proof.verify_max_cells,
            crate::certificate::format::MAX_VERIFY_CELLS
        )));
    }
    let tol = c.proof.bound_tolerance;
    let min_tol = crate::certificate::format::MIN_BOUND_TOLERANCE;
    if !(tol.is_finite() && (min_tol..1.0).contains(&tol)) {
        return Err(VerifyError::Input(format!(
            "proof.bound_tolerance = {tol:e} violates the rule {min_tol:e} <= bound_tolerance < 1"
        )));
    }
    let sym = check_symmetric_p(report, &pq, &c.p);
    if sym {
        check_psd(report, "P ⪰ 0".into(), &pq);
    }
    check_le_f64(report, "alpha > 0", 0.0, c.alpha, true);
    check_le_f64(report, "gamma_b > 1", 1.0, c.gamma_b, true);
    let mv_ms = qf(pbox.m_v(), "m_v")? * qf(pbox.m_sigma(), "m_sigma")?;
    let wq = qf(c.w_bar, "w_bar")?;
    report.push(
        "w_bar ≥ M_v·M_σ",
        wq >= mv_ms,
        format!(
            "{} {} M_v·M_σ = {} (exact)",
            c.w_bar,
            if wq >= mv_ms { "≥" } else { "<" },
            exact::fmt_q(&mv_ms)
        ),
    );
    let region_ok = c.region.iter().all(|&r| r > 0.0);
    report.push(
        "region half-widths > 0",
        region_ok,
        format!("R = ±{:?}", c.region),
    );
    let bounds_ok = c.radius >= 0.0 && c.component_bounds.iter().all(|&b| b >= 0.0);
    report.push(
        "bounds ≥ 0",
        bounds_ok,
        format!(
            "radius {}, component bounds {:?}",
            c.radius, c.component_bounds
        ),
    );
    // V(0) < 1: the set the error converges into holds e = 0 (the robot on its reference).
    // Without it a P whose {V ≤ 1} misses the origin — or is empty, with an empty shell that
    // any ψ satisfies — would pass every other check and state bounds of a set no trajectory
    // that starts on the reference is in. z(0) has entries 0 and 1 exactly in every basis.
    let z0 = c.basis.eval(&[0.0f64; 3]);
    let ones: Vec<usize> = (0..n).filter(|&i| z0[i] != 0.0).collect();
    let v0 = if z0.iter().all(|&x| x == 0.0 || x == 1.0) {
        let mut v = exact::Q::from_integer(0.into());
        for &i in &ones {
            for &j in &ones {
                v += pq.get(i, j);
            }
        }
        Some(v)
    } else {
        None
    };
    let origin_ok = v0
        .as_ref()
        .is_some_and(|v| *v < exact::Q::from_integer(1.into()));
    report.push(
        "V(0) < 1 (e = 0 lies in the ultimate set)",
        origin_ok,
        match &v0 {
            Some(v) => format!("V(0) = {} (exact)", exact::fmt_q(v)),
            None => format!("z(0) of the {} basis is not a 0/1 vector", c.basis.name()),
        },
    );
    if !(sym && region_ok && origin_ok && c.alpha > 0.0 && c.gamma_b > 1.0) {
        report.push(
            "psi ≤ 0 on the shell (branch and bound)",
            false,
            "not attempted: the inputs above fail",
        );
        return Ok(());
    }
    let cand = ShellCandidate {
        basis: c.basis,
        p: c.p.iter().flatten().copied().collect(),
        alpha: c.alpha,
        gamma_b: c.gamma_b,
        gains: *gains,
        pbox: *pbox,
    };
    let opts = verify_options(&c.proof);
    let rep = verify_shell_in_region(&cand, &c.region, &opts)
        .map_err(|e| VerifyError::Input(e.to_string()))?;
    // Two checks from one verdict: the faces of R, then — only with the faces proven — ψ on
    // the shell. A spent budget is "not verified (budget)": failed, never passed.
    let face_cells = format!("{} face cells", rep.region_cells);
    let (faces, shell) = match &rep.verdict {
        Verdict::Inconclusive(why @ Inconclusive::FacesBudget { .. }) => (
            (false, format!("not verified (budget): {why} after {face_cells}")),
            None,
        ),
        Verdict::Inconclusive(Inconclusive::FacesNotProven) => ((false, face_cells), None),
        Verdict::Proven => (
            (true, face_cells),
            Some((
                true,
                format!(
                    "proven on {} cells (margin {:.3e}, budget {}) in {:.2} s",
                    rep.cells, rep.margin, opts.max_cells, rep.time_s
                ),
            )),
        ),
        Verdict::Counterexample(x) => (
            (true, face_cells),
            Some((
                false,
                format!(
                    "refuted (violated at a point, not a spent budget): at e = {:?}, theta = ({}, {}, {}), V ∈ [{}, {}] and psi ∈ [{:.3e}, {:.3e}] > 0 (found after {} cells in {:.2} s)",
                    x.e, x.theta.v_ref, x.theta.omega_ref, x.theta.sigma, x.v.lo, x.v.hi, x.psi.lo, x.psi.hi, rep.cells, rep.time_s
                ),
            )),
        ),
        Verdict::Inconclusive(why @ Inconclusive::ShellBudget { .. }) => (
            (true, face_cells),
            Some((
                false,
                format!(
                    "not verified (budget): {why} after {:.2} s, no violation found (the claim may be true or false)",
                    rep.time_s
                ),
            )),
        ),
        Verdict::Inconclusive(why @ (Inconclusive::WidthFloor | Inconclusive::NoRegion { .. })) => {
            ((true, face_cells), Some((false, format!("not verified: {why}"))))
        }
    };
    report.push(
        "V > gamma_b on the boundary of R (branch and bound over the faces)",
        faces.0,
        faces.1,
    );
    if let Some((ok, detail)) = shell {
        report.push(
            "psi = grad V·(f + Bw) + alpha (V − 1) ≤ 0 on {1 ≤ V ≤ gamma_b} ∩ R at every corner of the box (branch and bound)",
            ok,
            detail,
        );
    }
    if report.checks.iter().any(|k| !k.passed) {
        // the certificate already fails: recomputing its bounds (four more branch and bounds of
        // up to the whole budget each, after a shell proof that may have spent it) cannot make
        // it valid
        report.push(
            "radius and component_bounds ≥ sound bounds over {V ≤ 1} ∩ R",
            false,
            "not recomputed: a claim above fails, so the certificate states no bound",
        );
        return Ok(());
    }
    let b = sublevel_bounds(c.basis, &cand.p, &c.region, 1.0, tol, opts.bound_max_cells);
    check_le_f64(
        report,
        "radius ≥ sound bound of max |e| over {V ≤ 1} ∩ R",
        b.radius,
        c.radius,
        false,
    );
    for i in 0..3 {
        check_le_f64(
            report,
            &format!(
                "component_bounds[{i}] ≥ sound bound of max |e{}| over {{V ≤ 1}} ∩ R",
                i + 1
            ),
            b.component_bounds[i],
            c.component_bounds[i],
            false,
        );
    }
    Ok(())
}
