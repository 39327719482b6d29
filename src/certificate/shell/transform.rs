//! The same or a predicted `V` in another form: [`lift`] writes a candidate in a richer basis
//! (the same function of `e`, so it is proven again at once), [`dilate`] scales its sublevel
//! sets (the predictor of a step in `M_σ`).

use crate::certificate::basis::{Basis, ShellCandidate};

use super::error::SearchError;

/// Whether [`lift`] can write a `from` candidate in the `to` basis: the quadratic into a basis
/// that contains `e` linearly, the quartic into the sextic (whose `z` begins with the
/// quartic's), and any basis into itself.
pub fn can_lift(from: Basis, to: Basis) -> bool {
    from == to
        || (from == Basis::Quadratic && to.contains_e_linearly())
        || (from == Basis::Quartic && to == Basis::Sextic)
}

/// The same `V` in a richer basis ([`can_lift`]): the quadratic matrix goes into the `e`-block
/// ([`Basis::linear_indices`]), the quartic's matrix is the sextic's leading block, zeros
/// elsewhere. (Into [`Basis::Trig`] `e3` would become `sin e3`: a different `V`.)
pub fn lift(cand: &ShellCandidate, to: Basis) -> Result<ShellCandidate, SearchError> {
    if cand.basis == to {
        return Ok(cand.clone());
    }
    if !can_lift(cand.basis, to) {
        return Err(SearchError::Lift {
            from: cand.basis,
            to,
        });
    }
    let n = to.dim();
    let mut p = vec![0.0; n * n];
    if cand.basis == Basis::Quartic {
        let m = cand.basis.dim();
        for i in 0..m {
            p[i * n..i * n + m].copy_from_slice(&cand.p[i * m..(i + 1) * m]);
        }
    } else {
        let l = to.linear_indices();
        for a in 0..3 {
            for b in 0..3 {
                p[l[a] * n + l[b]] = cand.p[a * 3 + b];
            }
        }
    }
    Ok(ShellCandidate {
        basis: to,
        p,
        ..cand.clone()
    })
}

/// `V(e/λ)` (the sublevel sets scaled by `λ`), the same α, γ_b and box; `None` for a basis
/// without polynomial degrees ([`Basis::degrees`]) or a `λ` that is not finite and positive.
pub fn dilate(cand: &ShellCandidate, lambda: f64) -> Option<ShellCandidate> {
    if !(lambda.is_finite() && lambda > 0.0) {
        return None;
    }
    let d = cand.basis.degrees()?;
    let n = d.len();
    let mut p = cand.p.clone();
    for i in 0..n {
        for j in 0..n {
            p[i * n + j] *= lambda.powi(-(d[i] + d[j]));
        }
    }
    Some(ShellCandidate { p, ..cand.clone() })
}
