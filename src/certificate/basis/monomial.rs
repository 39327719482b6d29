//! The polynomial bases, each one list of monomial exponents, and the compile-time
//! derivation of their [`Table`]s.
//!
//! A monomial `e1^a1 e2^a2 e3^a3` is written `[a1, a2, a3]`; a basis lists its monomials in
//! the order of `z` — the order in which certificate files store `P`, so a list may only
//! grow at its end. From the list alone, [`Table::monomials`] derives (and the compiler
//! checks, or the build fails):
//!
//! * how each `z_k` is formed: the monomial without its factor of largest index, an earlier
//!   entry, times that factor (`e1 e2 e3 = (e1 e2)·e3`);
//! * `∂z_k/∂e_x = a_x · (z_k / e_x)` and `∂²z_k/∂e_x∂e_y = a_x (a_y − [x = y]) · (z_k / e_x e_y)`,
//!   each a multiple of an entry of `z` or of 1 (every non-constant divisor of an entry must
//!   be an entry: the build fails otherwise);
//! * the shift table `z(c + d) = T(c) z(d)` for a list holding the constant 1 (then it holds
//!   every divisor of its monomials): `(c + d)^α = Σ_{β ≤ α} Π_x C(α_x, β_x) c^(α−β) d^β`;
//! * the indices of `e1, e2, e3` and the degrees.
//!
//! [`Table::z_into`] and [`Table::derivs`] evaluate a polynomial table: `z` by its
//! [`ZForm`]s, each derivative a [`Factor`] of an entry of `z`. Rounding: a multiple `a · z_j`
//! with `a > 1` costs one product (exact in f64, one outward rounding in intervals); with
//! `a = 1` it is `z_j` itself.

use super::table::{
    Derivs, Factor, Form, HessEntry, ShiftEntry, Table, ZForm, HMAX, NMAX, SHIFT_MAX,
};
use crate::interval::Scalar;

/// `(e1, e2, e3)`.
pub(crate) const QUADRATIC: &[[u8; 3]] = &[[1, 0, 0], [0, 1, 0], [0, 0, 1]];

/// `(1, e1, e2, e3, e1 e3, e2 e3, e3²)`.
#[rustfmt::skip]
pub(crate) const LIFTED: &[[u8; 3]] = &[
    [0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1],
    [1, 0, 1], [0, 1, 1], [0, 0, 2],
];

/// `(1, e1, e2, e3, e1², e2², e3², e1 e2, e1 e3, e2 e3)`.
#[rustfmt::skip]
pub(crate) const QUARTIC: &[[u8; 3]] = &[
    [0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1],
    [2, 0, 0], [0, 2, 0], [0, 0, 2], [1, 1, 0], [1, 0, 1], [0, 1, 1],
];

/// The quartic's `z`, then `e1³, e2³, e3³, e1² e2, e1² e3, e1 e2², e2² e3, e1 e3², e2 e3²,
/// e1 e2 e3`.
#[rustfmt::skip]
pub(crate) const SEXTIC: &[[u8; 3]] = &[
    [0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1],
    [2, 0, 0], [0, 2, 0], [0, 0, 2], [1, 1, 0], [1, 0, 1], [0, 1, 1],
    [3, 0, 0], [0, 3, 0], [0, 0, 3],
    [2, 1, 0], [2, 0, 1], [1, 2, 0], [0, 2, 1], [1, 0, 2], [0, 1, 2],
    [1, 1, 1],
];

// The sextic's z begins with the quartic's (a quartic candidate lifts into the sextic as
// its leading block, `shell::continuation::lift`).
const _: () = assert!(starts_with(SEXTIC, QUARTIC));

pub(crate) static QUADRATIC_TABLE: Table = Table::monomials(QUADRATIC);
pub(crate) static LIFTED_TABLE: Table = Table::monomials(LIFTED);
pub(crate) static QUARTIC_TABLE: Table = Table::monomials(QUARTIC);
pub(crate) static SEXTIC_TABLE: Table = Table::monomials(SEXTIC);

const fn eq(a: [u8; 3], b: [u8; 3]) -> bool {
    a[0] == b[0] && a[1] == b[1] && a[2] == b[2]
}

const fn starts_with(long: &[[u8; 3]], short: &[[u8; 3]]) -> bool {
    if short.len() > long.len() {
        return false;
    }
    let mut i = 0;
    while i < short.len() {
        if !eq(long[i], short[i]) {
            return false;
        }
        i += 1;
    }
    true
}

const fn degree(m: [u8; 3]) -> u8 {
    m[0] + m[1] + m[2]
}

/// The index of monomial `m` in `exps`.
const fn find(exps: &[[u8; 3]], m: [u8; 3]) -> Option<usize> {
    let mut i = 0;
    while i < exps.len() {
        if eq(exps[i], m) {
            return Some(i);
        }
        i += 1;
    }
    None
}

/// `mult · (m with one e_x and one e_y less)` (`y = None`: one `e_x` less), `None` when that
/// derivative is identically 0.
const fn derivative(exps: &[[u8; 3]], m: [u8; 3], x: usize, y: Option<usize>) -> Option<Factor> {
    let mut rest = m;
    if rest[x] == 0 {
        return None;
    }
    let mut mult = rest[x];
    rest[x] -= 1;
    if let Some(y) = y {
        if rest[y] == 0 {
            return None;
        }
        mult *= rest[y];
        rest[y] -= 1;
    }
    let src = if degree(rest) == 0 {
        None
    } else {
        match find(exps, rest) {
            Some(j) => Some(j),
            None => panic!("a non-constant divisor of a monomial of the basis is not in it"),
        }
    };
    Some(Factor {
        src,
        mult: mult as f64,
    })
}

const fn binomial(n: u8, k: u8) -> u8 {
    let mut r: u32 = 1;
    let mut i: u32 = 0;
    while i < k as u32 {
        r = r * (n as u32 - i) / (i + 1);
        i += 1;
    }
    r as u8
}

impl Table {
    /// The table of the polynomial basis with these monomials (module docs).
    pub(crate) const fn monomials(exps: &'static [[u8; 3]]) -> Table {
        let n = exps.len();
        assert!(n <= NMAX, "basis too long");
        let mut t = Table {
            form: Form::Monomials(exps),
            n,
            zform: [ZForm::One; NMAX],
            nz: [[0; NMAX]; 3],
            nz_len: [0; 3],
            jac: [[Factor::NONE; NMAX]; 3],
            hess: [HessEntry::NONE; HMAX],
            hess_len: 0,
            shift: [ShiftEntry::NONE; SHIFT_MAX],
            shift_len: 0,
            lin: [usize::MAX; 3],
            e_linear: false,
        };
        let constant = find(exps, [0, 0, 0]).is_some();
        let mut k = 0;
        while k < n {
            let m = exps[k];
            // (an entry of T(c) is then a product of at most three components of c, which
            // VEval::shifted's error bound of T̂ assumes)
            assert!(degree(m) <= 3, "monomials of degree ≤ 3 only");
            let mut i = 0;
            while i < k {
                assert!(!eq(exps[i], m), "a monomial listed twice");
                i += 1;
            }
            // z_k: the monomial without its last factor, times that factor
            let mut last = 3;
            while last > 0 && m[last - 1] == 0 {
                last -= 1;
            }
            t.zform[k] = if last == 0 {
                ZForm::One
            } else {
                let mut p = m;
                p[last - 1] -= 1;
                if degree(p) == 0 {
                    ZForm::Var(last - 1)
                } else {
                    match find(exps, p) {
                        Some(p) if p < k => ZForm::Times(p, last - 1),
                        _ => panic!("a monomial's prefix must come before it in the basis"),
                    }
                }
            };
            if degree(m) == 1 {
                t.lin[last - 1] = k;
            }
            // J_z and ∇²z
            let mut a = 0;
            while a < 3 {
                if let Some(f) = derivative(exps, m, a, None) {
                    t.nz[a][t.nz_len[a]] = k;
                    t.jac[a][t.nz_len[a]] = f;
                    t.nz_len[a] += 1;
                }
                let mut b = a;
                while b < 3 {
                    if let Some(f) = derivative(exps, m, a, Some(b)) {
                        assert!(t.hess_len < HMAX, "HMAX too small");
                        t.hess[t.hess_len] = HessEntry { k, a, b, f };
                        t.hess_len += 1;
                    }
                    b += 1;
                }
                a += 1;
            }
            // row k of T(c): every divisor β ≤ m, in the order of z (with 1 in the list, all
            // of its (m1 + 1)(m2 + 1)(m3 + 1) divisors must be: the build fails otherwise)
            if constant {
                let row = t.shift_len;
                let mut j = 0;
                while j < n {
                    let d = exps[j];
                    if d[0] <= m[0] && d[1] <= m[1] && d[2] <= m[2] {
                        let mut e = ShiftEntry::NONE;
                        e.k = k;
                        e.j = j;
                        let mut mult = 1u8;
                        let mut x = 0;
                        while x < 3 {
                            mult *= binomial(m[x], d[x]);
                            let mut r = 0;
                            while r < m[x] - d[x] {
                                e.f[e.nf] = x;
                                e.nf += 1;
                                r += 1;
                            }
                            x += 1;
                        }
                        e.mult = mult as f64;
                        assert!(t.shift_len < SHIFT_MAX, "SHIFT_MAX too small");
                        t.shift[t.shift_len] = e;
                        t.shift_len += 1;
                    }
                    j += 1;
                }
                let all = (m[0] as usize + 1) * (m[1] as usize + 1) * (m[2] as usize + 1);
                assert!(
                    t.shift_len - row == all,
                    "a basis with 1 must hold every divisor"
                );
            }
            k += 1;
        }
        t.e_linear = t.lin[0] != usize::MAX && t.lin[1] != usize::MAX && t.lin[2] != usize::MAX;
        t
    }
}

impl Table {
    /// `z(e)` of a polynomial table into `out[..n]`.
    #[inline(always)]
    pub(crate) fn z_into<T: Scalar>(&self, e: &[T; 3], out: &mut [T]) {
        debug_assert!(matches!(self.form, Form::Monomials(_)));
        for k in 0..self.n {
            out[k] = match self.zform[k] {
                ZForm::One => T::from_f64(1.0),
                ZForm::Var(a) => e[a],
                ZForm::Times(p, a) => out[p] * e[a],
            };
        }
    }

    /// `z`, `J_z`, `∇²z` of a polynomial table at `e` (a point or, for intervals, enclosures
    /// over a box): `z` by [`Table::z_into`], each derivative its [`Factor`] of `z`.
    #[inline(always)]
    pub(crate) fn derivs<T: Scalar>(&self, e: &[T; 3]) -> Derivs<T> {
        let mut d = Derivs::zeros();
        self.z_into(e, &mut d.z);
        for a in 0..3 {
            for t in 0..self.nz_len[a] {
                d.j[self.nz[a][t]][a] = self.jac[a][t].value(&d.z);
            }
        }
        for t in 0..self.hess_len {
            d.hz[t] = self.hess[t].f.value(&d.z);
        }
        d
    }
}
