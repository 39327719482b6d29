//! Where a search starts: a candidate already proven on the true dynamics. The E1 invariant
//! ellipsoid of the box (exactly verified `V̇ ≤ −α (V − 1)` on a box containing
//! `{V ≤ γ_basin}`) is such a candidate once the shell verifier has proven it again.

use crate::certificate::basis::{Basis, ShellCandidate};
use crate::certificate::bnb::{verify_shell, BnbOptions, Verdict};
use crate::certificate::ellipsoid::{certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome};
use crate::certificate::format::{Claims, Level};
use crate::embedding::Embedding;
use crate::model::{Gains, ParamBox};

use super::error::SearchError;
use super::outcome::Proven;

/// The quadratic candidate `V = eᵀ P₃ e` of an ellipsoid certificate (`P₃`, α, basin level),
/// on the box `pbox` (`P` exactly symmetric, from the upper triangle).
pub fn quadratic_seed(
    p3: &[[f64; 3]; 3],
    alpha: f64,
    gamma_b: f64,
    gains: &Gains,
    pbox: &ParamBox,
) -> ShellCandidate {
    let mut p = vec![0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            p[i * 3 + j] = p3[i.min(j)][i.max(j)];
        }
    }
    ShellCandidate {
        basis: Basis::Quadratic,
        p,
        alpha,
        gamma_b,
        gains: *gains,
        pbox: *pbox,
    }
}

/// The quadratic seed from the E1 ellipsoid certificate of `pbox`; `Ok(None)` when E1
/// certifies nothing on this box (or gives no finite basin level above 1).
pub fn e1_seed(gains: &Gains, pbox: &ParamBox) -> Result<Option<ShellCandidate>, SearchError> {
    let cfg = EllipsoidConfig {
        embedding: Embedding::E1,
        ..EllipsoidConfig::default()
    };
    let EllipsoidOutcome::Certified(cert) = certify_ellipsoid(gains, pbox, &cfg)? else {
        return Ok(None);
    };
    let Claims::Ellipsoid(cl) = &cert.claims else {
        return Ok(None);
    };
    let Level::Value(gamma) = cl.basin_gamma else {
        return Ok(None);
    };
    if gamma.is_nan() || gamma <= 1.0 {
        return Ok(None);
    }
    Ok(Some(quadratic_seed(&cl.p, cl.alpha, gamma, gains, pbox)))
}

/// The E1 seed of `pbox` with `M_σ` = `hi`, `hi/2`, … (`halvings` halvings at most): the
/// largest that E1 certifies, with its `M_σ`; `None` when E1 certifies none of them.
pub fn seed_at_or_below(
    gains: &Gains,
    pbox: &ParamBox,
    hi: f64,
    halvings: usize,
) -> Result<Option<(f64, ShellCandidate)>, SearchError> {
    let mut m = hi;
    for _ in 0..=halvings {
        if let Some(c) = e1_seed(gains, &pbox.with_m_sigma(m)?)? {
            return Ok(Some((m, c)));
        }
        m *= 0.5;
    }
    Ok(None)
}

/// Runs the verifier on `cand`; `Ok(Some)` when proven.
pub fn prove(cand: &ShellCandidate, opts: &BnbOptions) -> Result<Option<Proven>, SearchError> {
    let report = verify_shell(cand, opts)?;
    Ok(matches!(report.verdict, Verdict::Proven).then(|| Proven {
        candidate: cand.clone(),
        report,
    }))
}
