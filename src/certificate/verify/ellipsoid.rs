//! Invariant-ellipsoid certificates (docs/math.md §4): the bordered vertex LMIs
//! `[[A_jᵀP + PA_j + αP, PB], [BᵀP, −α/w̄²]] ≺ 0` exactly, `w̄ ≥ M_v·M_σ`, the stated bounds
//! of `E = {V ≤ 1}` (`P ≻ I/radius²`, `b_i² ≥ (P⁻¹)_ii`) and, on E1, the basin
//! `{V ≤ γ_b}` inside the box domain the model holds on.

use super::exact_checks::{
    check_le, check_listed_vertices, check_pd, check_symmetric_p, exact_matrix, model_vertices, qf,
};
use super::report::{VerifyError, VerifyReport};
use crate::certificate::format::{Domain, EllipsoidClaims, Level};
use crate::embedding::Embedding;
use crate::exact::{QMat, Q};
use crate::model::{Gains, ParamBox};

#[cfg(test)]
mod tests;

/// Checks the ellipsoid claims `c` for `gains`, `pbox` and `embedding` into `report`. `Err`
/// for malformed input (domain and basin level not those of the embedding, a non-finite
/// number).
pub(super) fn verify_ellipsoid(
    gains: &Gains,
    pbox: &ParamBox,
    embedding: Embedding,
    c: &EllipsoidClaims,
    report: &mut VerifyReport,
) -> Result<(), VerifyError> {
    let zero = Q::from_integer(0.into());
    let one = Q::from_integer(1.into());
    let basin = match (embedding, &c.domain, &c.basin_gamma) {
        (Embedding::E0, Domain::Unbounded, Level::Unbounded(_)) => None,
        (Embedding::E0, d, g) => {
            return Err(VerifyError::Input(format!(
                "an E0 ellipsoid certificate has domain \"unbounded\" and basin_gamma \"unbounded\", not {d:?} and {g:?}"
            )))
        }
        (Embedding::E1, Domain::Box(d), Level::Value(g)) => Some((*d, *g)),
        (Embedding::E1, d, g) => {
            return Err(VerifyError::Input(format!(
                "an E1 ellipsoid certificate has a box domain and a numeric basin_gamma, not {d:?} and {g:?}"
            )))
        }
    };
    let verts = model_vertices(embedding, gains, pbox, &c.domain, c.model.as_ref(), report)?;
    check_listed_vertices(report, &verts.f64, &c.vertices);
    let pq = exact_matrix(&c.p, "p")?;
    if !check_symmetric_p(report, &pq, &c.p) {
        return Ok(());
    }
    let alpha = qf(c.alpha, "alpha")?;
    let w_bar = qf(c.w_bar, "w_bar")?;
    report.push("alpha > 0", alpha > zero, format!("alpha = {}", c.alpha));
    report.push("w_bar > 0", w_bar > zero, format!("w_bar = {}", c.w_bar));
    if !(alpha > zero && w_bar > zero) {
        return Ok(());
    }
    let w_exact = &qf(pbox.m_v(), "m_v")? * &qf(pbox.m_sigma(), "m_sigma")?;
    check_le(report, "w_bar ≥ M_v·M_σ", &w_exact, &w_bar, false);
    // −M_j = −[[AᵀP + PA + αP, PB], [BᵀP, −α/w̄²]] ≻ 0 at every vertex
    let corner = -(&alpha / (&w_bar * &w_bar));
    let pb = QMat::from_fn(3, 1, |i, _| pq.get(i, 1).clone());
    for (k, a) in verts.exact.iter().enumerate() {
        let x = a
            .transpose()
            .mul(&pq)
            .and_then(|m| m.add(&pq.mul(a)?))
            .and_then(|m| m.add(&pq.scale(&alpha)))
            .expect("3×3");
        let m = QMat::bordered(&x, &pb, &corner).expect("4×4");
        check_pd(
            report,
            format!(
                "vertex {} LMI: [[A_{}ᵀP + PA_{} + αP, PB], [BᵀP, −α/w̄²]] ≺ 0",
                k + 1,
                k + 1,
                k + 1
            ),
            &m.neg(),
        );
    }
    // ‖e‖ ≤ radius on E:  P − I/radius² ≻ 0
    let r = qf(c.radius, "radius")?;
    report.push("radius > 0", r > zero, format!("radius = {}", c.radius));
    if r > zero {
        let inv_r2 = &one / (&r * &r);
        check_pd(
            report,
            "P ≻ I/radius²".into(),
            &pq.sub(&QMat::identity(3).scale(&inv_r2)).expect("3×3"),
        );
    }
    // |e_i| ≤ b_i on E:  b_i² ≥ (P⁻¹)_ii
    match pq.inverse() {
        Ok(pinv) => {
            if let Some((d, g)) = basin {
                // the basin {V ≤ γ_b} (which contains E: γ_b ≥ 1) lies in the box domain:
                // γ_b (P⁻¹)_ii ≤ d_i², so trajectories from it never leave the model's domain
                let qg = qf(g, "basin_gamma")?;
                check_le(
                    report,
                    "basin_gamma ≥ 1 (E inside the basin)",
                    &one,
                    &qg,
                    false,
                );
                for (i, di) in d.iter().enumerate() {
                    let di = qf(*di, "domain")?;
                    check_le(
                        report,
                        &format!("basin inside the domain: basin_gamma·(P⁻¹)_{i}{i} ≤ d_{i}²"),
                        &(&qg * pinv.get(i, i)),
                        &(&di * &di),
                        false,
                    );
                }
            }
            for i in 0..3 {
                let b = qf(c.component_bounds[i], "component_bounds")?;
                // b_i² ≥ (P⁻¹)_ii alone would certify |e_i| ≤ −b_i
                report.push(
                    format!("component_bounds[{i}] > 0"),
                    b > zero,
                    format!("component_bounds[{i}] = {}", c.component_bounds[i]),
                );
                check_le(
                    report,
                    &format!("component_bounds[{i}]² ≥ (P⁻¹)_{i}{i}"),
                    pinv.get(i, i),
                    &(&b * &b),
                    false,
                );
            }
        }
        Err(e) => report.push("P is invertible", false, e.to_string()),
    }
    Ok(())
}
