//! The f64 view of what a certificate promises about trajectories (what simulations and the
//! falsifier check against; `verify` checks the numbers exactly).

use super::basis::{v_gradient, v_value, Basis};
use super::format::{BoxJson, Certificate, Claims, Level};

/// Where a certificate's conclusions apply to initial errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Basin {
    /// Every initial error (results on the linearization E0: *for the linearized system*).
    Everywhere,
    /// `‖e(t0)‖ < r` (Lemma 1).
    Ball(f64),
    /// `V(e(t0)) ≤ γ` with the certificate's `V` (ellipsoids on E1).
    Level(f64),
    /// `V(e(t0)) ≤ γ_b` and `e(t0) ∈ R = Π [−r_i, r_i]` (shell certificates).
    Shell {
        /// The basin level `γ_b`.
        gamma_b: f64,
        /// The half-widths `r` of the proven region `R`.
        region: [f64; 3],
    },
}

/// The Lyapunov function `V` of a certificate.
#[derive(Debug, Clone, PartialEq)]
pub enum Lyapunov {
    /// `V = eᵀPe` (Lemma 1, ellipsoids).
    Quadratic([[f64; 3]; 3]),
    /// `V = z(e)ᵀPz(e)` over a named basis (shell certificates); `p` row-major `dim × dim`.
    Basis {
        /// The basis `z`.
        basis: Basis,
        /// `P`, row-major.
        p: Vec<f64>,
    },
}

impl Lyapunov {
    /// `V(e)`.
    pub fn value(&self, e: &[f64; 3]) -> f64 {
        match self {
            Lyapunov::Quadratic(p) => (0..3)
                .map(|i| e[i] * (p[i][0] * e[0] + p[i][1] * e[1] + p[i][2] * e[2]))
                .sum(),
            Lyapunov::Basis { basis, p } => v_value(*basis, p, e),
        }
    }

    /// `∇V(e)`.
    pub fn gradient(&self, e: &[f64; 3]) -> [f64; 3] {
        match self {
            Lyapunov::Quadratic(p) => {
                [0, 1, 2].map(|i| 2.0 * (p[i][0] * e[0] + p[i][1] * e[1] + p[i][2] * e[2]))
            }
            Lyapunov::Basis { basis, p } => v_gradient(*basis, p, e).1,
        }
    }

    /// The matrix of a quadratic `V`, `None` for a basis `V`.
    pub fn quadratic(&self) -> Option<&[[f64; 3]; 3]> {
        match self {
            Lyapunov::Quadratic(p) => Some(p),
            Lyapunov::Basis { .. } => None,
        }
    }
}

/// What a certificate promises about trajectories, in f64 — the view simulations and
/// falsification check against.
#[derive(Debug, Clone, PartialEq)]
pub struct Guarantee {
    /// `"lemma1"`, `"ellipsoid"` or `"shell"`.
    pub method: &'static str,
    /// `"local"` (E0: a statement about the linearization) or `"nonlinear"`.
    pub validity: String,
    /// The box of inputs the guarantee assumes.
    pub param_box: BoxJson,
    /// The Lyapunov function: `eᵀPe`, or `z(e)ᵀPz(e)` for shell certificates.
    pub lyapunov: Lyapunov,
    /// Ultimate bound on `‖e‖`: Lemma 1's `u_b` (only if admissible), the ellipsoid radius,
    /// or the bound of `{V ≤ 1} ∩ R` (shell).
    pub norm_bound: Option<f64>,
    /// Ultimate bounds on `|e_i|` (ellipsoids, shell).
    pub component_bounds: Option<[f64; 3]>,
    /// For ellipsoids and shell certificates: `V(t) ≤ 1 + (V(t0) − 1)·exp(−α (t − t0))` along
    /// every admissible trajectory starting in the basin; this is `α`.
    pub alpha: Option<f64>,
    /// Where initial errors must start.
    pub basin: Basin,
}

impl Certificate {
    /// The guarantee this certificate states (as f64 numbers; `verify` checks them exactly).
    ///
    /// # Panics
    /// For a proof of infeasibility, which guarantees nothing about trajectories: use
    /// [`Certificate::try_guarantee`] when the certificate may be one.
    pub fn guarantee(&self) -> Guarantee {
        self.try_guarantee()
            .expect("a proof of infeasibility states no guarantee")
    }

    /// The guarantee this certificate states, `None` for a proof of infeasibility.
    pub fn try_guarantee(&self) -> Option<Guarantee> {
        Some(match &self.claims {
            Claims::Lemma1(c) => Guarantee {
                method: "lemma1",
                validity: self.validity.to_string(),
                param_box: self.param_box,
                lyapunov: Lyapunov::Quadratic(c.p),
                norm_bound: c.u_b.filter(|_| c.admissible),
                component_bounds: None,
                alpha: None,
                // not admissible: no basin is promised; the Lyapunov ball is where trials start
                basin: Basin::Ball(
                    c.basin_radius
                        .filter(|_| c.admissible)
                        .unwrap_or_else(|| c.lyapunov_ball()),
                ),
            },
            Claims::Ellipsoid(c) => Guarantee {
                method: "ellipsoid",
                validity: self.validity.to_string(),
                param_box: self.param_box,
                lyapunov: Lyapunov::Quadratic(c.p),
                norm_bound: Some(c.radius),
                component_bounds: Some(c.component_bounds),
                alpha: Some(c.alpha),
                basin: match c.basin_gamma {
                    Level::Value(g) => Basin::Level(g),
                    Level::Unbounded(_) => Basin::Everywhere,
                },
            },
            Claims::Shell(c) => Guarantee {
                method: "shell",
                validity: self.validity.to_string(),
                param_box: self.param_box,
                lyapunov: Lyapunov::Basis {
                    basis: c.basis,
                    p: c.p.iter().flatten().copied().collect(),
                },
                norm_bound: Some(c.radius),
                component_bounds: Some(c.component_bounds),
                alpha: Some(c.alpha),
                basin: Basin::Shell {
                    gamma_b: c.gamma_b,
                    region: c.region,
                },
            },
            Claims::Lemma1Infeasibility(_) => return None,
        })
    }
}
