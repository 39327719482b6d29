//! Exact re-check of a certificate (docs/math.md §6).
//!
//! Every claim is re-derived from the certificate's own inputs — gains, box, embedding,
//! domain, `β`, `P` and the constants — in exact rational arithmetic: each f64 in the file is
//! taken as the rational number it denotes. The vertex matrices are recomputed exactly
//! (the listed ones are only compared with their f64 recomputation), each matrix inequality
//! is decided by an exact LDLᵀ factorization, and each scalar claim by an exact comparison.
//! Neither the SDP solver nor any floating-point eigen-solver is used.
//!
//! All matrix inequalities of a certificate are checked *strictly* (positive definiteness),
//! which is stronger than the non-strict statements of Lemma 1.
//!
//! [`verify`] dispatches by method to one file each — `lemma1`, `ellipsoid`, `infeasibility`
//! (the exactly checked proof that no Lemma 1 certificate exists) and `shell` — which stand on
//! the exact checks they share (`exact_checks`: symmetry, definiteness by LDLᵀ, comparisons,
//! the vertex matrices of the stated model) and on the report they fill (`report`:
//! [`VerifyReport`], [`VerifyError`]).
//!
//! Shell certificates (`"method": "shell"`, docs/math.md §9) are re-proven by the interval
//! branch and bound of [`crate::certificate::bnb`] — outward-rounded, not exact
//! rationals, but every enclosure is rigorous — together with exact checks of `P`, `α`, `γ_b`
//! and `w̄` ([`SHELL_VERIFY`]).

use super::format::{CertEmbedding, Certificate, Claims};
use crate::model::{Gains, ParamBox};

mod ellipsoid;
mod exact_checks;
mod infeasibility;
mod lemma1;
mod report;
mod shell;
#[cfg(test)]
mod tests;

pub use exact_checks::{MAX_BRACKETS, MAX_BRACKET_BITS};
pub use report::{Check, VerifyError, VerifyReport};
pub use shell::SHELL_VERIFY;

/// Checks a certificate. `Err` only for malformed inputs; failed claims are in the report.
pub fn verify(cert: &Certificate) -> Result<VerifyReport, VerifyError> {
    // the controller and the embedding are enums: an unknown one is a format error
    let embedding = cert.embedding;
    let g = cert.gains;
    let gains = Gains::new(g.k1, g.k2, g.k3)?;
    let b = cert.param_box;
    let pbox = ParamBox::new(b.mu, b.m_v, b.m_omega, b.m_sigma)?;
    let mut report = VerifyReport::default();
    report.push(
        format!("validity label of embedding {}", embedding.name()),
        cert.validity == embedding.validity(),
        format!(
            "certificate says \"{}\", embedding {} supports \"{}\"",
            cert.validity,
            embedding.name(),
            embedding.validity()
        ),
    );
    let polytope = || {
        embedding.polytope().ok_or_else(|| {
            VerifyError::Input(format!(
                "a {} certificate needs a polytopic embedding (e0 or e1), not \"none\"",
                cert.method()
            ))
        })
    };
    match &cert.claims {
        Claims::Lemma1(c) => {
            let legacy = cert.schema == super::format::READABLE_SCHEMAS[0];
            lemma1::verify_lemma1(&gains, &pbox, polytope()?, c, legacy, &mut report)?
        }
        Claims::Ellipsoid(c) => {
            ellipsoid::verify_ellipsoid(&gains, &pbox, polytope()?, c, &mut report)?
        }
        Claims::Lemma1Infeasibility(c) => {
            infeasibility::verify_infeasibility(&gains, &pbox, polytope()?, c, &mut report)?
        }
        Claims::Shell(c) => {
            report.push(
                "a shell certificate uses no polytope",
                embedding == CertEmbedding::NoPolytope,
                format!("embedding \"{embedding}\" (must be \"none\")"),
            );
            shell::verify_shell_claims(&gains, &pbox, c, &mut report)?
        }
    }
    Ok(report)
}

/// [`verify`] for the searches' exports: a certificate this crate made has valid inputs by
/// construction, so a malformed one is a failing report (check "well-formed inputs"), not an
/// error to propagate.
pub(crate) fn verify_own_export(cert: &Certificate) -> VerifyReport {
    match verify(cert) {
        Ok(r) => r,
        Err(e) => {
            let mut r = VerifyReport::default();
            r.push("well-formed inputs", false, e.to_string());
            r
        }
    }
}
