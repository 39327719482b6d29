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
//! is affine in `P` at a fixed point (see [`psi_coefficients`]). Each basis has one derived
//! table (`table.rs`): a polynomial basis is its list of monomial exponents (`monomial.rs`),
//! from which `z`, `J_z`, `∇²z`, the sparsity, the degrees and the shift table
//! `z(c + d) = T(c) z(d)` follow at compile time; the trig basis keeps its closed form
//! (`trig.rs`). `∇V` and `∇²V`
//! are then assembled from `z`, `J_z`, `∂²z` and `P`:
//! `∇V = 2 J_zᵀ P z`, `∇²V = 2 J_zᵀ P J_z + 2 Σ_k (P z)_k ∇²z_k`.

use crate::interval::Scalar;
use crate::model::{Gains, ParamBox, Theta};
use serde::{Deserialize, Serialize};
use thiserror::Error;

mod monomial;
mod table;
mod trig;

pub(crate) use table::{Derivs, Table, NMAX, SHIFT_MAX};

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
        self.table().n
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
    pub(crate) fn table(&self) -> &'static Table {
        match self {
            Basis::Quadratic => &monomial::QUADRATIC_TABLE,
            Basis::Lifted => &monomial::LIFTED_TABLE,
            Basis::Trig => &trig::TRIG_TABLE,
            Basis::Quartic => &monomial::QUARTIC_TABLE,
            Basis::Sextic => &monomial::SEXTIC_TABLE,
        }
    }

    /// `z`, `J_z`, `∇²z` at `e`, the one evaluation of every basis (`sc` = `(sin e3, cos e3)`
    /// if known, trig only): a polynomial table's [`Table::derivs`] with the table a
    /// constant, so that the compiler unrolls its loops into straight-line code; the trig
    /// closed form.
    #[inline(always)]
    pub(crate) fn derivs<T: Scalar>(&self, e: &[T; 3], sc: Option<(T, T)>) -> Derivs<T> {
        match self {
            Basis::Quadratic => monomial::QUADRATIC_TABLE.derivs(e),
            Basis::Lifted => monomial::LIFTED_TABLE.derivs(e),
            Basis::Trig => trig::derivs(e, sc),
            Basis::Quartic => monomial::QUARTIC_TABLE.derivs(e),
            Basis::Sextic => monomial::SEXTIC_TABLE.derivs(e),
        }
    }

    /// The basis with this [`Basis::name`].
    pub fn parse(s: &str) -> Option<Basis> {
        ALL_BASES.into_iter().find(|b| b.name() == s)
    }

    /// Indices `i` with `z_i = e_i` exactly (`e3` replaced by `sin e3` for [`Basis::Trig`]),
    /// in the order `e1, e2, e3`: the "linear part" `E_lin` used for `V ≥ t Σ z_i²`.
    pub fn linear_indices(&self) -> [usize; 3] {
        self.table().lin
    }

    /// Whether `z` contains `e1, e2, e3` themselves (not `sin e3`): then
    /// `V ≥ t ‖e‖²` follows from `P − t E_lin ⪰ 0`.
    pub fn contains_e_linearly(&self) -> bool {
        self.table().e_linear
    }

    /// Polynomial degree of each entry of `z` (`None` for [`Basis::Trig`]): `z(e/λ)` is
    /// `z(e)` with entry `i` divided by `λ^deg_i`, so `V(e/λ)` has the matrix
    /// `P_ij / λ^(deg_i + deg_j)`.
    pub fn degrees(&self) -> Option<Vec<i32>> {
        let exps = self.table().exponents()?;
        Some(exps.iter().map(|m| i32::from(m[0] + m[1] + m[2])).collect())
    }

    /// `z(e)`: the monomials of the basis's list, or the trig closed form.
    pub fn eval<T: Scalar>(&self, e: &[T; 3]) -> Vec<T> {
        let mut z = [T::from_f64(0.0); NMAX];
        match self {
            Basis::Quadratic => monomial::QUADRATIC_TABLE.z_into(e, &mut z),
            Basis::Lifted => monomial::LIFTED_TABLE.z_into(e, &mut z),
            Basis::Trig => z[..7].copy_from_slice(&trig::z(e, None)),
            Basis::Quartic => monomial::QUARTIC_TABLE.z_into(e, &mut z),
            Basis::Sextic => monomial::SEXTIC_TABLE.z_into(e, &mut z),
        }
        z[..self.dim()].to_vec()
    }

    /// `z(e)` and its Jacobian rows `∂z_i/∂e` (from the basis's table).
    pub fn jacobian<T: Scalar>(&self, e: &[T; 3]) -> (Vec<T>, Vec<[T; 3]>) {
        let t = self.table();
        let d = self.derivs(e, None);
        (d.z[..t.n].to_vec(), d.j[..t.n].to_vec())
    }

    /// `z(e)`, its Jacobian rows and the Hessians `∂²z_i/∂e²` (from the basis's table).
    pub fn second_derivatives<T: Scalar>(&self, e: &[T; 3]) -> BasisDerivatives<T> {
        let t = self.table();
        let d = self.derivs(e, None);
        let zero = T::from_f64(0.0);
        let mut h = vec![[[zero; 3]; 3]; t.n];
        for (i, he) in t.hess().iter().enumerate() {
            h[he.k][he.a][he.b] = d.hz[i];
            h[he.k][he.b][he.a] = d.hz[i];
        }
        (d.z[..t.n].to_vec(), d.j[..t.n].to_vec(), h)
    }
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

/// `(V(e), ∇V(e), ∇²V(e))` with `∇²V = 2 J_zᵀ P J_z + 2 Σ_k (P z)_k ∇²z_k`, the sums over
/// the basis's structurally nonzero derivatives only (its table's sparsity).
#[allow(clippy::needless_range_loop)] // index loops read like the sums
pub fn v_hessian<T: Scalar>(basis: Basis, p: &[f64], e: &[T; 3]) -> (T, [T; 3], [[T; 3]; 3]) {
    let t = basis.table();
    let d = basis.derivs(e, None);
    let n = t.n;
    let z = &d.z[..n];
    let y = mat_vec(p, z);
    let two = T::from_f64(2.0);
    let zero = T::from_f64(0.0);
    // the sum of f(k) over the k of nz, from its first term
    let sum = |nz: &[usize], f: &dyn Fn(usize) -> T| {
        let mut acc = zero;
        for (i, &k) in nz.iter().enumerate() {
            acc = if i == 0 { f(k) } else { acc + f(k) };
        }
        acc
    };
    let mut g = [zero; 3];
    // P c_a with c_a = (∂z_k/∂e_a)_k, over its nonzero entries only
    let mut pc = [[zero; NMAX]; 3];
    for a in 0..3 {
        let nz = t.nz(a);
        g[a] = two * sum(nz, &|k| d.j[k][a] * y[k]);
        for i in 0..n {
            let row = &p[i * n..(i + 1) * n];
            pc[a][i] = sum(nz, &|k| d.j[k][a].mul_f64(row[k]));
        }
    }
    let mut hv = [[zero; 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            let mut acc = sum(t.nz(a), &|i| d.j[i][a] * pc[b][i]);
            for (i, h) in t.hess().iter().enumerate() {
                if (h.a, h.b) == (a, b) {
                    acc = acc + y[h.k] * d.hz[i];
                }
            }
            hv[a][b] = two * acc;
            hv[b][a] = hv[a][b];
        }
    }
    (dot(z, &y), g, hv)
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
#[non_exhaustive]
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
