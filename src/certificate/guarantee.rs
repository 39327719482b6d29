//! The f64 view of what a certificate promises about trajectories (what simulations and the
//! falsifier check against; `verify` checks the numbers exactly).

use super::format::{BoxJson, Certificate, Claims, Level};

/// Where a certificate's conclusions apply to initial errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Basin {
    /// Every initial error (results on the linearization E0: *for the linearized system*).
    Everywhere,
    /// `‖e(t0)‖ < r` (Lemma 1).
    Ball(f64),
    /// `e(t0)ᵀ P e(t0) ≤ γ` with the certificate's `P` (ellipsoids on E1).
    Level(f64),
}

/// What a certificate promises about trajectories, in f64 — the view simulations and
/// falsification check against.
#[derive(Debug, Clone, PartialEq)]
pub struct Guarantee {
    /// `"lemma1"` or `"ellipsoid"`.
    pub method: &'static str,
    /// `"local"` (E0: a statement about the linearization) or `"nonlinear"`.
    pub validity: String,
    /// The box of inputs the guarantee assumes.
    pub param_box: BoxJson,
    /// The Lyapunov matrix `P` of `V = eᵀPe`.
    pub p: [[f64; 3]; 3],
    /// Ultimate bound on `‖e‖`: Lemma 1's `u_b` (only if admissible) or the ellipsoid radius.
    pub norm_bound: Option<f64>,
    /// Ultimate bounds on `|e_i|` (ellipsoids).
    pub component_bounds: Option<[f64; 3]>,
    /// For ellipsoids: `V(t) ≤ 1 + (V(t0) − 1)·exp(−α (t − t0))` along every admissible
    /// trajectory starting in the basin; this is `α`.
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
                p: c.p,
                norm_bound: c.admissible.then_some(c.u_b),
                component_bounds: None,
                alpha: None,
                basin: Basin::Ball(c.basin_radius),
            },
            Claims::Ellipsoid(c) => Guarantee {
                method: "ellipsoid",
                validity: self.validity.to_string(),
                param_box: self.param_box,
                p: c.p,
                norm_bound: Some(c.radius),
                component_bounds: Some(c.component_bounds),
                alpha: Some(c.alpha),
                basin: match c.basin_gamma {
                    Level::Value(g) => Basin::Level(g),
                    Level::Unbounded(_) => Basin::Everywhere,
                },
            },
            Claims::Lemma1Infeasibility(_) => return None,
        })
    }
}
