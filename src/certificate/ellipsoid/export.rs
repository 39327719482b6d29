//! Export of an ellipsoid: back-off, assembly and the exact check.

use nalgebra::Matrix3;

use super::search::{back_off, bound_of, EllipsoidSolution, Objective};

/// What an exported ellipsoid certificate states beside `P`, `α` and the bounds.
pub(super) struct Exported {
    /// The domain (E0: unbounded; E1: the model's box).
    pub domain: crate::certificate::format::Domain,
    /// E1: the model.
    pub model: Option<crate::certificate::format::E1Model>,
}

/// Backs off, assembles and exactly checks an ellipsoid certificate (margin grown until it
/// passes). E1 basins: the largest `γ_b` with `{eᵀPe ≤ γ_b}` in the box, which must be > 1.
#[allow(clippy::too_many_arguments)]
pub(super) fn export(
    gains: &crate::model::Gains,
    pbox: &crate::model::ParamBox,
    cfg: &super::EllipsoidConfig,
    verts: &[Matrix3<f64>],
    sol: &EllipsoidSolution,
    w_bar: f64,
    what: &Exported,
    solver: crate::certificate::format::SolverInfo,
) -> super::EllipsoidOutcome {
    use super::{EllipsoidOutcome, NotFound};
    use crate::certificate::format::{
        rows, Claims, Domain, EllipsoidClaims, Level, UnboundedLabel,
    };
    let up = |x: f64| x * (1.0 + 1e-9);
    let mut m = 1e-7;
    let mut last = String::new();
    while m <= 1e-2 {
        let (p, alpha) = back_off(&sol.p, sol.alpha, m);
        let radius = up(bound_of(&p, Objective::Norm));
        let comp = [0, 1, 2].map(|i| up(bound_of(&p, Objective::component(i))));
        let basin_gamma = match what.domain {
            Domain::Box(d) => {
                let pinv = p.try_inverse().unwrap_or_else(Matrix3::zeros);
                let g = (0..3)
                    .map(|i| d[i] * d[i] / pinv[(i, i)])
                    .fold(f64::INFINITY, f64::min)
                    * (1.0 - 1e-9);
                if g.is_nan() || g <= 1.0 {
                    return EllipsoidOutcome::NotFound {
                        reason: NotFound::OutsideDomain { level: g },
                    };
                }
                Level::Value(g)
            }
            _ => Level::Unbounded(UnboundedLabel::Unbounded),
        };
        let claims = EllipsoidClaims {
            domain: what.domain,
            objective: cfg.objective,
            p: rows(&p),
            alpha,
            w_bar,
            radius,
            component_bounds: comp,
            basin_gamma,
            vertices: verts.iter().map(rows).collect(),
            backoff: m,
            model: what.model.clone(),
        };
        let cert = crate::certificate::format::Certificate::header(
            gains,
            pbox,
            cfg.embedding,
            Claims::Ellipsoid(claims),
            solver.clone(),
        );
        let report = crate::certificate::verify::verify_own_export(&cert);
        if report.is_valid() {
            return EllipsoidOutcome::Certified(Box::new(cert));
        }
        last = report.first_failure().unwrap_or_default();
        m *= 10.0;
    }
    EllipsoidOutcome::Inconclusive {
        reason: format!("no backed-off ellipsoid passed the exact check ({last})"),
    }
}
