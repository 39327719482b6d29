//! The trig basis `z = (1, e1, e2, sin e3, 1 − cos e3, e2 sin e3, e1 sin e3)`, 2π-periodic in
//! `e3`: no monomial list, so it keeps its closed form, and its [`Table`] (the same shape as
//! the polynomial bases': which derivatives are nonzero, where `e1, e2, sin e3` sit) is
//! written by hand. It has no shift table and no polynomial degrees.

use super::table::{
    Derivs, Factor, Form, HessEntry, ShiftEntry, Table, ZForm, HMAX, NMAX, SHIFT_MAX,
};
use crate::interval::Scalar;

/// The trig table: `∂z/∂e1 ≢ 0` for `e1, e1 sin e3`; `∂z/∂e2` for `e2, e2 sin e3`; `∂z/∂e3`
/// for the four entries with `sin`/`cos`; the Hessian entries of [`derivs`].
pub(crate) static TRIG_TABLE: Table = Table {
    form: Form::Trig,
    n: 7,
    zform: [ZForm::One; NMAX],
    nz: [pad(&[1, 6]), pad(&[2, 5]), pad(&[3, 4, 5, 6])],
    nz_len: [2, 2, 4],
    jac: [[Factor::NONE; NMAX]; 3],
    hess: hess(&[
        (3, 2, 2),
        (4, 2, 2),
        (5, 1, 2),
        (5, 2, 2),
        (6, 0, 2),
        (6, 2, 2),
    ]),
    hess_len: 6,
    shift: [ShiftEntry::NONE; SHIFT_MAX],
    shift_len: 0,
    lin: [1, 2, 3],
    e_linear: false,
};

const fn pad(ks: &[usize]) -> [usize; NMAX] {
    let mut out = [0; NMAX];
    let mut i = 0;
    while i < ks.len() {
        out[i] = ks[i];
        i += 1;
    }
    out
}

const fn hess(entries: &[(usize, usize, usize)]) -> [HessEntry; HMAX] {
    let mut out = [HessEntry::NONE; HMAX];
    let mut i = 0;
    while i < entries.len() {
        let (k, a, b) = entries[i];
        out[i] = HessEntry {
            k,
            a,
            b,
            f: Factor::NONE,
        };
        i += 1;
    }
    out
}

/// `z(e)`; `sc` = `(sin e3, cos e3)` if known.
#[inline(always)]
pub(super) fn z<T: Scalar>(e: &[T; 3], sc: Option<(T, T)>) -> [T; 7] {
    let (s, c) = sc.unwrap_or_else(|| e[2].sin_cos());
    let one = T::from_f64(1.0);
    let [e1, e2, _] = *e;
    [one, e1, e2, s, one - c, e2 * s, e1 * s]
}

/// `z`, `J_z` and the Hessian entries of [`TRIG_TABLE`] (in its order) in closed form
/// (`sc` = `(sin e3, cos e3)` if known): `d sin = cos`, `d(1 − cos) = sin`, the products by
/// the product rule.
#[inline(always)]
pub(super) fn derivs<T: Scalar>(e: &[T; 3], sc: Option<(T, T)>) -> Derivs<T> {
    let (s, c) = sc.unwrap_or_else(|| e[2].sin_cos());
    let (zero, one) = (T::from_f64(0.0), T::from_f64(1.0));
    let [e1, e2, _] = *e;
    let z = z(e, Some((s, c)));
    let mut d = Derivs::zeros();
    d.z[..7].copy_from_slice(&z);
    d.j[1][0] = one;
    d.j[2][1] = one;
    d.j[3][2] = c;
    d.j[4][2] = s;
    d.j[5] = [zero, s, e2 * c];
    d.j[6] = [s, zero, e1 * c];
    // (3,2,2) −sin, (4,2,2) cos, (5,1,2) cos, (5,2,2) −e2 sin, (6,0,2) cos, (6,2,2) −e1 sin
    d.hz[..6].copy_from_slice(&[-s, c, c, -z[5], c, -z[6]]);
    d
}
