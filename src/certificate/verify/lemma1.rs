//! Lemma 1 certificates (docs/math.md §3): `c1 I ≺ P ≺ c2 I` and `A_jᵀP + PA_j ≺ −c3 I` at
//! every vertex of the stated model, exactly, and every derived number (`c4`, `ρ`, `δ`,
//! `δ_max`, `u_b`, the basin radius, the decay rate) by an exact comparison with the bound
//! Lemma 1 gives it.

use super::exact_checks::{
    check_le, check_listed_vertices, check_pd, check_symmetric_p, dy, exact_matrix, model_vertices,
    product, qf,
};
use super::report::{VerifyError, VerifyReport};
use crate::certificate::format::{Domain, Lemma1Claims};
use crate::embedding::Embedding;
use crate::exact::{self, QMat, Q};
use crate::model::{Gains, ParamBox};

#[cfg(test)]
mod tests;

/// Checks the Lemma 1 claims `c` for `gains`, `pbox` and `embedding` into `report`. `legacy`:
/// the file is of schema `/1`, which stored `u_b` and `basin_radius` also when not admissible.
/// `Err` for malformed input (a domain of the wrong kind, `β ∉ (0, 1)`, bounds stated or
/// missing against `admissible`, a non-finite number).
pub(super) fn verify_lemma1(
    gains: &Gains,
    pbox: &ParamBox,
    embedding: Embedding,
    c: &Lemma1Claims,
    legacy: bool,
    report: &mut VerifyReport,
) -> Result<(), VerifyError> {
    let d = match (embedding, c.domain) {
        (Embedding::E0, Domain::Ball(d)) => d,
        (Embedding::E1, Domain::Box(b)) => b[0].min(b[1]).min(b[2]),
        (e, other) => {
            return Err(VerifyError::Input(format!(
                "a Lemma 1 certificate on {} needs a {} domain, not {other:?}",
                e.name(),
                if e == Embedding::E0 { "ball" } else { "box" }
            )))
        }
    };
    if !(d.is_finite() && d > 0.0) {
        return Err(VerifyError::Input(format!(
            "domain radius {d} violates the rule d > 0"
        )));
    }
    if !(c.beta > 0.0 && c.beta < 1.0) {
        return Err(VerifyError::Input(format!(
            "beta = {} violates the rule 0 < beta < 1",
            c.beta
        )));
    }
    match (c.admissible, c.u_b.is_some() && c.basin_radius.is_some()) {
        (true, false) => {
            return Err(VerifyError::Input(
                "an admissible Lemma 1 certificate states u_b and basin_radius (numbers, not null)"
                    .into(),
            ))
        }
        (false, _) if !legacy && (c.u_b.is_some() || c.basin_radius.is_some()) => {
            return Err(VerifyError::Input(
                "u_b and basin_radius are null when admissible is false (Lemma 1 then promises no bound)"
                    .into(),
            ))
        }
        _ => {}
    }
    let c1 = qf(c.c1, "c1")?;
    let c2 = qf(c.c2, "c2")?;
    let c3 = qf(c.c3, "c3")?;
    let c4 = qf(c.c4, "c4")?;
    let rho = qf(c.rho, "rho")?;
    let zero = Q::from_integer(0.into());
    // the derived numbers are products of f64 data: dyadic arithmetic (module `exact`)
    let (dd, dbeta) = (dy(d, "domain")?, dy(c.beta, "beta")?);
    let (dc1, dc2, dc3, dc4) = (
        dy(c.c1, "c1")?,
        dy(c.c2, "c2")?,
        dy(c.c3, "c3")?,
        dy(c.c4, "c4")?,
    );
    let drho = dy(c.rho, "rho")?;
    let (one, two) = (
        exact::Dyadic::from_integer(1),
        exact::Dyadic::from_integer(2),
    );

    let verts = model_vertices(embedding, gains, pbox, &c.domain, c.model.as_ref(), report)?;
    check_listed_vertices(report, &verts.f64, &c.vertices);
    let pq = exact_matrix(&c.p, "p")?;
    if !check_symmetric_p(report, &pq, &c.p) {
        return Ok(());
    }
    report.push("c1 > 0", c1 > zero, format!("c1 = {}", c.c1));
    report.push("c3 > 0", c3 > zero, format!("c3 = {}", c.c3));
    let i3 = QMat::identity(3);
    check_pd(
        report,
        "c1 I ≺ P".into(),
        &pq.sub(&i3.scale(&c1)).expect("3×3"),
    );
    check_pd(
        report,
        "P ≺ c2 I".into(),
        &i3.scale(&c2).sub(&pq).expect("3×3"),
    );
    for (k, a) in verts.exact.iter().enumerate() {
        let lyap = a
            .transpose()
            .mul(&pq)
            .expect("3×3")
            .add(&pq.mul(a).expect("3×3"))
            .expect("3×3");
        // −(AᵀP + PA) − c3 I ≻ 0
        let m = lyap.neg().sub(&i3.scale(&c3)).expect("3×3");
        check_pd(
            report,
            format!("vertex {} LMI: A_{}ᵀP + PA_{} ≺ −c3 I", k + 1, k + 1, k + 1),
            &m,
        );
    }

    // Derived numbers.
    check_le(report, "c4 ≥ 2 c2", &product(&[&two, &dc2]), &c4, false);
    report.push("rho > 0", rho > zero, format!("rho = {}", c.rho));
    // rho ≤ (c3/c4) sqrt(c1/c2)  ⇔  rho² c4² c2 ≤ c3² c1  (all positive)
    check_le(
        report,
        "rho ≤ (c3/c4)·sqrt(c1/c2)",
        &product(&[&drho, &drho, &dc4, &dc4, &dc2]),
        &product(&[&dc3, &dc3, &dc1]),
        false,
    );
    let delta_exact = product(&[&dy(pbox.m_v(), "m_v")?, &dy(pbox.m_sigma(), "m_sigma")?]);
    let rho_beta_d = product(&[&drho, &dbeta, &dd]);
    check_le(
        report,
        "delta ≥ M_v·M_σ",
        &delta_exact,
        &qf(c.delta, "delta")?,
        false,
    );
    let positive = |report: &mut VerifyReport, name: &str, x: f64| {
        report.push(format!("{name} > 0"), x > 0.0, format!("{name} = {x}"));
    };
    positive(report, "delta_max", c.delta_max);
    check_le(
        report,
        "delta_max ≤ rho·beta·d",
        &qf(c.delta_max, "delta_max")?,
        &rho_beta_d,
        false,
    );
    if c.admissible {
        check_le(
            report,
            "admissible: M_v·M_σ < rho·beta·d",
            &delta_exact,
            &rho_beta_d,
            true,
        );
    }
    // Not admissible: Lemma 1 promises nothing for this slip. Schema /2 files then state
    // u_b and basin_radius as null; schema /1 files stored the numbers, which are still
    // checked, labelled as no guarantee.
    let unheld = if c.admissible {
        ""
    } else {
        " (not admissible: no guarantee, the number only)"
    };
    if let Some(u_b) = c.u_b {
        // An ultimate bound is reached in finite time. u_b = 0 only as a limit: accepted
        // exactly when M_v·M_σ = 0, and then read as exponential stability (docs/math.md §3).
        report.push(
            "u_b > 0, or u_b = 0 with M_v·M_σ = 0 (exponential stability: e(t) → 0 at decay_rate, 0 only as a limit)",
            u_b > 0.0 || (u_b == 0.0 && delta_exact == zero),
            format!("u_b = {u_b}, M_v·M_σ = {}", exact::fmt_q(&delta_exact)),
        );
        // u_b ≥ δ/(ρβ)  ⇔  δ ≤ u_b ρ β
        check_le(
            report,
            &format!("u_b ≥ M_v·M_σ/(rho·beta){unheld}"),
            &delta_exact,
            &product(&[&dy(u_b, "u_b")?, &drho, &dbeta]),
            false,
        );
    }
    if let Some(basin_radius) = c.basin_radius {
        // basin ≤ sqrt(c1/c2) d  ⇔  basin² c2 ≤ c1 d²
        let basin = dy(basin_radius, "basin_radius")?;
        positive(report, "basin_radius", basin_radius);
        check_le(
            report,
            &format!("basin_radius ≤ sqrt(c1/c2)·d{unheld}"),
            &product(&[&basin, &basin, &dc2]),
            &product(&[&dc1, &dd, &dd]),
            false,
        );
    }
    // γ ≤ (1 − β) c3 / (2 c2)  ⇔  2 c2 γ ≤ (1 − β) c3
    positive(report, "decay_rate", c.decay_rate);
    check_le(
        report,
        &format!("decay_rate ≤ (1 − beta)·c3/(2 c2){unheld}"),
        &product(&[&two, &dc2, &dy(c.decay_rate, "decay_rate")?]),
        &product(&[&(one - dbeta), &dc3]),
        false,
    );
    Ok(())
}
