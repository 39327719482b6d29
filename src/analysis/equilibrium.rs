//! Equilibria of the closed loop on a straight reference with constant slip (docs/math.md §8).
//!
//! With `ω_ref = 0` and constant `v_ref > 0`, `σ`, the error dynamics `ė = f(θ, e) + g(θ)` of
//! (8)–(10) are autonomous. Setting `ė = 0`: `ė3 = 0` gives `e2 = −k3 e3/(k2 v_ref)` (so the
//! commanded `ω` is 0), `ė1 = 0` gives `e1 = v_ref (cos e3 − 1)/k1`, and `ė2 = 0` leaves the
//! scalar equation `r(e3) = v_ref sin e3 − σ (v_ref + k1 e1(e3)) = 0`. Since
//! `v_ref + k1 e1 = v_ref cos e3`, it reads `v_ref (sin e3 − σ cos e3) = 0`: on `(−π/2, π/2)`
//! (forward driving, `v_x = v_ref cos e3 > 0`) exactly one root, `e3 = atan σ`, for every σ. The
//! solver does not rely on that closed form: it runs a safeguarded Newton iteration on `r`
//! (bracket `(−π/2, π/2)`, bisection whenever a Newton step leaves the bracket) to `|Δe3| ≤ 1e−14`;
//! the tests compare the root with `atan σ`.
//!
//! The Jacobian `∂(f + g)/∂e` at the equilibrium and its eigenvalues (nalgebra's real Schur
//! form — an f64 analysis, not a certificate) classify the regime: all real parts negative →
//! the robot settles there (simulations II, V); a complex pair with positive real part →
//! the equilibrium is an unstable focus and the error oscillates around it (III: a limit cycle)
//! or leaves (IV).

use nalgebra::{Complex, Matrix3, Vector3};

use crate::model::{error_rhs, Gains, ModelError, Theta};

/// `∂(f + g)/∂e` at `(θ, e)`: the crate's one Jacobian, [`crate::model::jacobian`] (at
/// `e = 0` it equals [`crate::model::linearization`]).
pub use crate::model::jacobian;

/// How the closed loop behaves near the equilibrium, from the Jacobian's eigenvalues.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stability {
    /// All eigenvalues real and negative: the error settles without oscillating.
    StableNode,
    /// All real parts negative, a complex pair: the error settles with damped oscillation.
    StableFocus,
    /// A complex pair with positive real part: the equilibrium repels in an oscillating way —
    /// the error oscillates around it (a limit cycle) or leaves.
    UnstableFocus,
    /// A positive real eigenvalue (and no unstable complex pair): the error leaves monotonically.
    Unstable,
    /// Largest real part within `1e−12` of zero: linearization inconclusive.
    Marginal,
}

impl Stability {
    /// A short phrase for reports.
    pub fn describe(self) -> &'static str {
        match self {
            Stability::StableNode => "stable node: settles",
            Stability::StableFocus => "stable focus: settles (damped oscillation)",
            Stability::UnstableFocus => "unstable focus: oscillates around it or leaves",
            Stability::Unstable => "unstable: leaves",
            Stability::Marginal => "marginal: linearization inconclusive",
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
    /// The equilibrium error `(e1, e2, e3)` with `e3 ∈ (−π/2, π/2)`.
    pub e: Vector3<f64>,
    /// `‖f(θ, e) + g(θ)‖∞` at the computed point (a residual check, ≈ 1e−16).
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: u32,
    /// `∂(f + g)/∂e` at the equilibrium.
    pub jacobian: Matrix3<f64>,
    /// Its eigenvalues, sorted by decreasing real part.
    pub eigenvalues: [Complex<f64>; 3],
    /// The classification.
    pub stability: Stability,
}

/// Why no equilibrium was returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// Bad parameters (`v_ref > 0`, finite σ).
    #[error(transparent)]
    Model(#[from] ModelError),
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

/// The equilibrium of the closed loop on the straight reference `(v_ref, ω_ref = 0)` with
/// constant slip `σ`, its Jacobian, eigenvalues and stability (module docs). Rules: `v_ref`
/// finite and `> 0`, `σ` finite.
pub fn straight_line(
    gains: &Gains,
    v_ref: f64,
    sigma: f64,
) -> Result<Equilibrium, EquilibriumError> {
    if !v_ref.is_finite() {
        return Err(ModelError::not_finite("v_ref", v_ref).into());
    }
    if v_ref <= 0.0 {
        return Err(ModelError::new("v_ref", v_ref, "v_ref > 0").into());
    }
    if !sigma.is_finite() {
        return Err(ModelError::not_finite("sigma", sigma).into());
    }
    let (k1, k2, k3) = (gains.k1(), gains.k2(), gains.k3());
    let e1_of = |e3: f64| v_ref * (e3.cos() - 1.0) / k1;
    let r = |e3: f64| v_ref * e3.sin() - sigma * (v_ref + k1 * e1_of(e3));
    // r' = v cos e3 − σ k1 e1'(e3) = v cos e3 + σ v sin e3.
    let dr = |e3: f64| v_ref * (e3.cos() + sigma * e3.sin());
    let half = std::f64::consts::FRAC_PI_2;
    let (mut lo, mut hi) = (-half, half); // r(lo) = −v < 0 < v = r(hi)
    let mut x = 0.0;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < 200 {
        iterations += 1;
        let fx = r(x);
        if fx < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let d = dr(x);
        let mut next = x - fx / d;
        if next <= lo || next >= hi || !next.is_finite() {
            next = 0.5 * (lo + hi);
        }
        let step = (next - x).abs();
        x = next;
        if step <= 1e-14 || hi - lo <= 1e-14 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(EquilibriumError::NotConverged {
            e3: x,
            residual: r(x),
        });
    }
    let e = Vector3::new(e1_of(x), -k3 * x / (k2 * v_ref), x);
    let theta = Theta {
        v_ref,
        omega_ref: 0.0,
        sigma,
    };
    let residual = error_rhs(gains, &theta, &e).amax();
    let jac = jacobian(gains, &theta, &e);
    let ev = jac.complex_eigenvalues();
    let mut eigenvalues = [ev[0], ev[1], ev[2]];
    eigenvalues.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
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

fn classify(ev: &[Complex<f64>; 3]) -> Stability {
    let max_re = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let complex = |z: &Complex<f64>| z.im.abs() > 1e-12;
    if max_re.abs() <= 1e-12 {
        Stability::Marginal
    } else if max_re < 0.0 {
        if ev.iter().any(complex) {
            Stability::StableFocus
        } else {
            Stability::StableNode
        }
    } else if ev.iter().any(|z| complex(z) && z.re > 0.0) {
        Stability::UnstableFocus
    } else {
        Stability::Unstable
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
    fn rejects_bad_parameters() {
        assert_eq!(
            straight_line(&Gains::PAPER, 0.0, 0.1)
                .unwrap_err()
                .to_string(),
            "v_ref = 0 violates the rule v_ref > 0"
        );
        assert!(straight_line(&Gains::PAPER, 0.6, f64::NAN).is_err());
    }
}
