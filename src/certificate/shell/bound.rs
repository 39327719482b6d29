//! The f64 ball bound of a candidate's ultimate set, the quantity the searches trade against
//! the margin. Sound bounds are computed by the verifier
//! ([`crate::certificate::bnb::sublevel_bounds`]); this one only steers.

use nalgebra::DMatrix;

use crate::certificate::basis::ShellCandidate;

/// `t* = max{t : P − t E_lin ⪰ 0}` (f64 eigenvalue bisection; `E_lin` the identity on the
/// coordinates `z_i = e_i`), `None` if no `t > 0`.
pub(crate) fn lin_t(c: &ShellCandidate) -> Option<f64> {
    let n = c.basis.dim();
    let p = DMatrix::from_row_slice(n, n, &c.p);
    let idx = c.basis.linear_indices();
    let scale = p.abs().max().max(f64::MIN_POSITIVE);
    let ok = |t: f64| {
        let mut m = p.clone();
        for &i in &idx {
            m[(i, i)] -= t;
        }
        m.symmetric_eigenvalues().min() >= -1e-12 * scale
    };
    let mut hi = idx.iter().map(|&i| p[(i, i)]).fold(f64::INFINITY, f64::min);
    if hi.is_nan() || hi <= 0.0 || !ok(0.0) {
        return None;
    }
    if ok(hi) {
        return Some(hi);
    }
    let mut lo = 0.0;
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if ok(m) {
            lo = m;
        } else {
            hi = m;
        }
    }
    (lo > 0.0).then_some(lo)
}

/// `1/√t*` (f64; `∞` without a `t* > 0`): `V ≥ t*‖e‖²`, so the ball of this radius contains
/// `{V ≤ 1}` for bases that contain `e` linearly.
pub fn lin_bound(c: &ShellCandidate) -> f64 {
    lin_t(c).map_or(f64::INFINITY, |t| 1.0 / t.sqrt())
}
