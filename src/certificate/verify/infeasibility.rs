//! Proofs that no Lemma 1 certificate exists (method `lemma1-infeasibility`, docs/math.md §5).
//!
//! Lemma 1's existence SDP (docs/math.md §3) asks for `P` and `t` with
//!
//! ```text
//! F_0 = P − I ⪰ 0,   F_t = tI − P ⪰ 0,   F_j = −(A_jᵀP + PA_j) − I ⪰ 0   (every vertex j).
//! ```
//!
//! Its Farkas alternative (Clarabel's certificate of primal infeasibility) is a set of
//! multipliers `Z_0, Z_t, Z_j ⪰ 0` with `Σ ⟨F_k(x) − F_k(0), Z_k⟩ = 0` for every `x` and
//! `Σ ⟨F_k(0), Z_k⟩ < 0`. Column by column: the `t` column gives `tr Z_t = 0`, hence
//! `Z_t = 0`; the `P` columns give the stationarity identity `Z_0 − Z_t = Σ_j (A_j Z_j + Z_j A_jᵀ)`;
//! the constant gives `tr Z_0 + Σ_j tr Z_j > 0`. A certificate of method
//! `lemma1-infeasibility` therefore stores only the `Z_j`; `verify` *defines*
//! `Z_0 := Σ_j (A_j Z_j + Z_j A_jᵀ)` exactly (so the identity holds by construction, with
//! `Z_t = 0`) and checks, exactly:
//!
//! 1. every `Z_j` is symmetric and `Z_j ⪰ 0` (pivoted LDLᵀ; a negative principal minor refutes);
//! 2. `Z_0 ⪰ 0`;
//! 3. `tr Z_0 + Σ_j tr Z_j > 0`.
//!
//! Why this proves that no CQLF exists: if `P ≻ 0` had `A_jᵀP + PA_j ≺ 0` at every vertex,
//! then (scaling `P`) `P ⪰ I` and `A_jᵀP + PA_j ⪯ −I`, and
//! `0 ≤ Σ_j ⟨−(A_jᵀP + PA_j) − I, Z_j⟩ = −⟨P, Z_0⟩ − Σ_j tr Z_j ≤ −tr Z_0 − Σ_j tr Z_j < 0`
//! (using `⟨AᵀP + PA, Z⟩ = ⟨P, AZ + ZAᵀ⟩` and `⟨P, Z_0⟩ ≥ ⟨I, Z_0⟩` for `P ⪰ I`, `Z_0 ⪰ 0`),
//! a contradiction. The vertices are re-derived from the certificate's inputs exactly as for
//! Lemma 1 certificates (E0 from the box; E1 from the stated intervals, which are first
//! checked to contain the parameters' ranges, so the proof is about a hull containing the
//! true one: no CQLF for the stated model).

use super::exact_checks::{
    asymmetry, check_listed_vertices, check_psd, exact_matrix, model_vertices,
};
use super::report::{VerifyError, VerifyReport};
use crate::certificate::format::{Domain, InfeasibilityClaims};
use crate::embedding::Embedding;
use crate::exact::{self, QMat, Q};
use crate::model::{Gains, ParamBox};

/// The exact check of a proof that no CQLF exists (module docs) for `gains`, `pbox` and
/// `embedding`, into `report`. `Err` for malformed input (a domain not that of the embedding,
/// a non-finite number).
pub(super) fn verify_infeasibility(
    gains: &Gains,
    pbox: &ParamBox,
    embedding: Embedding,
    c: &InfeasibilityClaims,
    report: &mut VerifyReport,
) -> Result<(), VerifyError> {
    match (embedding, &c.domain) {
        (Embedding::E0, Domain::Unbounded) | (Embedding::E1, Domain::Box(_)) => {}
        (e, d) => {
            return Err(VerifyError::Input(format!(
                "a Lemma 1 infeasibility proof on {} needs a{} domain, not {d:?}",
                e.name(),
                if e == Embedding::E0 {
                    "n \"unbounded\""
                } else {
                    " box"
                }
            )))
        }
    }
    let verts = model_vertices(embedding, gains, pbox, &c.domain, c.model.as_ref(), report)?;
    // Z_j pairs with the j-th *listed* vertex (whatever order the list has)
    let exact: Vec<QMat> = match check_listed_vertices(report, &verts.f64, &c.vertices) {
        Some(perm) if verts.f64.len() == verts.exact.len() => {
            perm.iter().map(|&i| verts.exact[i].clone()).collect()
        }
        _ => verts.exact.clone(),
    };
    if c.z.len() != exact.len() {
        report.push(
            "one multiplier Z_j per vertex",
            false,
            format!("{} multipliers for {} vertices", c.z.len(), exact.len()),
        );
        return Ok(());
    }
    let mut z0 = QMat::zeros(3, 3);
    let mut trace = Q::from_integer(0.into());
    for (k, (a, zr)) in exact.iter().zip(&c.z).enumerate() {
        let z = exact_matrix(zr, "z")?;
        if let Some(detail) = asymmetry("Z", &z, zr) {
            report.push(format!("Z_{} is symmetric", k + 1), false, detail);
            return Ok(());
        }
        check_psd(report, format!("vertex {}: Z_{} ⪰ 0", k + 1, k + 1), &z);
        for i in 0..3 {
            trace += z.get(i, i);
        }
        let az = a.mul(&z).expect("3×3");
        z0 = z0
            .add(&az)
            .and_then(|m| m.add(&az.transpose()))
            .expect("3×3");
    }
    check_psd(
        report,
        "stationarity: Z_0 := Σ_j (A_j Z_j + Z_j A_jᵀ) ⪰ 0".into(),
        &z0,
    );
    for i in 0..3 {
        trace += z0.get(i, i);
    }
    let zero = Q::from_integer(0.into());
    report.push(
        "tr Z_0 + Σ_j tr Z_j > 0",
        trace > zero,
        format!("= {}", exact::fmt_q(&trace)),
    );
    Ok(())
}
