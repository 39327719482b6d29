//! Named bases `z(e)` for `V(e) = z(e)ᵀ P z(e)`, the error dynamics written once for every
//! [`Scalar`], and the candidate a search hands to the verifier (`docs/math.md §9`).
//!
//! Each basis is a fixed vector of smooth functions of `e = (e1, e2, e3)`; `V` is linear in
//! the symmetric matrix `P`, so one SDP machinery serves all of them, and
//!
//! ```text
//! ψ(θ, e) = ∇V(e)·F(θ, e) + α (V(e) − 1),     F = f(θ, e) + B w(θ),  w = −v σ,
//!         = Σ_ij P_ij M_ij(θ, e) − α,           M = z gᵀ + g zᵀ + α z zᵀ,  g = J_z(e) F(θ, e)
//! ```
//!
//! is affine in `P` at a fixed point (see [`psi_coefficients`]). Derivatives of `z` come from
//! forward-mode duals ([`Dual`]) applied to the one definition [`Basis::eval`]; `∇V` and `∇²V`
//! are then assembled from `z`, `J_z`, `∂²z` and `P`:
//! `∇V = 2 J_zᵀ P z`, `∇²V = 2 J_zᵀ P J_z + 2 Σ_k (P z)_k ∇²z_k`.

use crate::interval::{Dual, Scalar};
use crate::model::{Gains, ParamBox, Theta};
use serde::{Deserialize, Serialize};
use thiserror::Error;

mod monomial;
mod table;
mod trig;

pub(crate) use table::Table;
#[cfg(test)]
use table::NMAX;

/// A named basis `z(e)` (the JSON names are the lowercase variant names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Basis {
    /// `z = (e1, e2, e3)`: V is the quadratic form `eᵀPe`.
    Quadratic,
    /// `z = (1, e1, e2, e3, e1 e3, e2 e3, e3²)`.
    Lifted,
    /// `z = (1, e1, e2, sin e3, 1 − cos e3, e2 sin e3, e1 sin e3)`: V is 2π-periodic in `e3`.
    Trig,
    /// `z = (1, e1, e2, e3, e1², e2², e3², e1 e2, e1 e3, e2 e3)`: V is a quartic polynomial.
    Quartic,
    /// The quartic's `z` followed by the ten cubic monomials `e1³, e2³, e3³, e1² e2, e1² e3,
    /// e1 e2², e2² e3, e1 e3², e2 e3², e1 e2 e3`: V is a sextic polynomial (every monomial of
    /// degree ≤ 3 in `z`; the quartic's V is the sextic's with the cubic block zero).
    Sextic,
}

/// Every basis, in a fixed order.
pub const ALL_BASES: [Basis; 5] = [
    Basis::Quadratic,
    Basis::Lifted,
    Basis::Trig,
    Basis::Quartic,
    Basis::Sextic,
];

impl Basis {
    /// Length of `z`.
    pub fn dim(&self) -> usize {
        match self {
            Basis::Quadratic => 3,
            Basis::Lifted | Basis::Trig => 7,
            Basis::Quartic => 10,
            Basis::Sextic => 20,
        }
    }

    /// The JSON / command-line name.
    pub fn name(&self) -> &'static str {
        match self {
            Basis::Quadratic => "quadratic",
            Basis::Lifted => "lifted",
            Basis::Trig => "trig",
            Basis::Quartic => "quartic",
            Basis::Sextic => "sextic",
        }
    }

    /// The basis's derived [`Table`] (its monomials' list for a polynomial basis).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn table(&self) -> &'static Table {
        match self {
            Basis::Quadratic => &monomial::QUADRATIC_TABLE,
            Basis::Lifted => &monomial::LIFTED_TABLE,
            Basis::Trig => &trig::TRIG_TABLE,
            Basis::Quartic => &monomial::QUARTIC_TABLE,
            Basis::Sextic => &monomial::SEXTIC_TABLE,
        }
    }

    /// The basis with this [`Basis::name`].
    pub fn parse(s: &str) -> Option<Basis> {
        ALL_BASES.into_iter().find(|b| b.name() == s)
    }

    /// Indices `i` with `z_i = e_i` exactly (`e3` replaced by `sin e3` for [`Basis::Trig`]),
    /// in the order `e1, e2, e3`: the "linear part" `E_lin` used for `V ≥ t Σ z_i²`.
    pub fn linear_indices(&self) -> [usize; 3] {
        match self {
            Basis::Quadratic => [0, 1, 2],
            Basis::Lifted | Basis::Trig | Basis::Quartic | Basis::Sextic => [1, 2, 3],
        }
    }

    /// Whether `z` contains `e1, e2, e3` themselves (not `sin e3`): then
    /// `V ≥ t ‖e‖²` follows from `P − t E_lin ⪰ 0`.
    pub fn contains_e_linearly(&self) -> bool {
        !matches!(self, Basis::Trig)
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
        match self {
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
                let mut z = Basis::Quartic.eval(e);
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
    fn monomials(&self) -> Option<&'static [Mono]> {
        use Mono::{Cubic, Lin, One, Quad};
        match self {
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
    pub(crate) fn shift_monomials(&self) -> Option<Vec<Vec<usize>>> {
        if *self == Basis::Quadratic {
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
    fn poly_derivatives<T: Scalar>(&self, e: &[T; 3]) -> Option<BasisDerivatives<T>> {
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
enum Mono {
    One,
    Lin(usize),
    Quad(usize, usize),
    Cubic(usize, usize, usize),
}

impl Mono {
    /// Whether `z_k` contains `e_a` (so `∂z_k/∂e_a ≢ 0`).
    fn contains(&self, a: usize) -> bool {
        match *self {
            Mono::One => false,
            Mono::Lin(b) => b == a,
            Mono::Quad(b, c) => b == a || c == a,
            Mono::Cubic(b, c, d) => b == a || c == a || d == a,
        }
    }

    /// Whether `∂²z_k/∂e_a∂e_b ≢ 0` (`a ≤ b`): one `e_a` and one further `e_b` divide it.
    fn second_nonzero(&self, a: usize, b: usize) -> bool {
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
pub(super) fn cubic_derivatives<T: Scalar>(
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

/// `(z, rows ∂z_i/∂e, Hessians ∂²z_i/∂e²)`, as returned by [`Basis::second_derivatives`].
pub type BasisDerivatives<T> = (Vec<T>, Vec<[T; 3]>, Vec<[[T; 3]; 3]>);

/// `P z` for the row-major `n × n` matrix `p`.
pub fn mat_vec<T: Scalar>(p: &[f64], z: &[T]) -> Vec<T> {
    let n = z.len();
    (0..n)
        .map(|i| {
            let row = &p[i * n..(i + 1) * n];
            let mut acc = z[0].mul_f64(row[0]);
            for k in 1..n {
                acc = acc + z[k].mul_f64(row[k]);
            }
            acc
        })
        .collect()
}

fn dot<T: Scalar>(a: &[T], b: &[T]) -> T {
    let mut acc = a[0] * b[0];
    for k in 1..a.len() {
        acc = acc + a[k] * b[k];
    }
    acc
}

/// `V(e) = z(e)ᵀ P z(e)`.
pub fn v_value<T: Scalar>(basis: Basis, p: &[f64], e: &[T; 3]) -> T {
    let z = basis.eval(e);
    dot(&z, &mat_vec(p, &z))
}

/// `(V(e), ∇V(e))` with `∇V = 2 J_zᵀ P z`.
pub fn v_gradient<T: Scalar>(basis: Basis, p: &[f64], e: &[T; 3]) -> (T, [T; 3]) {
    let (z, j) = basis.jacobian(e);
    let y = mat_vec(p, &z);
    (dot(&z, &y), grad_from(&j, &y))
}

fn grad_from<T: Scalar>(j: &[[T; 3]], y: &[T]) -> [T; 3] {
    let two = T::from_f64(2.0);
    let mut g = [T::from_f64(0.0); 3];
    for (a, ga) in g.iter_mut().enumerate() {
        let mut acc = j[0][a] * y[0];
        for k in 1..y.len() {
            acc = acc + j[k][a] * y[k];
        }
        *ga = two * acc;
    }
    g
}

/// `(V(e), ∇V(e), ∇²V(e))` with `∇²V = 2 J_zᵀ P J_z + 2 Σ_k (P z)_k ∇²z_k`.
pub fn v_hessian<T: Scalar>(basis: Basis, p: &[f64], e: &[T; 3]) -> (T, [T; 3], [[T; 3]; 3]) {
    if let Some(monos) = basis.monomials() {
        return v_hessian_poly(monos, basis, p, e);
    }
    let (z, j, h) = basis.second_derivatives(e);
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
    let (z, j, h) = basis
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

/// `F(θ, e) = f(θ, e) + B w(θ)` with `w = −v σ` (`docs/math.md §1`), for every [`Scalar`].
pub fn error_rhs<T: Scalar>(gains: &Gains, th: &Theta, e: &[T; 3]) -> [T; 3] {
    let (s, c) = e[2].sin_cos();
    error_rhs_with_trig(gains, th, e, s, c)
}

/// [`error_rhs`] with `sin e3`, `cos e3` supplied by the caller (the verifier computes them
/// once per cell for all 8 corners of Θ). The one definition of the dynamics here.
pub fn error_rhs_with_trig<T: Scalar>(
    gains: &Gains,
    th: &Theta,
    e: &[T; 3],
    sin_e3: T,
    cos_e3: T,
) -> [T; 3] {
    // Every product is formed in T (a product of two f64 data is never passed to from_f64),
    // so for T = Interval the result encloses the exact value for the f64 gains and θ.
    let c = T::from_f64;
    let [e1, e2, e3] = *e;
    let (v, sigma) = (th.v_ref, th.sigma);
    let (k1, k2, k3) = (gains.k1(), gains.k2(), gains.k3());
    let k2v_e2 = e2.mul_f64(k2).mul_f64(v);
    let k3_e3 = e3.mul_f64(k3);
    let om = c(th.omega_ref) + k2v_e2 + k3_e3;
    [
        -e1.mul_f64(k1) + e2 * om + (cos_e3 - c(1.0)).mul_f64(v),
        -(e1 * (om + c(k1).mul_f64(sigma))) + sin_e3.mul_f64(v) - c(v).mul_f64(sigma),
        -k2v_e2 - k3_e3,
    ]
}

/// The coefficients of `ψ` at a point as a linear function of `P`:
/// `ψ(θ, e) = Σ_ij P_ij M_ij − α` with the symmetric `M = z gᵀ + g zᵀ + α z zᵀ`,
/// `g = J_z(e) F(θ, e)`; returned row-major (`dim × dim`).
pub fn psi_coefficients(
    basis: Basis,
    gains: &Gains,
    th: &Theta,
    alpha: f64,
    e: &[f64; 3],
) -> Vec<f64> {
    let (z, j) = basis.jacobian(e);
    let f = error_rhs(gains, th, e);
    let g: Vec<f64> = j
        .iter()
        .map(|r| r[0] * f[0] + r[1] * f[1] + r[2] * f[2])
        .collect();
    let n = z.len();
    let mut m = vec![0.0; n * n];
    for a in 0..n {
        for b in 0..n {
            m[a * n + b] = z[a] * g[b] + g[a] * z[b] + alpha * z[a] * z[b];
        }
    }
    m
}

/// Why a [`ShellCandidate`] is malformed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ShellError {
    /// `p` does not have `dim²` entries.
    #[error("P has {got} entries, the {basis} basis needs {want}")]
    WrongSize {
        /// Basis name.
        basis: &'static str,
        /// Entries given.
        got: usize,
        /// `dim²`.
        want: usize,
    },
    /// `P` is not exactly symmetric.
    #[error("P is not symmetric at ({0}, {1})")]
    NotSymmetric(usize, usize),
    /// A number that must be finite (and, for α and γ_b − 1, positive) is not.
    #[error("{name} = {value} is invalid: {rule}")]
    Invalid {
        /// Name of the number.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule.
        rule: &'static str,
    },
}

/// A candidate certificate `V = z(e)ᵀ P z(e)` with rate `α` and basin level `γ_b`, for the
/// gains and the parameter box it claims (what a search produces, what the verifier checks).
#[derive(Debug, Clone, PartialEq)]
pub struct ShellCandidate {
    /// The basis `z`.
    pub basis: Basis,
    /// Symmetric `P`, row-major, `dim × dim`.
    pub p: Vec<f64>,
    /// Decay rate in `V̇ ≤ −α (V − 1)`.
    pub alpha: f64,
    /// Basin level `γ_b > 1`: the shell is `{1 ≤ V ≤ γ_b}`.
    pub gamma_b: f64,
    /// Controller gains.
    pub gains: Gains,
    /// Parameter box Θ.
    pub pbox: ParamBox,
}

impl ShellCandidate {
    /// Checks sizes, exact symmetry of `P`, finiteness, `α > 0`, `γ_b > 1`.
    pub fn validate(&self) -> Result<(), ShellError> {
        let n = self.basis.dim();
        if self.p.len() != n * n {
            return Err(ShellError::WrongSize {
                basis: self.basis.name(),
                got: self.p.len(),
                want: n * n,
            });
        }
        for (k, &x) in self.p.iter().enumerate() {
            if !x.is_finite() {
                return Err(ShellError::Invalid {
                    name: "P entry",
                    value: x,
                    rule: "finite",
                });
            }
            let (i, j) = (k / n, k % n);
            if self.p[j * n + i] != x {
                return Err(ShellError::NotSymmetric(i.min(j), i.max(j)));
            }
        }
        if !(self.alpha.is_finite() && self.alpha > 0.0) {
            return Err(ShellError::Invalid {
                name: "alpha",
                value: self.alpha,
                rule: "finite and > 0",
            });
        }
        if !(self.gamma_b.is_finite() && self.gamma_b > 1.0) {
            return Err(ShellError::Invalid {
                name: "gamma_b",
                value: self.gamma_b,
                rule: "finite and > 1",
            });
        }
        Ok(())
    }

    /// `V(e)`.
    pub fn v<T: Scalar>(&self, e: &[T; 3]) -> T {
        v_value(self.basis, &self.p, e)
    }

    /// `ψ(θ, e) = ∇V·F + α (V − 1)` in f64 (for sampling; not a proof).
    pub fn psi(&self, th: &Theta, e: &[f64; 3]) -> f64 {
        let (v, g) = v_gradient(self.basis, &self.p, e);
        let f = error_rhs(&self.gains, th, e);
        g[0] * f[0] + g[1] * f[1] + g[2] * f[2] + self.alpha * (v - 1.0)
    }

    /// `max` of [`ShellCandidate::psi`] over the 8 corners of Θ, with the corner.
    pub fn psi_max_corner(&self, e: &[f64; 3]) -> (f64, Theta) {
        let mut best = (f64::NEG_INFINITY, Theta::default());
        for th in self.pbox.corners() {
            let p = self.psi(&th, e);
            if p > best.0 {
                best = (p, th);
            }
        }
        best
    }
}

#[cfg(test)]
mod tests;
