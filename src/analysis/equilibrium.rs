//! Equilibria of the closed loop on a straight reference with constant slip (docs/math.md §8).
//!
//! With `ω_ref = 0` and constant `v_ref > 0`, `σ`, the error dynamics `ė = f(θ, e) + g(θ)` of
//! (8)–(10) are autonomous. Setting `ė = 0`: `ė3 = 0` gives `e2 = −k3 e3/(k2 v_ref)` (so the
//! commanded `ω` is 0), `ė1 = 0` gives `e1 = v_ref (cos e3 − 1)/k1`, and `ė2 = 0` leaves the
//! scalar equation `r(e3) = v_ref sin e3 − σ (v_ref + k1 e1(e3)) = 0`. Since
//! `v_ref + k1 e1 = v_ref cos e3`, it reads `v_ref (sin e3 − σ cos e3) = 0`: on `(−π, π]`
//! exactly two roots, `e3 = atan σ` (forward driving, `v_x = v_ref cos e3 > 0`) and that root
//! shifted by π (backward driving), for every σ and every set of gains. The heading error is not
//! wrapped (docs/math.md §1) and `ω` contains `k3 e3`, so the shifts by `2π n` are further,
//! distinct equilibria; [`straight_line_all`] reports those with `e3 ∈ (−π, π]`.
//!
//! The solver does not rely on the closed form: [`straight_line_all`] brackets the roots of `r`
//! on a grid of [`BRACKET_CELLS`] cells over `[−π, π]` (plus one cell beyond π, since `r` is
//! 2π-periodic and a root at ±π must be seen from one side), then runs a safeguarded Newton
//! iteration in every bracket (bisection whenever a Newton step leaves it) to `|Δe3| ≤ 1e−14`;
//! [`straight_line`] does the same on `(−π/2, π/2)`. The tests compare the roots with `atan σ`.
//!
//! The Jacobian `∂(f + g)/∂e` at the equilibrium and its eigenvalues (nalgebra's real Schur
//! form — an f64 analysis, not a certificate) classify the regime ([`Stability`]): all real
//! parts negative → the robot settles there (simulations II, V); an unstable complex pair →
//! the equilibrium is an unstable focus and the error oscillates around it (III: a limit cycle)
//! or leaves (IV). Where the largest real part changes sign, and what the simulator does past
//! that point, is [`crate::analysis::stability`].

use std::f64::consts::PI;

use nalgebra::{Complex, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::model::{error_rhs, Gains, ModelError, Theta};

/// `∂(f + g)/∂e` at `(θ, e)`: the crate's one Jacobian, [`crate::model::jacobian`] (at
/// `e = 0` it equals [`crate::model::linearization`]).
pub use crate::model::jacobian;

/// Number of cells of the bracketing grid of [`straight_line_all`] over `[−π, π]`.
pub const BRACKET_CELLS: usize = 64;

/// Real parts within this distance of zero count as zero ([`Stability::Marginal`]).
pub const MARGINAL: f64 = 1e-12;

/// How the closed loop behaves near the equilibrium, from the Jacobian's eigenvalues `λ`.
/// Named after the unstable eigenvalues when there are any (an unstable complex pair with a
/// stable real eigenvalue is what Shilnikov calls a saddle-focus; its unstable manifold is a
/// repelling spiral, hence "unstable focus").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// All eigenvalues real and negative: the error settles without oscillating.
    StableNode,
    /// All real parts negative, a complex pair: the error settles with damped oscillation.
    StableFocus,
    /// A complex pair with positive real part: the equilibrium repels in an oscillating way —
    /// the error oscillates around it (a limit cycle) or leaves.
    UnstableFocus,
    /// All eigenvalues real and positive: the error leaves in every direction.
    UnstableNode,
    /// A positive real eigenvalue, another eigenvalue with nonpositive real part, no unstable
    /// complex pair: the error leaves along the unstable direction.
    Saddle,
    /// Largest real part within [`MARGINAL`] of zero: linearization inconclusive.
    Marginal,
}

impl Stability {
    /// A short phrase for reports.
    pub fn describe(self) -> &'static str {
        match self {
            Stability::StableNode => "stable node: settles",
            Stability::StableFocus => "stable focus: settles (damped oscillation)",
            Stability::UnstableFocus => "unstable focus: oscillates around it or leaves",
            Stability::UnstableNode => "unstable node: leaves",
            Stability::Saddle => "saddle: leaves",
            Stability::Marginal => "marginal: linearization inconclusive",
        }
    }

    /// The kind in two words (`stable node`, …, `saddle`).
    pub fn name(self) -> &'static str {
        match self {
            Stability::StableNode => "stable node",
            Stability::StableFocus => "stable focus",
            Stability::UnstableFocus => "unstable focus",
            Stability::UnstableNode => "unstable node",
            Stability::Saddle => "saddle",
            Stability::Marginal => "marginal",
        }
    }

    /// Whether the equilibrium is locally exponentially stable.
    pub fn is_stable(self) -> bool {
        matches!(self, Stability::StableNode | Stability::StableFocus)
    }
}

/// An equilibrium on a straight reference and its linear analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The parameters `(v_ref, 0, σ)`.
    pub theta: Theta,
    /// The equilibrium error `(e1, e2, e3)` with `e3 ∈ (−π, π]`.
    pub e: Vector3<f64>,
    /// `‖f(θ, e) + g(θ)‖∞` at the computed point (a residual check, ≈ 1e−16).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: u32,
    /// `∂(f + g)/∂e` at the equilibrium.
    pub jacobian: Matrix3<f64>,
    /// Its eigenvalues, sorted by decreasing real part (then decreasing imaginary part).
    pub eigenvalues: [Complex<f64>; 3],
    /// The classification.
    pub stability: Stability,
}

impl Equilibrium {
    /// Whether the robot drives forward there: `v_x = v_ref + k1 e1 = v_ref cos e3 > 0`.
    pub fn forward(&self) -> bool {
        self.e[2].cos() > 0.0
    }

    /// The largest real part of the eigenvalues.
    pub fn max_real_part(&self) -> f64 {
        self.eigenvalues[0].re
    }
}

/// Why no equilibrium was returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EquilibriumError {
    /// Bad parameters (`v_ref > 0`, finite σ).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The equilibrium or its Jacobian is not finite in f64 (`v_ref`, σ or the gains so large
    /// that their products overflow).
    #[error("the equilibrium at v_ref = {v_ref:e}, sigma = {sigma:e} overflows f64 (its Jacobian is not finite): use smaller values")]
    Overflow {
        /// The speed.
        v_ref: f64,
        /// The slip.
        sigma: f64,
    },
    /// The Newton/bisection iteration did not reach `1e−14` (cannot happen for finite inputs;
    /// reported rather than assumed).
    #[error("no equilibrium found: the iteration on e3 stalled at {e3} (residual {residual})")]
    NotConverged {
        /// Last iterate.
        e3: f64,
        /// Its residual.
        residual: f64,
    },
}

/// The scalar equation `r(e3) = 0` of the module docs and its derivative.
struct Scalar {
    v: f64,
    sigma: f64,
    k1: f64,
}

impl Scalar {
    fn e1(&self, e3: f64) -> f64 {
        self.v * (e3.cos() - 1.0) / self.k1
    }
    fn r(&self, e3: f64) -> f64 {
        self.v * e3.sin() - self.sigma * (self.v + self.k1 * self.e1(e3))
    }
    /// `r' = v cos e3 − σ k1 e1'(e3) = v cos e3 + σ v sin e3`.
    fn dr(&self, e3: f64) -> f64 {
        self.v * (e3.cos() + self.sigma * e3.sin())
    }

    /// Safeguarded Newton on a bracket `[lo, hi]` with `r(lo) ≤ 0 ≤ r(hi)` or the reverse.
    fn root(&self, lo: f64, hi: f64) -> Result<(f64, u32), EquilibriumError> {
        let increasing = self.r(lo) <= self.r(hi);
        // keep the invariant r(neg) ≤ 0 ≤ r(pos)
        let (mut neg, mut pos) = if increasing { (lo, hi) } else { (hi, lo) };
        let mut x = 0.5 * (lo + hi);
        let mut iterations = 0;
        while iterations < 200 {
            iterations += 1;
            let fx = self.r(x);
            if fx == 0.0 {
                return Ok((x, iterations));
            }
            if fx < 0.0 {
                neg = x;
            } else {
                pos = x;
            }
            let (a, b) = (neg.min(pos), neg.max(pos));
            let mut next = x - fx / self.dr(x);
            if next <= a || next >= b || !next.is_finite() {
                next = 0.5 * (a + b);
            }
            let step = (next - x).abs();
            x = next;
            if step <= 1e-14 || b - a <= 1e-14 {
                return Ok((x, iterations));
            }
        }
        Err(EquilibriumError::NotConverged {
            e3: x,
            residual: self.r(x),
        })
    }
}

fn check(v_ref: f64, sigma: f64) -> Result<(), EquilibriumError> {
    if !v_ref.is_finite() {
        return Err(ModelError::not_finite("v_ref", v_ref).into());
    }
    if v_ref <= 0.0 {
        return Err(ModelError::new("v_ref", v_ref, "v_ref > 0").into());
    }
    if !sigma.is_finite() {
        return Err(ModelError::not_finite("sigma", sigma).into());
    }
    Ok(())
}

/// The equilibrium with heading error `e3` (a root of the scalar equation), analysed; an
/// [`EquilibriumError::Overflow`] when it is not finite (the eigenvalue iteration needs finite
/// entries).
fn at_root(
    gains: &Gains,
    v_ref: f64,
    sigma: f64,
    e3: f64,
    iterations: u32,
) -> Result<Equilibrium, EquilibriumError> {
    let (k1, k2, k3) = (gains.k1(), gains.k2(), gains.k3());
    let e = Vector3::new(v_ref * (e3.cos() - 1.0) / k1, -k3 * e3 / (k2 * v_ref), e3);
    let theta = Theta {
        v_ref,
        omega_ref: 0.0,
        sigma,
    };
    let residual = error_rhs(gains, &theta, &e).amax();
    let jac = jacobian(gains, &theta, &e);
    if !(jac.iter().all(|x| x.is_finite())
        && e.iter().all(|x| x.is_finite())
        && residual.is_finite())
    {
        return Err(EquilibriumError::Overflow { v_ref, sigma });
    }
    let eigenvalues = sorted_eigenvalues(&jac);
    Ok(Equilibrium {
        theta,
        e,
        residual,
        iterations,
        jacobian: jac,
        eigenvalues,
        stability: classify(&eigenvalues),
    })
}

/// Eigenvalues of a 3×3 matrix by decreasing real part, then decreasing imaginary part.
pub fn sorted_eigenvalues(m: &Matrix3<f64>) -> [Complex<f64>; 3] {
    let ev = m.complex_eigenvalues();
    let mut out = [ev[0], ev[1], ev[2]];
    out.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    out
}

/// The forward equilibrium (`e3 ∈ (−π/2, π/2)`, so `v_x > 0`) of the closed loop on the
/// straight reference `(v_ref, ω_ref = 0)` with constant slip `σ`, its Jacobian, eigenvalues
/// and stability (module docs). Rules: `v_ref` finite and `> 0`, `σ` finite.
pub fn straight_line(
    gains: &Gains,
    v_ref: f64,
    sigma: f64,
) -> Result<Equilibrium, EquilibriumError> {
    check(v_ref, sigma)?;
    let s = Scalar {
        v: v_ref,
        sigma,
        k1: gains.k1(),
    };
    // r(−π/2) = −v < 0 < v = r(π/2)
    let half = std::f64::consts::FRAC_PI_2;
    let (e3, iterations) = s.root(-half, half)?;
    at_root(gains, v_ref, sigma, e3, iterations)
}

/// Every equilibrium with `e3 ∈ (−π, π]` on the straight reference `(v_ref, 0)` with constant
/// slip `σ`, by increasing `e3`, each analysed as [`straight_line`]'s (module docs: the roots
/// are bracketed on a grid, then Newton-polished). Rules as [`straight_line`].
pub fn straight_line_all(
    gains: &Gains,
    v_ref: f64,
    sigma: f64,
) -> Result<Vec<Equilibrium>, EquilibriumError> {
    check(v_ref, sigma)?;
    let s = Scalar {
        v: v_ref,
        sigma,
        k1: gains.k1(),
    };
    let h = 2.0 * PI / BRACKET_CELLS as f64;
    let node = |i: usize| -PI + i as f64 * h;
    let mut roots: Vec<(f64, u32)> = Vec::new();
    let push = |x: f64, it: u32, roots: &mut Vec<(f64, u32)>| {
        // fold into (−π, π]; a root within 1e−12 of ±π is the lift π (−π is excluded)
        let x = if (x - PI).abs() <= 1e-12 || (x + PI).abs() <= 1e-12 {
            PI
        } else if x > PI {
            x - 2.0 * PI
        } else if x <= -PI {
            x + 2.0 * PI
        } else {
            x
        };
        if !roots.iter().any(|r| (r.0 - x).abs() <= 1e-10) {
            roots.push((x, it));
        }
    };
    let mut prev = s.r(node(0));
    for i in 0..=BRACKET_CELLS {
        let (a, b) = (node(i), node(i + 1));
        let rb = s.r(b);
        if prev == 0.0 {
            push(a, 0, &mut roots);
        }
        if prev * rb < 0.0 {
            let (x, it) = s.root(a, b)?;
            push(x, it, &mut roots);
        }
        prev = rb;
    }
    roots.sort_by(|a, b| a.0.total_cmp(&b.0));
    roots
        .into_iter()
        .map(|(e3, it)| at_root(gains, v_ref, sigma, e3, it))
        .collect()
}

/// The classification of [`Stability`] from eigenvalues sorted by decreasing real part.
pub fn classify(ev: &[Complex<f64>; 3]) -> Stability {
    let max_re = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let min_re = ev.iter().map(|z| z.re).fold(f64::INFINITY, f64::min);
    let complex = |z: &Complex<f64>| z.im.abs() > 1e-12;
    if max_re.abs() <= MARGINAL {
        Stability::Marginal
    } else if max_re < 0.0 {
        if ev.iter().any(complex) {
            Stability::StableFocus
        } else {
            Stability::StableNode
        }
    } else if ev.iter().any(|z| complex(z) && z.re > 0.0) {
        Stability::UnstableFocus
    } else if min_re > 0.0 && !ev.iter().any(complex) {
        Stability::UnstableNode
    } else {
        Stability::Saddle
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::linearization;

    #[test]
    fn root_is_atan_sigma_and_a_true_equilibrium() {
        for (v, s) in [
            (0.6, 0.1),
            (0.6, 0.5),
            (0.6, 1.0),
            (0.3, 0.5),
            (1.2, -2.0),
            (0.05, 30.0),
        ] {
            let q = straight_line(&Gains::PAPER, v, s).unwrap();
            assert!(
                (q.e[2] - s.atan()).abs() < 1e-14,
                "v={v} s={s}: {} vs {}",
                q.e[2],
                s.atan()
            );
            assert!(q.residual < 1e-14, "residual {}", q.residual);
        }
    }

    #[test]
    fn table2_rows_ii_and_v_are_these_equilibria() {
        // The paper's printed values, three significant digits.
        let q = straight_line(&Gains::PAPER, 0.6, 0.1).unwrap();
        for (got, want) in q.e.iter().zip([-2.98e-3, -6.04e-3, 9.97e-2]) {
            assert!((got - want).abs() <= 0.005 * want.abs(), "{got} vs {want}");
        }
        let q = straight_line(&Gains::PAPER, 0.3, 0.5).unwrap();
        for (got, want) in q.e.iter().zip([-3.16e-2, -5.62e-2, 4.63e-1]) {
            assert!((got - want).abs() <= 0.005 * want.abs(), "{got} vs {want}");
        }
    }

    #[test]
    fn jacobian_matches_finite_differences_and_linearization() {
        let gains = Gains::new(1.3, 7.0, 0.9).unwrap();
        let th = Theta {
            v_ref: 0.7,
            omega_ref: -0.3,
            sigma: 0.4,
        };
        let e0 = Vector3::new(0.2, -0.15, 0.6);
        let jac = jacobian(&gains, &th, &e0);
        let h = 1e-6;
        for j in 0..3 {
            let mut d = Vector3::zeros();
            d[j] = h;
            let col =
                (error_rhs(&gains, &th, &(e0 + d)) - error_rhs(&gains, &th, &(e0 - d))) / (2.0 * h);
            for i in 0..3 {
                assert!((col[i] - jac[(i, j)]).abs() < 1e-8, "entry ({i},{j})");
            }
        }
        assert_eq!(
            jacobian(&gains, &th, &Vector3::zeros()),
            linearization(&gains, &th)
        );
    }

    #[test]
    fn stability_of_the_paper_regimes() {
        let ii = straight_line(&Gains::PAPER, 0.6, 0.1).unwrap();
        let iii = straight_line(&Gains::PAPER, 0.6, 0.5).unwrap();
        let iv = straight_line(&Gains::PAPER, 0.6, 1.0).unwrap();
        let v = straight_line(&Gains::PAPER, 0.3, 0.5).unwrap();
        assert!(ii.stability.is_stable() && ii.eigenvalues[0].re < 0.0);
        assert!(v.stability.is_stable() && v.eigenvalues[0].re < 0.0);
        assert_eq!(iii.stability, Stability::UnstableFocus);
        assert!(iii.eigenvalues[0].re > 0.0);
        assert!(!iv.stability.is_stable());
        // Eigenvalues really are eigenvalues: det(J − λI) ≈ 0.
        for q in [&ii, &iii, &iv, &v] {
            for z in q.eigenvalues {
                let m =
                    q.jacobian.map(|x| Complex::new(x, 0.0)) - nalgebra::Matrix3::identity() * z;
                assert!(m.determinant().norm() < 1e-10, "{z}");
            }
        }
    }

    #[test]
    fn every_equilibrium_on_the_circle_forward_and_backward() {
        let gains = Gains::new(2.0, 5.0, 1.5).unwrap();
        for (v, s) in [(0.6, 0.1), (0.6, 0.5), (0.3, -1.0), (1.0, 0.0), (0.2, 40.0)] {
            let all = straight_line_all(&gains, v, s).unwrap();
            assert_eq!(all.len(), 2, "v={v} s={s}");
            // increasing e3, all in (−π, π], all true equilibria, exactly one forward
            assert!(all[0].e[2] < all[1].e[2]);
            for q in &all {
                assert!(q.e[2] > -PI && q.e[2] <= PI, "{}", q.e[2]);
                assert!(q.residual < 1e-13, "residual {}", q.residual);
            }
            assert_eq!(all.iter().filter(|q| q.forward()).count(), 1);
            let fwd = all.iter().find(|q| q.forward()).unwrap();
            let one = straight_line(&gains, v, s).unwrap();
            assert!((fwd.e - one.e).amax() < 1e-14, "{} vs {}", fwd.e, one.e);
            let back = all.iter().find(|q| !q.forward()).unwrap();
            let want = if s > 0.0 {
                s.atan() - PI
            } else {
                s.atan() + PI
            };
            // σ = 0: the backward root is π itself (−π is outside the interval)
            let want = if s == 0.0 { PI } else { want };
            assert!((back.e[2] - want).abs() < 1e-13, "{} vs {want}", back.e[2]);
        }
    }

    #[test]
    fn kinds_follow_the_eigenvalues() {
        let c = |re: f64, im: f64| Complex::new(re, im);
        assert_eq!(
            classify(&[c(-1.0, 0.0), c(-2.0, 0.0), c(-3.0, 0.0)]),
            Stability::StableNode
        );
        assert_eq!(
            classify(&[c(-1.0, 2.0), c(-1.0, -2.0), c(-3.0, 0.0)]),
            Stability::StableFocus
        );
        assert_eq!(
            classify(&[c(0.5, 2.0), c(0.5, -2.0), c(-3.0, 0.0)]),
            Stability::UnstableFocus
        );
        assert_eq!(
            classify(&[c(3.0, 0.0), c(2.0, 0.0), c(1.0, 0.0)]),
            Stability::UnstableNode
        );
        assert_eq!(
            classify(&[c(3.0, 0.0), c(-1.0, 1.0), c(-1.0, -1.0)]),
            Stability::Saddle
        );
        assert_eq!(
            classify(&[c(1.0, 0.0), c(-1.0, 0.0), c(-2.0, 0.0)]),
            Stability::Saddle
        );
        assert_eq!(
            classify(&[c(1e-13, 1.0), c(1e-13, -1.0), c(-2.0, 0.0)]),
            Stability::Marginal
        );
        assert_eq!(
            serde_json::to_string(&Stability::UnstableFocus).unwrap(),
            "\"unstable_focus\""
        );
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(
            straight_line(&Gains::PAPER, 0.0, 0.1)
                .unwrap_err()
                .to_string(),
            "v_ref = 0 violates the rule v_ref > 0"
        );
        assert!(straight_line(&Gains::PAPER, 0.6, f64::NAN).is_err());
        // products that overflow are refused, not handed to the eigenvalue iteration
        let e = straight_line_all(&Gains::PAPER, 1e308, 1e308).unwrap_err();
        assert!(matches!(e, EquilibriumError::Overflow { .. }), "{e}");
    }
}
