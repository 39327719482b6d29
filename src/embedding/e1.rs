//! E1 — exact quasi-LPV factorizations of the *nonlinear* nominal error dynamics on a
//! bounded domain (docs/math.md §2).
//!
//! # What is claimed
//!
//! Let `D` be an [`E1Domain`] (a box `|e_i| ≤ d_i` with `d3 < π`), Θ the parameter box of
//! [`ParamBox`], and `F` a [`Factorization`]. For the intervals `I` returned by
//! [`e1_intervals`] (or any intervals accepted by [`check_intervals_exact`]) and the
//! vertex matrices `A_j` built from them by [`e1_vertices`] / [`e1_vertices_exact`]:
//!
//! > for every `e ∈ D` and every `θ ∈ Θ`, `f(θ, e) = Ã_F(θ, e) e` **exactly**, and
//! > `Ã_F(θ, e) ∈ conv{A_j}`.
//!
//! Consequently, if `A_jᵀP + PA_j ⪯ −c3 I` at every vertex, then `V = eᵀPe` satisfies
//! `V̇ = eᵀ(ÃᵀP + PÃ)e ≤ −c3‖e‖²` along the nominal dynamics for every `e ∈ D` and every
//! admissible `θ(t)` (arbitrarily fast variation: the bound is pointwise in time). Nothing is
//! claimed for `e ∉ D`; a certificate built on E1 must keep its trajectories in `D` (Lemma 1's
//! basin, or an invariant sublevel set inside `D`).
//!
//! # Why it is sound
//!
//! 1. *Exact factorization.* Each [`Factorization`] writes `f = Ã(θ, e) e` with entries that
//!    are polynomials in a few scalar functions of `(θ, e)` — the *parameters* of
//!    [`E1Param`]: `v = v_ref`, `Ω = ω_ref + k2 v e2 + k3 e3` (the commanded turn rate),
//!    `σ`, `s = sin e3 / e3`, `c = (cos e3 − 1)/e3`, and a few derived ones. The identity
//!    `f = Ãe` is algebra (checked on samples by the tests to 1e-13 for every variant).
//! 2. *Parameter ranges.* Every parameter that a factorization's vertices use lies, for all
//!    `e ∈ D`, `θ ∈ Θ`, in its interval of `I`. The interval ends are computed in exact
//!    rationals from the domain with bounds on the proven side (below) and rounded outward to
//!    f64 ([`exact::to_f64_down`], [`exact::to_f64_up`]); [`check_intervals_exact`] re-derives them exactly.
//!    * A parameter `a + cᵀe` with `c` fixed ranges over `a ± h_D(c)`, where the support
//!      function is `h_D(c) = Σ |c_i| d_i` on the box.
//!      For `Ω − ω_ref = k2 v e2 + k3 e3` the direction `c(v) = (0, k2 v, k3)` depends on `v`;
//!      `v ↦ h_D(c(v))` is convex (a support function of an affine function of `v`), so its
//!      maximum over `[μ, M_v]` is attained at `v ∈ {μ, M_v}`, and both ends are taken.
//!    * `s(x) = sin x / x` is even and decreasing on `[0, 4] ⊃ [0, π)`, so on `|x| ≤ d3`,
//!      `s ∈ [s(d3), 1]`; the lower end is [`exact::sinc_lower`] at a rational `D3 ≥ d3`.
//!      `c(x)` is odd and `|c|` is **not** monotone on `[0, π)` (it peaks at `x ≈ 2.331`), so
//!      `|c| ≤ sup_{0≤x≤D3} (1 − cos x)/x`, bounded by
//!      [`exact::one_minus_cos_over_x_sup_upper`].
//!    * Products are bounded by their signs: `v > 0`, `s ≤ 1`, so `v s ∈ [min(μ s_lo, M_v s_lo),
//!      M_v]` and `|v c| ≤ M_v c_hi`.
//! 3. *Vertex hull.* Every entry of `Ã_F` is *multi-affine* in the factorization's parameters
//!    (affine in each one separately; e.g. `v·s` is allowed, `v²` is not). A multi-affine map
//!    on a box is the tensor-product (multilinear) convex combination of its values at the
//!    corners, so `Ã_F ∈ conv{A_j}` where `A_j` are its values at the corners of `I`. The
//!    tests reconstruct `Ã` from the vertices with these weights.
//!
//! docs/math.md's own choice ([`Factorization::Standard`]) treats `p = v s` and `q = v c` as
//! independent of `v`; [`Factorization::Bilinear`] keeps `v·s`, `v·c` as products, which has
//! the same 32 corners and a strictly smaller hull (it reduces to E0 as `D → {0}` for every
//! box, the Standard one only when `μ = M_v`).
//!
//! # Vertex order
//!
//! Corners enumerate the parameters of [`Factorization::params`] in that order, the first
//! slowest, the lower end before the upper end. A parameter whose interval is a single point
//! (`lo == hi` exactly, e.g. `v` when `μ = M_v`) contributes one value instead of two, so
//! a factorization with `n` parameters of which `m` are degenerate has `2^(n−m)` vertices.
//! The exact and the f64 enumerations use the same rule on the same stated ends, so they list
//! the same corners in the same order.

use nalgebra::{Matrix3, Vector3};
use num_traits::{One, Signed, Zero};
use thiserror::Error;

use crate::exact::{self, to_f64_down, to_f64_up, ExactError, QMat, Q};
use crate::model::{Gains, InvalidValue, ParamBox};

#[cfg(test)]
mod tests;

// ---------------------------------------------------------------------------------------------
// Domains
// ---------------------------------------------------------------------------------------------

/// A domain of the error `e` on which an E1 model is built: symmetric (`−D = D`), compact
/// and convex. The certificate searches use boxes only (the E1 domain iteration of the
/// ellipsoid search grows and shrinks a box; Lemma 1's ball lies in its box).
#[derive(Debug, Clone, PartialEq)]
pub enum E1Domain {
    /// The box `|e_i| ≤ d_i` (`d_i ≥ 0`, finite, `d3 < π`).
    Box([f64; 3]),
}

impl E1Domain {
    /// The box `|e_i| ≤ d` for all `i`. It contains the ball `‖e‖ ≤ d`, so a model valid on
    /// this box is valid on the ball.
    pub fn ball(d: f64) -> Self {
        E1Domain::Box([d; 3])
    }

    /// Half-widths of the smallest box containing the domain, each rounded up (`d_i` for a
    /// box).
    ///
    /// # Errors
    /// The domain violates one of its rules (see [`E1Domain`]).
    pub fn bounding_box(&self) -> Result<[f64; 3], E1Error> {
        let dom = QDomain::new(self)?;
        let mut out = [0.0; 3];
        for (i, o) in out.iter_mut().enumerate() {
            *o = to_f64_up(&dom.half_width_upper(i)?);
        }
        Ok(out)
    }

    /// Whether `e` lies in the domain, evaluated in f64 (for sampling and tests; not a
    /// sound decision near the boundary).
    pub fn contains(&self, e: &Vector3<f64>) -> bool {
        match self {
            E1Domain::Box(d) => (0..3).all(|i| e[i].abs() <= d[i]),
        }
    }
}

/// A domain or input that violates a documented rule of E1.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum E1Error {
    /// A value that breaks a rule (not finite, or out of its range, e.g. `d_i >= 0`).
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
    /// The heading extent of the domain reaches π: `sin e3 / e3` is no longer bounded away
    /// from 0 and the model is useless (and its bounds are proven only below π).
    #[error("heading extent d3 = {d3} violates the rule d3 < π")]
    HeadingTooLarge {
        /// The (upper bound of the) heading extent.
        d3: f64,
    },
    /// An interval end does not fit in an f64.
    #[error("interval end of {name} is not representable as a finite f64")]
    Overflow {
        /// The parameter.
        name: &'static str,
    },
    /// A certificate's E1 record is malformed (a missing, extra or inverted interval).
    #[error("{0}")]
    MalformedRecord(String),
    /// An exact computation rejected its input.
    #[error(transparent)]
    Exact(#[from] ExactError),
}

fn qf(name: &'static str, x: f64) -> Result<Q, E1Error> {
    exact::q(x).map_err(|_| InvalidValue::not_finite(name, x).into())
}

/// The domain in exact rationals, validated.
enum QDomain {
    Box([Q; 3]),
}

impl QDomain {
    fn new(domain: &E1Domain) -> Result<Self, E1Error> {
        const NAMES: [&str; 3] = ["d1", "d2", "d3"];
        let dom = match domain {
            E1Domain::Box(d) => {
                let mut out: [Q; 3] = Default::default();
                for i in 0..3 {
                    out[i] = qf(NAMES[i], d[i])?;
                    if d[i] < 0.0 {
                        return Err(InvalidValue::new(NAMES[i], d[i], "d_i >= 0").into());
                    }
                }
                QDomain::Box(out)
            }
        };
        let d3 = dom.half_width_upper(2)?;
        if d3 >= exact::pi_lower() {
            return Err(E1Error::HeadingTooLarge {
                d3: exact::to_f64(&d3),
            });
        }
        Ok(dom)
    }

    /// A rational `≥ h_D(c) = max_{e∈D} cᵀe` (exact on the box).
    fn support_upper(&self, c: &[Q; 3]) -> Result<Q, E1Error> {
        match self {
            QDomain::Box(d) => Ok((0..3).map(|i| c[i].abs() * &d[i]).sum()),
        }
    }

    /// Whether `h_D(c) ≤ b`, decided exactly.
    fn support_le(&self, c: &[Q; 3], b: &Q) -> bool {
        match self {
            QDomain::Box(d) => (0..3).map(|i| c[i].abs() * &d[i]).sum::<Q>() <= *b,
        }
    }

    /// A rational `≥ max_{e∈D} |e_i|`.
    fn half_width_upper(&self, i: usize) -> Result<Q, E1Error> {
        let mut c: [Q; 3] = Default::default();
        c[i] = Q::one();
        self.support_upper(&c)
    }
}

// ---------------------------------------------------------------------------------------------
// Parameters and factorizations
// ---------------------------------------------------------------------------------------------

/// A scalar function of `(θ, e)` that enters an E1 vertex formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum E1Param {
    /// `v = v_ref ∈ [μ, M_v]`.
    V,
    /// `Ω = ω_ref + k2 v e2 + k3 e3`, the commanded turn rate.
    Omega,
    /// `σ ∈ [−M_σ, M_σ]`.
    Sigma,
    /// `s = sin e3 / e3` (1 at 0).
    S,
    /// `c = (cos e3 − 1)/e3` (0 at 0).
    C,
    /// `p = v s`.
    P,
    /// `q = v c`.
    Q,
    /// `Ω₁ = ω_ref + k2 v e2` (Ω without its `k3 e3` part).
    Omega1,
    /// `r1 = k3 e2 + v c`.
    R1,
    /// `r2 = v s − k3 e1`.
    R2,
}

impl E1Param {
    /// All parameters, in the order of the fields of [`E1Params`].
    pub const ALL: [E1Param; 10] = [
        E1Param::V,
        E1Param::Omega,
        E1Param::Sigma,
        E1Param::S,
        E1Param::C,
        E1Param::P,
        E1Param::Q,
        E1Param::Omega1,
        E1Param::R1,
        E1Param::R2,
    ];

    /// Short name (`"v"`, `"omega"`, `"sigma"`, `"s"`, `"c"`, `"p"`, `"q"`, `"omega1"`,
    /// `"r1"`, `"r2"`), as in the fields of [`E1Params`].
    pub fn name(&self) -> &'static str {
        match self {
            E1Param::V => "v",
            E1Param::Omega => "omega",
            E1Param::Sigma => "sigma",
            E1Param::S => "s",
            E1Param::C => "c",
            E1Param::P => "p",
            E1Param::Q => "q",
            E1Param::Omega1 => "omega1",
            E1Param::R1 => "r1",
            E1Param::R2 => "r2",
        }
    }
}

/// One value (`T` a number) or one interval (`T = [f64; 2]`, `[lo, hi]`) per E1 parameter.
/// See [`E1Param`] for the definitions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct E1Params<T> {
    /// `v = v_ref`.
    pub v: T,
    /// `Ω = ω_ref + k2 v e2 + k3 e3`.
    pub omega: T,
    /// `σ`.
    pub sigma: T,
    /// `s = sin e3 / e3`.
    pub s: T,
    /// `c = (cos e3 − 1)/e3`.
    pub c: T,
    /// `p = v s`.
    pub p: T,
    /// `q = v c`.
    pub q: T,
    /// `Ω₁ = ω_ref + k2 v e2`.
    pub omega1: T,
    /// `r1 = k3 e2 + v c`.
    pub r1: T,
    /// `r2 = v s − k3 e1`.
    pub r2: T,
}

/// Sound intervals `[lo, hi]` of every E1 parameter over a domain and a parameter box.
pub type E1Intervals = E1Params<[f64; 2]>;

impl<T> E1Params<T> {
    /// The entry of parameter `p`.
    pub fn get(&self, p: E1Param) -> &T {
        match p {
            E1Param::V => &self.v,
            E1Param::Omega => &self.omega,
            E1Param::Sigma => &self.sigma,
            E1Param::S => &self.s,
            E1Param::C => &self.c,
            E1Param::P => &self.p,
            E1Param::Q => &self.q,
            E1Param::Omega1 => &self.omega1,
            E1Param::R1 => &self.r1,
            E1Param::R2 => &self.r2,
        }
    }

    /// The entry of parameter `p`, mutably.
    pub fn get_mut(&mut self, p: E1Param) -> &mut T {
        match p {
            E1Param::V => &mut self.v,
            E1Param::Omega => &mut self.omega,
            E1Param::Sigma => &mut self.sigma,
            E1Param::S => &mut self.s,
            E1Param::C => &mut self.c,
            E1Param::P => &mut self.p,
            E1Param::Q => &mut self.q,
            E1Param::Omega1 => &mut self.omega1,
            E1Param::R1 => &mut self.r1,
            E1Param::R2 => &mut self.r2,
        }
    }

    /// Applies `f` to every entry.
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> E1Params<U> {
        E1Params {
            v: f(&self.v),
            omega: f(&self.omega),
            sigma: f(&self.sigma),
            s: f(&self.s),
            c: f(&self.c),
            p: f(&self.p),
            q: f(&self.q),
            omega1: f(&self.omega1),
            r1: f(&self.r1),
            r2: f(&self.r2),
        }
    }
}

impl E1Params<f64> {
    /// The parameter values at one `(θ, e)`: the point whose image under [`e1_vertex`] is
    /// `Ã(θ, e)`. `s` and `c` are evaluated accurately near 0 (`c = −2 sin²(e3/2)/e3`).
    pub fn at(gains: &Gains, th: &crate::model::Theta, e: &Vector3<f64>) -> Self {
        let (k2, k3) = (gains.k2(), gains.k3());
        let v = th.v_ref;
        let x = e[2];
        let (s, c) = if x == 0.0 {
            (1.0, 0.0)
        } else {
            let h = (0.5 * x).sin();
            (x.sin() / x, -2.0 * h * h / x)
        };
        let omega1 = th.omega_ref + k2 * v * e[1];
        E1Params {
            v,
            omega: omega1 + k3 * x,
            sigma: th.sigma,
            s,
            c,
            p: v * s,
            q: v * c,
            omega1,
            r1: k3 * e[1] + v * c,
            r2: v * s - k3 * e[0],
        }
    }
}

/// How `f(θ, e)` is written as `Ã(θ, e) e`. All variants are exact; they differ in which
/// parameters carry the nonlinearity and hence in the size of the vertex hull.
///
/// Measured (`examples/e1_survey.rs`, straight-line boxes, k = (1, 22, 0.8)): a common
/// quadratic Lyapunov function exists on ball domains up to `d ≈ 0.76` with `Standard` /
/// `Bilinear` (identical there, `v` being a single point), but only up to `d ≈ 0.05` with
/// `MovedK3` and `d ≈ 0.12` with `MovedK3Skew`: splitting the turn rate costs far more than
/// the `k3 d3` it removes from `Ω`. Prefer [`Factorization::Bilinear`].
/// JSON: `"standard"`, `"bilinear"`, `"moved-k3"`, `"moved-k3-skew"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Factorization {
    /// docs/math.md §2 literally: parameters `(v, Ω, σ, p, q)`, 32 corners,
    /// `Ã = [[−k1, Ω, q], [−(Ω + k1σ), 0, p], [0, −k2 v, −k3]]`.
    Standard,
    /// The same `Ã` with `p = v·s`, `q = v·c` kept as products: parameters `(v, Ω, σ, s, c)`,
    /// 32 corners, `Ã = [[−k1, Ω, v c], [−(Ω + k1σ), 0, v s], [0, −k2 v, −k3]]`. Its hull is
    /// contained in the Standard one.
    Bilinear,
    /// `k3 e3·e2` of `f1` moved from column 2 to column 3 (adds `N(e) = (0, −k3 e3, k3 e2)` to
    /// row 1): parameters `(v, Ω, σ, Ω₁, s, r1)`, 64 corners,
    /// `Ã = [[−k1, Ω₁, r1], [−(Ω + k1σ), 0, v s], [0, −k2 v, −k3]]`. Rows 1 and 2 no longer
    /// share their turn-rate parameter.
    MovedK3,
    /// The same move in both rows (row 2 also moves `−k3 e3·e1` from column 1 to column 3,
    /// adding `(k3 e3, 0, −k3 e1)`), which keeps the skew pair `(Ω₁, −Ω₁)`: parameters
    /// `(v, σ, Ω₁, r1, r2)`, 32 corners, `Ã = [[−k1, Ω₁, r1], [−(Ω₁ + k1σ), 0, r2], [0, −k2 v, −k3]]`.
    MovedK3Skew,
}

impl Factorization {
    /// Every variant, in a fixed order.
    pub const ALL: [Factorization; 4] = [
        Factorization::Standard,
        Factorization::Bilinear,
        Factorization::MovedK3,
        Factorization::MovedK3Skew,
    ];

    /// Name for reports and files (`"standard"`, `"bilinear"`, `"moved-k3"`,
    /// `"moved-k3-skew"`).
    pub fn name(&self) -> &'static str {
        match self {
            Factorization::Standard => "standard",
            Factorization::Bilinear => "bilinear",
            Factorization::MovedK3 => "moved-k3",
            Factorization::MovedK3Skew => "moved-k3-skew",
        }
    }

    /// The parameters the vertex formula uses, in corner-enumeration order (first slowest).
    pub fn params(&self) -> &'static [E1Param] {
        use E1Param::*;
        match self {
            Factorization::Standard => &[V, Omega, Sigma, P, Q],
            Factorization::Bilinear => &[V, Omega, Sigma, S, C],
            Factorization::MovedK3 => &[V, Omega, Sigma, Omega1, S, R1],
            Factorization::MovedK3Skew => &[V, Sigma, Omega1, R1, R2],
        }
    }
}

/// The matrix `Ã` (row-major) of factorization `f` at the parameter point `x`, for any
/// number type. Reads only the entries of `x` named by [`Factorization::params`]; every entry
/// is multi-affine in them. With `x = E1Params::at(θ, e)` it satisfies `Ã e = f(θ, e)`.
pub fn e1_vertex<T: super::Field>(
    f: Factorization,
    k1: &T,
    k2: &T,
    k3: &T,
    x: &E1Params<T>,
) -> [[T; 3]; 3] {
    let z = T::zero();
    let row3 = [z.clone(), -(k2.clone() * x.v.clone()), -k3.clone()];
    let k1s = k1.clone() * x.sigma.clone();
    match f {
        Factorization::Standard => [
            [-k1.clone(), x.omega.clone(), x.q.clone()],
            [-(x.omega.clone() + k1s), z, x.p.clone()],
            row3,
        ],
        Factorization::Bilinear => [
            [-k1.clone(), x.omega.clone(), x.v.clone() * x.c.clone()],
            [-(x.omega.clone() + k1s), z, x.v.clone() * x.s.clone()],
            row3,
        ],
        Factorization::MovedK3 => [
            [-k1.clone(), x.omega1.clone(), x.r1.clone()],
            [-(x.omega.clone() + k1s), z, x.v.clone() * x.s.clone()],
            row3,
        ],
        Factorization::MovedK3Skew => [
            [-k1.clone(), x.omega1.clone(), x.r1.clone()],
            [-(x.omega1.clone() + k1s), z, x.r2.clone()],
            row3,
        ],
    }
}

/// The corner points of the intervals for factorization `f`, in the documented order
/// (module docs): parameters of [`Factorization::params`], first slowest, lower end first,
/// a degenerate interval (`lo == hi`) giving one value. Unused entries are `fill`.
pub fn e1_corners<T: Clone + PartialEq>(
    f: Factorization,
    iv: &E1Params<[T; 2]>,
    fill: T,
) -> Vec<E1Params<T>> {
    let mut out = vec![iv.map(|_| fill.clone())];
    for &p in f.params() {
        let [lo, hi] = iv.get(p).clone();
        let ends = if lo == hi { vec![lo] } else { vec![lo, hi] };
        out = out
            .into_iter()
            .flat_map(|pt| {
                ends.iter().map(move |x| {
                    let mut q = pt.clone();
                    *q.get_mut(p) = x.clone();
                    q
                })
            })
            .collect();
    }
    out
}

/// The f64 vertex matrices of factorization `f` at the corners of `iv` (order of
/// [`e1_corners`]). For the SDP; the verifier uses [`e1_vertices_exact`].
pub fn e1_vertices(gains: &Gains, iv: &E1Intervals, f: Factorization) -> Vec<Matrix3<f64>> {
    let (k1, k2, k3) = (gains.k1(), gains.k2(), gains.k3());
    e1_corners(f, iv, 0.0)
        .iter()
        .map(|x| {
            let a = e1_vertex(f, &k1, &k2, &k3, x);
            Matrix3::from_fn(|i, j| a[i][j])
        })
        .collect()
}

/// The exact vertex matrices at the corners of the stated intervals, each f64 end taken as
/// the rational it denotes (same order as [`e1_vertices`]).
///
/// # Errors
/// [`E1Error::Invalid`] when a used interval end is not finite.
pub fn e1_vertices_exact(
    gains: &Gains,
    iv: &E1Intervals,
    f: Factorization,
) -> Result<Vec<QMat>, E1Error> {
    let k1 = qf("k1", gains.k1())?;
    let k2 = qf("k2", gains.k2())?;
    let k3 = qf("k3", gains.k3())?;
    let mut qiv: E1Params<[Q; 2]> = Default::default();
    for &p in f.params() {
        let [lo, hi] = *iv.get(p);
        *qiv.get_mut(p) = [qf(p.name(), lo)?, qf(p.name(), hi)?];
    }
    Ok(e1_corners(f, &qiv, Q::zero())
        .iter()
        .map(|x| {
            let a = e1_vertex(f, &k1, &k2, &k3, x);
            QMat::from_fn(3, 3, |i, j| a[i][j].clone())
        })
        .collect())
}

/// The E1 model a certificate was built on: the factorization and the sound parameter
/// intervals over the certificate's domain (each re-derived exactly by `verify`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct E1Model {
    /// `"bilinear"`, `"standard"`, `"moved-k3"` or `"moved-k3-skew"`.
    pub factorization: Factorization,
    /// `[lo, hi]` per parameter the factorization uses (`v`, `omega`, `sigma`, `s`, `c`, …).
    pub intervals: std::collections::BTreeMap<String, [f64; 2]>,
}

impl E1Model {
    /// The model of a factorization and its intervals (only the used parameters are kept).
    pub fn new(f: Factorization, iv: &E1Intervals) -> Self {
        E1Model {
            factorization: f,
            intervals: f
                .params()
                .iter()
                .map(|p| (p.name().to_string(), *iv.get(*p)))
                .collect(),
        }
    }

    /// The factorization and intervals, or why they are malformed
    /// ([`E1Error::MalformedRecord`]).
    pub fn parse(&self) -> Result<(Factorization, E1Intervals), E1Error> {
        use E1Intervals;
        let f = self.factorization;
        let mut iv = E1Intervals::default();
        for p in f.params() {
            let v = self.intervals.get(p.name()).ok_or_else(|| {
                E1Error::MalformedRecord(format!("missing interval \"{}\"", p.name()))
            })?;
            if !(v[0].is_finite() && v[1].is_finite() && v[0] <= v[1]) {
                return Err(E1Error::MalformedRecord(format!(
                    "interval \"{}\" = {v:?} violates lo <= hi, finite",
                    p.name()
                )));
            }
            *iv.get_mut(*p) = *v;
        }
        if let Some(k) = self
            .intervals
            .keys()
            .find(|k| !f.params().iter().any(|p| p.name() == k.as_str()))
        {
            return Err(E1Error::MalformedRecord(format!(
                "interval \"{k}\" is not a parameter of factorization {}",
                f.name()
            )));
        }
        Ok((f, iv))
    }
}

/// The E1 model on a box `|e_i| ≤ d_i`: its vertices, the sound parameter intervals and the
/// record a certificate stores (what [`super::VertexModel::build`] yields for E1).
#[derive(Debug, Clone, PartialEq)]
pub struct E1Built {
    /// The vertex matrices (order of [`e1_corners`]).
    pub vertices: Vec<Matrix3<f64>>,
    /// The sound intervals of every parameter over the box.
    pub intervals: E1Intervals,
    /// Factorization and the intervals it uses.
    pub record: E1Model,
}

impl E1Built {
    /// Builds the model of factorization `f` on the box `domain`.
    ///
    /// # Errors
    /// The box breaks a rule of [`E1Domain`] (e.g. [`E1Error::HeadingTooLarge`]).
    pub fn new(
        gains: &Gains,
        pbox: &ParamBox,
        domain: [f64; 3],
        f: Factorization,
    ) -> Result<Self, E1Error> {
        let intervals = e1_intervals(gains, pbox, &E1Domain::Box(domain), f)?;
        Ok(E1Built {
            vertices: e1_vertices(gains, &intervals, f),
            record: E1Model::new(f, &intervals),
            intervals,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Interval derivation (exact) and check
// ---------------------------------------------------------------------------------------------

/// How the sound range of one parameter is derived.
enum Requirement {
    /// The range is `[lo, hi]`: a stated interval must contain it.
    Fixed { lo: Q, hi: Q },
    /// The range is `[a_lo − H, a_hi + H]`, `H = max_k h_D(c_k)`: a stated interval `[l, u]`
    /// must satisfy `h_D(c_k) ≤ u − a_hi` and `h_D(c_k) ≤ a_lo − l` for every `k`.
    Support {
        a_lo: Q,
        a_hi: Q,
        dirs: Vec<[Q; 3]>,
        what: &'static str,
    },
}

/// Everything needed to derive the parameter ranges, in exact rationals.
struct Derivation {
    dom: QDomain,
    req: E1Params<Requirement>,
}

impl Derivation {
    fn new(gains: &Gains, pbox: &ParamBox, domain: &E1Domain) -> Result<Self, E1Error> {
        let dom = QDomain::new(domain)?;
        let k2 = qf("k2", gains.k2())?;
        let k3 = qf("k3", gains.k3())?;
        let mu = qf("mu", pbox.mu())?;
        let m_v = qf("m_v", pbox.m_v())?;
        let m_w = qf("m_omega", pbox.m_omega())?;
        let m_s = qf("m_sigma", pbox.m_sigma())?;
        let d3 = dom.half_width_upper(2)?;
        // s ≥ s_lo on |e3| ≤ d3 (s even, decreasing on [0, 4]); |c| ≤ c_hi (sup over [0, d3]).
        let s_lo = exact::sinc_lower(&d3)?;
        let c_hi = exact::one_minus_cos_over_x_sup_upper(&d3)?;
        let vs_lo = if s_lo.is_negative() {
            &m_v * &s_lo
        } else {
            &mu * &s_lo
        };
        let z = Q::zero();
        let fixed = |lo: Q, hi: Q| Requirement::Fixed { lo, hi };
        let req = E1Params {
            v: fixed(mu.clone(), m_v.clone()),
            omega: Requirement::Support {
                a_lo: -m_w.clone(),
                a_hi: m_w.clone(),
                dirs: vec![
                    [z.clone(), &k2 * &mu, k3.clone()],
                    [z.clone(), &k2 * &m_v, k3.clone()],
                ],
                what: "k2 v e2 + k3 e3 (v = mu and v = M_v)",
            },
            sigma: fixed(-m_s.clone(), m_s),
            s: fixed(s_lo, Q::one()),
            c: fixed(-c_hi.clone(), c_hi.clone()),
            p: fixed(vs_lo.clone(), m_v.clone()),
            q: fixed(-(&m_v * &c_hi), &m_v * &c_hi),
            omega1: Requirement::Support {
                a_lo: -m_w.clone(),
                a_hi: m_w,
                dirs: vec![
                    [z.clone(), &k2 * &mu, z.clone()],
                    [z.clone(), &k2 * &m_v, z.clone()],
                ],
                what: "k2 v e2 (v = mu and v = M_v)",
            },
            r1: Requirement::Support {
                a_lo: -(&m_v * &c_hi),
                a_hi: &m_v * &c_hi,
                dirs: vec![[z.clone(), k3.clone(), z.clone()]],
                what: "k3 e2",
            },
            r2: Requirement::Support {
                a_lo: vs_lo,
                a_hi: m_v,
                dirs: vec![[k3, z.clone(), z]],
                what: "k3 e1",
            },
        };
        Ok(Derivation { dom, req })
    }

    /// The sound exact range `[lo, hi]` of `p`.
    fn range(&self, p: E1Param) -> Result<[Q; 2], E1Error> {
        match self.req.get(p) {
            Requirement::Fixed { lo, hi } => Ok([lo.clone(), hi.clone()]),
            Requirement::Support {
                a_lo, a_hi, dirs, ..
            } => {
                let mut h = Q::zero();
                for c in dirs {
                    let x = self.dom.support_upper(c)?;
                    if x > h {
                        h = x;
                    }
                }
                Ok([a_lo - &h, a_hi + &h])
            }
        }
    }
}

/// Sound intervals of all E1 parameters for `e ∈ domain`, `θ ∈ pbox` (module docs, "Why it
/// is sound"): every end is derived in exact rationals and rounded outward to f64, so each
/// interval contains the parameter's range. `factorization` is accepted for symmetry with
/// the other functions: all parameters are computed, and [`Factorization::params`] says which
/// ones the vertices use.
///
/// # Errors
/// The domain violates a rule of [`E1Domain`] (e.g. [`E1Error::HeadingTooLarge`]), or an end
/// overflows f64.
pub fn e1_intervals(
    gains: &Gains,
    pbox: &ParamBox,
    domain: &E1Domain,
    factorization: Factorization,
) -> Result<E1Intervals, E1Error> {
    let _ = factorization;
    let der = Derivation::new(gains, pbox, domain)?;
    let mut out = E1Intervals::default();
    for p in E1Param::ALL {
        let [lo, hi] = der.range(p)?;
        let (l, h) = (to_f64_down(&lo), to_f64_up(&hi));
        if !(l.is_finite() && h.is_finite()) {
            return Err(E1Error::Overflow { name: p.name() });
        }
        *out.get_mut(p) = [l, h];
    }
    Ok(out)
}

/// One exactly decided claim of [`check_intervals_exact`].
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalCheck {
    /// What was checked, e.g. `omega upper end covers M_omega + sup_D (k2 v e2 + k3 e3)`.
    pub claim: String,
    /// Whether it holds exactly.
    pub passed: bool,
    /// The numbers compared (for a report).
    pub detail: String,
}

/// What the first interval check states: the domain is a box whose heading extent is below π
/// (where `sin e3 / e3` is decreasing and the bounds of docs/math.md §2 hold).
const DOMAIN_CLAIM: &str = "domain is valid (a box with heading extent < π)";

/// Re-derives, in exact rational arithmetic, the sound range of every parameter the vertices
/// of `factorization` use and checks that the stated interval contains it: two claims (lower
/// and upper end) per parameter, in the order of [`Factorization::params`], preceded by one
/// claim that the domain is valid. Uses only exact arithmetic and proven-side bounds
/// (`sinc_lower`, `one_minus_cos_over_x_sup_upper`, exact support comparisons); never an
/// f64 eigen-solver or the SDP solver. If every claim passes, the module's inclusion holds
/// for the stated intervals.
pub fn check_intervals_exact(
    gains: &Gains,
    pbox: &ParamBox,
    domain: &E1Domain,
    iv: &E1Intervals,
    factorization: Factorization,
) -> Vec<IntervalCheck> {
    let mut out = Vec::new();
    let der = match Derivation::new(gains, pbox, domain) {
        Ok(d) => {
            out.push(IntervalCheck {
                claim: DOMAIN_CLAIM.into(),
                passed: true,
                detail: format!(
                    "heading extent ≤ {}",
                    d.dom
                        .half_width_upper(2)
                        .map(|x| exact::fmt_q(&x))
                        .unwrap_or_default()
                ),
            });
            d
        }
        Err(e) => {
            out.push(IntervalCheck {
                claim: DOMAIN_CLAIM.into(),
                passed: false,
                detail: e.to_string(),
            });
            return out;
        }
    };
    for &p in factorization.params() {
        let name = p.name();
        let [lo, hi] = *iv.get(p);
        let (ql, qh) = match (exact::q(lo), exact::q(hi)) {
            (Ok(a), Ok(b)) => (a, b),
            _ => {
                out.push(IntervalCheck {
                    claim: format!("{name} interval ends are finite"),
                    passed: false,
                    detail: format!("[{lo}, {hi}]"),
                });
                continue;
            }
        };
        match der.req.get(p) {
            Requirement::Fixed { lo: rl, hi: rh } => {
                out.push(IntervalCheck {
                    claim: format!("{name} lower end ≤ its sound lower bound"),
                    passed: ql <= *rl,
                    detail: format!("{} ≤ {}", exact::fmt_q(&ql), exact::fmt_q(rl)),
                });
                out.push(IntervalCheck {
                    claim: format!("{name} upper end ≥ its sound upper bound"),
                    passed: qh >= *rh,
                    detail: format!("{} ≥ {}", exact::fmt_q(&qh), exact::fmt_q(rh)),
                });
            }
            Requirement::Support {
                a_lo,
                a_hi,
                dirs,
                what,
            } => {
                let lo_room = a_lo - &ql;
                let hi_room = &qh - a_hi;
                out.push(IntervalCheck {
                    claim: format!(
                        "{name} lower end: {} − lo ≥ sup over the domain of {what}",
                        exact::fmt_q(a_lo)
                    ),
                    passed: dirs.iter().all(|c| der.dom.support_le(c, &lo_room)),
                    detail: format!("room {}", exact::fmt_q(&lo_room)),
                });
                out.push(IntervalCheck {
                    claim: format!(
                        "{name} upper end: hi − {} ≥ sup over the domain of {what}",
                        exact::fmt_q(a_hi)
                    ),
                    passed: dirs.iter().all(|c| der.dom.support_le(c, &hi_room)),
                    detail: format!("room {}", exact::fmt_q(&hi_room)),
                });
            }
        }
    }
    out
}
