//! The hand-written forms the derived [`super::Table`]s replaced (issue 17, item 5), kept for
//! one commit so that the tests compare the derived forms with them; not used by the code.

#![allow(dead_code)]

use super::{dot, grad_from, mat_vec, Basis, BasisDerivatives};
use crate::interval::{Dual, Scalar};

/// The old methods, called as `Old(b).method(..)`.
pub(super) struct Old(pub(super) Basis);

impl Old {
    /// Length of `z`.
    pub fn dim(&self) -> usize {
        match self.0 {
            Basis::Quadratic => 3,
            Basis::Lifted | Basis::Trig => 7,
            Basis::Quartic => 10,
            Basis::Sextic => 20,
        }
    }

    /// Indices `i` with `z_i = e_i` exactly (`e3` replaced by `sin e3` for [`Basis::Trig`]),
    /// in the order `e1, e2, e3`: the "linear part" `E_lin` used for `V ≥ t Σ z_i²`.
    pub fn linear_indices(&self) -> [usize; 3] {
        match self.0 {
            Basis::Quadratic => [0, 1, 2],
            Basis::Lifted | Basis::Trig | Basis::Quartic | Basis::Sextic => [1, 2, 3],
        }
    }

    /// Whether `z` contains `e1, e2, e3` themselves (not `sin e3`): then
    /// `V ≥ t ‖e‖²` follows from `P − t E_lin ⪰ 0`.
    pub fn contains_e_linearly(&self) -> bool {
        !matches!(self.0, Basis::Trig)
    }

    /// Polynomial degree of each entry of `z` (`None` for [`Basis::Trig`]): `z(e/λ)` is
    /// `z(e)` with entry `i` divided by `λ^deg_i`, so `V(e/λ)` has the matrix
    /// `P_ij / λ^(deg_i + deg_j)`.
    pub fn degrees(&self) -> Option<Vec<i32>> {
        Some(
            self.monomials()?
                .iter()
                .map(|m| match m {
                    Mono::One => 0,
                    Mono::Lin(_) => 1,
                    Mono::Quad(..) => 2,
                    Mono::Cubic(..) => 3,
                })
                .collect(),
        )
    }

    /// `z(e)`, the one definition of the basis.
    pub fn eval<T: Scalar>(&self, e: &[T; 3]) -> Vec<T> {
        let [e1, e2, e3] = *e;
        let one = T::from_f64(1.0);
        match self.0 {
            Basis::Quadratic => vec![e1, e2, e3],
            Basis::Lifted => vec![one, e1, e2, e3, e1 * e3, e2 * e3, e3 * e3],
            Basis::Trig => {
                let (s, c) = e3.sin_cos();
                vec![one, e1, e2, s, one - c, e2 * s, e1 * s]
            }
            Basis::Quartic => vec![
                one,
                e1,
                e2,
                e3,
                e1 * e1,
                e2 * e2,
                e3 * e3,
                e1 * e2,
                e1 * e3,
                e2 * e3,
            ],
            Basis::Sextic => {
                // the quartic's z, then the ten cubic monomials
                let mut z = Old(Basis::Quartic).eval(e);
                z.extend([
                    e1 * e1 * e1,
                    e2 * e2 * e2,
                    e3 * e3 * e3,
                    e1 * e1 * e2,
                    e1 * e1 * e3,
                    e1 * e2 * e2,
                    e2 * e2 * e3,
                    e1 * e3 * e3,
                    e2 * e3 * e3,
                    e1 * e2 * e3,
                ]);
                z
            }
        }
    }

    /// The monomials of a polynomial basis, in the order of [`Basis::eval`] (`None` for
    /// [`Basis::Trig`]). A test checks them against [`Basis::eval`].
    pub(super) fn monomials(&self) -> Option<&'static [Mono]> {
        use Mono::{Cubic, Lin, One, Quad};
        match self.0 {
            Basis::Quadratic => Some(&[Lin(0), Lin(1), Lin(2)]),
            Basis::Lifted => Some(&[
                One,
                Lin(0),
                Lin(1),
                Lin(2),
                Quad(0, 2),
                Quad(1, 2),
                Quad(2, 2),
            ]),
            Basis::Trig => None,
            Basis::Quartic => Some(&[
                One,
                Lin(0),
                Lin(1),
                Lin(2),
                Quad(0, 0),
                Quad(1, 1),
                Quad(2, 2),
                Quad(0, 1),
                Quad(0, 2),
                Quad(1, 2),
            ]),
            Basis::Sextic => Some(&[
                One,
                Lin(0),
                Lin(1),
                Lin(2),
                Quad(0, 0),
                Quad(1, 1),
                Quad(2, 2),
                Quad(0, 1),
                Quad(0, 2),
                Quad(1, 2),
                Cubic(0, 0, 0),
                Cubic(1, 1, 1),
                Cubic(2, 2, 2),
                Cubic(0, 0, 1),
                Cubic(0, 0, 2),
                Cubic(0, 1, 1),
                Cubic(1, 1, 2),
                Cubic(0, 2, 2),
                Cubic(1, 2, 2),
                Cubic(0, 1, 2),
            ]),
        }
    }

    /// The monomials of a basis whose span is closed under shifts `e ↦ c + e` (every
    /// monomial's divisors are in the basis too), each as the sorted indices of its factors
    /// (`e1 e3 ↦ [0, 2]`, `1 ↦ []`), in the order of [`Basis::eval`]. Then
    /// `z(c + d) = T(c) z(d)` with a matrix `T(c)` whose entries are products of the
    /// components of `c` (the bnb's shifted evaluation, `docs/math.md §9`). `None` for
    /// [`Basis::Trig`] (not polynomial) and [`Basis::Quadratic`] (no constant nor its
    /// divisors). A test checks the closure.
    pub(super) fn shift_monomials(&self) -> Option<Vec<Vec<usize>>> {
        if self.0 == Basis::Quadratic {
            return None;
        }
        Some(
            self.monomials()?
                .iter()
                .map(|m| match *m {
                    Mono::One => vec![],
                    Mono::Lin(a) => vec![a],
                    Mono::Quad(a, b) => vec![a, b],
                    Mono::Cubic(a, b, c) => vec![a, b, c],
                })
                .collect(),
        )
    }

    /// `z`, `J_z`, `∇²z` of a polynomial basis in closed form (for monomials of degree ≤ 2
    /// `J_z` is linear in `e` and `∇²z` constant: the same numbers the nested duals give
    /// without their products of zeros and ones; for the cubic monomials the same values up
    /// to rounding, [`cubic_derivatives`]); `None` for [`Basis::Trig`].
    pub(super) fn poly_derivatives<T: Scalar>(&self, e: &[T; 3]) -> Option<BasisDerivatives<T>> {
        let monos = self.monomials()?;
        let zero = T::from_f64(0.0);
        let one = T::from_f64(1.0);
        let two = T::from_f64(2.0);
        let n = monos.len();
        let mut z = Vec::with_capacity(n);
        let mut j = Vec::with_capacity(n);
        let mut h = Vec::with_capacity(n);
        for m in monos {
            let mut jr = [zero; 3];
            let mut hr = [[zero; 3]; 3];
            match *m {
                Mono::One => z.push(one),
                Mono::Lin(a) => {
                    z.push(e[a]);
                    jr[a] = one;
                }
                Mono::Quad(a, b) if a == b => {
                    z.push(e[a] * e[a]);
                    jr[a] = two * e[a];
                    hr[a][a] = two;
                }
                Mono::Quad(a, b) => {
                    z.push(e[a] * e[b]);
                    jr[a] = e[b];
                    jr[b] = e[a];
                    hr[a][b] = one;
                    hr[b][a] = one;
                }
                Mono::Cubic(a, b, c) => {
                    let (zk, j3, h3) = cubic_derivatives(e, a, b, c);
                    z.push(zk);
                    jr = j3;
                    hr = h3;
                }
            }
            j.push(jr);
            h.push(hr);
        }
        Some((z, j, h))
    }

    /// `z(e)` and its Jacobian rows `∂z_i/∂e` (closed form for the polynomial bases, else by
    /// forward-mode duals on [`Basis::eval`]).
    pub fn jacobian<T: Scalar>(&self, e: &[T; 3]) -> (Vec<T>, Vec<[T; 3]>) {
        if let Some((z, j, _)) = self.poly_derivatives(e) {
            return (z, j);
        }
        let zd = self.eval(&Dual::variables(e));
        let z = zd.iter().map(|x| x.v).collect();
        let j = zd.iter().map(|x| x.d).collect();
        (z, j)
    }

    /// `z(e)`, its Jacobian rows and the Hessians `∂²z_i/∂e²` (closed form for the polynomial
    /// bases, else nested duals on [`Basis::eval`]).
    pub fn second_derivatives<T: Scalar>(&self, e: &[T; 3]) -> BasisDerivatives<T> {
        if let Some(d) = self.poly_derivatives(e) {
            return d;
        }
        let zd = self.eval(&Dual::<Dual<T>>::variables2(e));
        let z = zd.iter().map(|x| x.v.v).collect();
        let j = zd.iter().map(|x| x.v.d).collect();
        let h = zd.iter().map(|x| [x.d[0].d, x.d[1].d, x.d[2].d]).collect();
        (z, j, h)
    }
}

/// A monomial of a polynomial basis: `1`, `e_a`, `e_a e_b` (`a ≤ b`) or `e_a e_b e_c`
/// (`a ≤ b ≤ c`).
#[derive(Debug, Clone, Copy)]
pub(super) enum Mono {
    One,
    Lin(usize),
    Quad(usize, usize),
    Cubic(usize, usize, usize),
}

impl Mono {
    /// Whether `z_k` contains `e_a` (so `∂z_k/∂e_a ≢ 0`).
    pub(super) fn contains(&self, a: usize) -> bool {
        match *self {
            Mono::One => false,
            Mono::Lin(b) => b == a,
            Mono::Quad(b, c) => b == a || c == a,
            Mono::Cubic(b, c, d) => b == a || c == a || d == a,
        }
    }

    /// Whether `∂²z_k/∂e_a∂e_b ≢ 0` (`a ≤ b`): one `e_a` and one further `e_b` divide it.
    pub(super) fn second_nonzero(&self, a: usize, b: usize) -> bool {
        let mut cnt = [0usize; 3];
        match *self {
            Mono::One | Mono::Lin(_) => return false,
            Mono::Quad(x, y) => {
                cnt[x] += 1;
                cnt[y] += 1;
            }
            Mono::Cubic(x, y, w) => {
                cnt[x] += 1;
                cnt[y] += 1;
                cnt[w] += 1;
            }
        }
        if a == b {
            cnt[a] >= 2
        } else {
            cnt[a] >= 1 && cnt[b] >= 1
        }
    }
}

/// `z_k = e_a e_b e_c` (`a ≤ b ≤ c`), its gradient and Hessian in closed form, each entry
/// one product of the form the verifier's cell evaluation uses (`bnb/eval.rs` writes the
/// same expressions): `z` as [`Basis::eval`] forms it, and, with `m_x` the multiplicity of
/// `e_x`, `∂z/∂e_x = m_x · (z without one e_x)`, `∂²z/∂e_x∂e_y` likewise.
#[allow(clippy::type_complexity)]
pub(crate) fn cubic_derivatives<T: Scalar>(
    e: &[T; 3],
    a: usize,
    b: usize,
    c: usize,
) -> (T, [T; 3], [[T; 3]; 3]) {
    let zero = T::from_f64(0.0);
    let z = e[a] * e[b] * e[c];
    let mut cnt = [0usize; 3];
    for x in [a, b, c] {
        cnt[x] += 1;
    }
    // the product of the remaining factors after removing `rm` (in increasing index order)
    let rest = |rm: &[usize]| -> Option<T> {
        let mut left = cnt;
        for &x in rm {
            if left[x] == 0 {
                return None;
            }
            left[x] -= 1;
        }
        let mut acc: Option<T> = None;
        for x in 0..3 {
            for _ in 0..left[x] {
                acc = Some(match acc {
                    None => e[x],
                    Some(v) => v * e[x],
                });
            }
        }
        Some(acc.unwrap_or(T::from_f64(1.0)))
    };
    let mut j = [zero; 3];
    let mut h = [[zero; 3]; 3];
    for x in 0..3 {
        if let Some(r) = rest(&[x]) {
            j[x] = r.mul_f64(cnt[x] as f64);
        }
        for y in x..3 {
            if let Some(r) = rest(&[x, y]) {
                let m = if x == y {
                    (cnt[x] * (cnt[x] - 1)) as f64
                } else {
                    (cnt[x] * cnt[y]) as f64
                };
                h[x][y] = r.mul_f64(m);
                h[y][x] = h[x][y];
            }
        }
    }
    (z, j, h)
}

/// `(V(e), ∇V(e), ∇²V(e))` with `∇²V = 2 J_zᵀ P J_z + 2 Σ_k (P z)_k ∇²z_k`.
pub(super) fn v_hessian<T: Scalar>(
    basis: Basis,
    p: &[f64],
    e: &[T; 3],
) -> (T, [T; 3], [[T; 3]; 3]) {
    if let Some(monos) = Old(basis).monomials() {
        return v_hessian_poly(monos, basis, p, e);
    }
    let (z, j, h) = Old(basis).second_derivatives(e);
    let n = z.len();
    let y = mat_vec(p, &z);
    let g = grad_from(&j, &y);
    let two = T::from_f64(2.0);
    // columns of J_z: c_a = (∂z_k/∂e_a)_k; P c_a
    let cols: Vec<Vec<T>> = (0..3).map(|a| (0..n).map(|k| j[k][a]).collect()).collect();
    let pc: Vec<Vec<T>> = cols.iter().map(|c| mat_vec(p, c)).collect();
    let mut hv = [[T::from_f64(0.0); 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            let mut acc = dot(&cols[a], &pc[b]);
            for k in 0..n {
                acc = acc + y[k] * h[k][a][b];
            }
            hv[a][b] = two * acc;
            hv[b][a] = hv[a][b];
        }
    }
    (dot(&z, &y), g, hv)
}

/// [`v_hessian`] for a polynomial basis, skipping the terms that are zero by the monomials'
/// structure (`∂z_k/∂e_a = 0` unless `z_k` contains `e_a`; `∂²z_k/∂e_a∂e_b = 0` unless
/// `z_k = e_a e_b`): the same sums without their zero terms.
fn v_hessian_poly<T: Scalar>(
    monos: &[Mono],
    basis: Basis,
    p: &[f64],
    e: &[T; 3],
) -> (T, [T; 3], [[T; 3]; 3]) {
    let (z, j, h) = Old(basis)
        .poly_derivatives(e)
        .expect("a polynomial basis has closed-form derivatives");
    let n = z.len();
    let y = mat_vec(p, &z);
    let two = T::from_f64(2.0);
    let zero = T::from_f64(0.0);
    let has = |k: usize, a: usize| monos[k].contains(a);
    // the monomials containing e_a
    let nz: [Vec<usize>; 3] = [0, 1, 2].map(|a| (0..n).filter(|&k| has(k, a)).collect());
    let mut g = [zero; 3];
    // P c_a with c_a = (∂z_k/∂e_a)_k, over its nonzero entries only
    let mut pc: [Vec<T>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for a in 0..3 {
        let mut acc = zero;
        for (t, &k) in nz[a].iter().enumerate() {
            let term = j[k][a] * y[k];
            acc = if t == 0 { term } else { acc + term };
        }
        g[a] = two * acc;
        pc[a] = (0..n)
            .map(|i| {
                let row = &p[i * n..(i + 1) * n];
                let mut acc = zero;
                for (t, &k) in nz[a].iter().enumerate() {
                    let term = j[k][a].mul_f64(row[k]);
                    acc = if t == 0 { term } else { acc + term };
                }
                acc
            })
            .collect();
    }
    let mut hv = [[zero; 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            let mut acc = zero;
            for (t, &i) in nz[a].iter().enumerate() {
                let term = j[i][a] * pc[b][i];
                acc = if t == 0 { term } else { acc + term };
            }
            for k in 0..n {
                if monos[k].second_nonzero(a, b) {
                    acc = acc + y[k] * h[k][a][b];
                }
            }
            hv[a][b] = two * acc;
            hv[b][a] = hv[a][b];
        }
    }
    (dot(&z, &y), g, hv)
}
