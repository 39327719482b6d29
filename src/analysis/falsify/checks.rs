//! The claims of a certificate checked densely along one trajectory.

use std::fmt;
use std::ops::ControlFlow;

use nalgebra::{Matrix3, Vector3};
use serde::{Serialize, Serializer};

use super::{FalsifyConfig, FalsifyError};
use crate::certificate::{Basin, Guarantee, Lyapunov};
use crate::model::ParamBox;
use crate::ode::OdeError;
use crate::sim::{posture_error, Observer, RobotSystem};

/// A claim of the certificate that a trajectory can break.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Claim {
    /// `V(t) ≤ 1 + max(V(s) − 1, 0) e^{−α (t − s)}` (ellipsoids).
    Attraction,
    /// `‖e(t)‖ ≤ radius·√b(t)` (ellipsoids) or `≤ max(κ‖e(s)‖, u_b)` (Lemma 1).
    NormBound,
    /// `|e_i(t)| ≤ component_bounds[i]·√b(t)` (ellipsoids), `i` 0-based.
    ComponentBound(usize),
    /// Shell certificates: `e(t)` stays in the proven region `R = Π [−r_i, r_i]` (the basin
    /// `{V ≤ γ_b} ∩ R` is forward invariant; nothing is claimed outside `R`). An excursion
    /// names the component with the largest `|e_i| / r_i`.
    Region,
}

impl Claim {
    /// A short description of the claim.
    pub fn describe(&self) -> String {
        match self {
            Claim::Attraction => "V(t) <= 1 + max(V(s) - 1, 0) exp(-alpha (t - s))".into(),
            Claim::NormBound => "|e(t)| <= certified norm bound".into(),
            Claim::ComponentBound(i) => format!("|e{}(t)| <= certified component bound", i + 1),
            Claim::Region => "e(t) stays in the proven region R".into(),
        }
    }

    pub(super) fn slot(&self) -> usize {
        match self {
            Claim::Attraction => 0,
            Claim::NormBound => 1,
            Claim::ComponentBound(i) => 2 + i,
            Claim::Region => 5,
        }
    }
}

/// A sample where a trajectory exceeded a claimed bound beyond the tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excursion {
    /// The claim.
    pub claim: Claim,
    /// Time of the sample.
    pub t: f64,
    /// The value (`V`, `‖e‖` or `|e_i|`).
    pub value: f64,
    /// The bound at that time (without tolerance).
    pub bound: f64,
    /// The error `e` at that time.
    pub e: [f64; 3],
}

impl Excursion {
    /// `value / bound`.
    pub fn ratio(&self) -> f64 {
        self.value / self.bound
    }
}

/// Why a trial stopped before `t_end`. `Display` gives the sentence of the reports;
/// serialized as that sentence.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StopReason {
    /// `‖e‖` exceeded the divergence limit (or is not finite).
    Diverged {
        /// The sampled `‖e‖`.
        norm: f64,
        /// When.
        t: f64,
        /// The limit.
        limit: f64,
    },
    /// The integrator gave up.
    Integration(OdeError),
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::Diverged { norm, t, limit } => write!(
                f,
                "diverged: |e| = {norm:.3e} at t = {t:.3} s exceeds {limit:.0e}"
            ),
            StopReason::Integration(e) => write!(f, "integration stopped: {e}"),
        }
    }
}

impl Serialize for StopReason {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// The guarantee in the form the checks use.
#[derive(Debug, Clone)]
pub(super) struct Prepared {
    /// The certificate's `V`.
    pub(super) lyapunov: Lyapunov,
    /// `P` of a quadratic `V` (zero for a basis `V`, where it is not used).
    pub(super) p: Matrix3<f64>,
    /// `L⁻ᵀ` with `P = LLᵀ`: `e = L⁻ᵀ u` has `eᵀPe = ‖u‖²`.
    pub(super) l_inv_t: Matrix3<f64>,
    lam_max: f64,
    kind: Kind,
    pub(super) basin: Basin,
    pub(super) m_sigma: f64,
    pub(super) pbox: ParamBox,
    pub(super) binding: bool,
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Ellipsoid {
        alpha: f64,
        radius: Option<f64>,
        components: Option<[f64; 3]>,
    },
    Lemma1 {
        u_b: Option<f64>,
        kappa: f64,
    },
    /// A shell certificate (`V = z(e)ᵀPz(e)`): the attraction envelope as for ellipsoids; the
    /// norm and component bounds hold on `{V ≤ 1} ∩ R`, so they are checked at samples where the
    /// certified envelope (or `V` itself) is `≤ 1`; `e` stays in the region `R` at every sample.
    Shell {
        alpha: f64,
        radius: f64,
        components: [f64; 3],
        region: [f64; 3],
    },
}

fn positive_finite(what: &str, x: f64) -> Result<f64, FalsifyError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(FalsifyError::Guarantee(format!(
            "{what} = {x} must be finite and > 0"
        )))
    }
}

impl Prepared {
    pub(super) fn new(g: &Guarantee) -> Result<Self, FalsifyError> {
        let b = &g.param_box;
        let pbox = ParamBox::new(b.mu, b.m_v, b.m_omega, b.m_sigma)?;
        let q = match &g.lyapunov {
            Lyapunov::Quadratic(q) => q,
            Lyapunov::Basis { basis, p } => return Self::new_shell(g, pbox, *basis, p),
        };
        let p = Matrix3::from_fn(|i, j| q[i][j]);
        if p.iter().any(|x| !x.is_finite()) {
            return Err(FalsifyError::Guarantee("P has a non-finite entry".into()));
        }
        let scale = p.amax();
        if (p - p.transpose()).amax() > 1e-9 * scale {
            return Err(FalsifyError::Guarantee("P is not symmetric".into()));
        }
        let chol = p
            .cholesky()
            .ok_or_else(|| FalsifyError::Guarantee("P is not positive definite".into()))?;
        let l_inv_t = chol
            .l()
            .try_inverse()
            .ok_or_else(|| FalsifyError::Guarantee("P is not positive definite".into()))?
            .transpose();
        let eig = p.symmetric_eigenvalues();
        let (lam_min, lam_max) = (eig.min(), eig.max());
        if lam_min <= 0.0 {
            return Err(FalsifyError::Guarantee("P is not positive definite".into()));
        }
        let kind = match g.alpha {
            Some(alpha) => Kind::Ellipsoid {
                alpha: positive_finite("alpha", alpha)?,
                radius: g
                    .norm_bound
                    .map(|r| positive_finite("norm bound", r))
                    .transpose()?,
                components: g
                    .component_bounds
                    .map(|c| -> Result<[f64; 3], FalsifyError> {
                        for x in c {
                            positive_finite("component bound", x)?;
                        }
                        Ok(c)
                    })
                    .transpose()?,
            },
            None => Kind::Lemma1 {
                u_b: g
                    .norm_bound
                    .map(|r| positive_finite("norm bound", r))
                    .transpose()?,
                kappa: (lam_max / lam_min).sqrt(),
            },
        };
        match g.basin {
            Basin::Everywhere => {}
            Basin::Ball(r) => {
                positive_finite("basin radius", r)?;
            }
            Basin::Level(gamma) => {
                positive_finite("basin level", gamma)?;
            }
            Basin::Shell { .. } => {
                return Err(FalsifyError::Guarantee(
                    "a shell basin needs a basis V (not eᵀPe)".into(),
                ))
            }
        }
        Ok(Prepared {
            lyapunov: g.lyapunov.clone(),
            p,
            l_inv_t,
            lam_max,
            kind,
            basin: g.basin,
            m_sigma: pbox.m_sigma(),
            pbox,
            binding: g.validity != "local",
        })
    }

    /// A shell guarantee: `V` over a basis, basin `{V ≤ γ_b} ∩ R`.
    fn new_shell(
        g: &Guarantee,
        pbox: ParamBox,
        basis: crate::certificate::basis::Basis,
        p: &[f64],
    ) -> Result<Self, FalsifyError> {
        let n = basis.dim();
        if p.len() != n * n || p.iter().any(|x| !x.is_finite()) {
            return Err(FalsifyError::Guarantee(format!(
                "P of the {} basis must be {n}×{n} finite numbers",
                basis.name()
            )));
        }
        let alpha = positive_finite("alpha", g.alpha.unwrap_or(f64::NAN))?;
        let radius = positive_finite("norm bound", g.norm_bound.unwrap_or(f64::NAN))?;
        let components = g.component_bounds.unwrap_or([f64::NAN; 3]);
        for x in components {
            positive_finite("component bound", x)?;
        }
        let Basin::Shell { gamma_b, region } = g.basin else {
            return Err(FalsifyError::Guarantee(
                "a basis V needs a shell basin {V ≤ γ_b} ∩ R".into(),
            ));
        };
        positive_finite("basin level", gamma_b)?;
        for r in region {
            positive_finite("region half-width", r)?;
        }
        Ok(Prepared {
            lyapunov: g.lyapunov.clone(),
            p: Matrix3::zeros(),
            l_inv_t: Matrix3::zeros(),
            lam_max: 0.0,
            kind: Kind::Shell {
                alpha,
                radius,
                components,
                region,
            },
            basin: g.basin,
            m_sigma: pbox.m_sigma(),
            pbox,
            binding: g.validity != "local",
        })
    }

    pub(super) fn v(&self, e: &Vector3<f64>) -> f64 {
        match self.lyapunov {
            Lyapunov::Quadratic(_) => e.dot(&(self.p * e)),
            Lyapunov::Basis { .. } => self.lyapunov.value(&[e[0], e[1], e[2]]),
        }
    }
}

/// Number of claims a trial can break (attraction, norm, e1, e2, e3, region).
pub(super) const CLAIM_SLOTS: usize = 6;

/// Divergence rule: `‖e‖` beyond this stops a trial.
const DIVERGED_NORM: f64 = 1e3;

/// The dense checks of one trajectory: an [`Observer`] of the simulator's driver.
pub(super) struct Checker<'a> {
    prep: &'a Prepared,
    cfg: &'a FalsifyConfig,
    late_start: f64,
    /// Ellipsoids: the smallest certified `V − 1` envelope so far (decayed to `last_t`).
    excess: f64,
    /// Lemma 1: the smallest `‖e(s)‖` over samples inside the basin ball.
    min_norm_in_basin: f64,
    pub(super) last_t: f64,
    pub(super) worst: [Option<Excursion>; CLAIM_SLOTS],
    pub(super) late_max_norm: f64,
    pub(super) late_max_norm_t: f64,
    pub(super) late_max_abs: [f64; 3],
    pub(super) late_max_v: f64,
    pub(super) late_samples: usize,
    pub(super) max_norm: f64,
    pub(super) stop: Option<StopReason>,
}

impl<'a> Checker<'a> {
    pub(super) fn new(prep: &'a Prepared, cfg: &'a FalsifyConfig, e0: &[f64; 3]) -> Self {
        let e = Vector3::new(e0[0], e0[1], e0[2]);
        let v0 = prep.v(&e);
        Checker {
            prep,
            cfg,
            late_start: cfg.late_window_range().0,
            excess: (v0 - 1.0).max(0.0),
            min_norm_in_basin: e.norm(),
            last_t: 0.0,
            worst: [None; CLAIM_SLOTS],
            late_max_norm: 0.0,
            late_max_norm_t: 0.0,
            late_max_abs: [0.0; 3],
            late_max_v: 0.0,
            late_samples: 0,
            max_norm: 0.0,
            stop: None,
        }
    }

    fn record(&mut self, claim: Claim, t: f64, value: f64, bound: f64, e: &[f64; 3]) {
        let x = Excursion {
            claim,
            t,
            value,
            bound,
            e: *e,
        };
        let slot = &mut self.worst[claim.slot()];
        if slot.is_none_or(|w| x.ratio() > w.ratio()) {
            *slot = Some(x);
        }
    }

    /// Checks one sample; `false` when the trial must stop (diverged).
    /// `excess ← excess·e^{−α (t − t_last)}`; nothing to compute once the envelope has reached
    /// 1 (`excess = 0`, the usual case late in a run: the same value without the `exp`).
    #[inline(always)]
    fn decay_excess(&mut self, alpha: f64, t: f64) {
        if self.excess != 0.0 {
            self.excess *= (-alpha * (t - self.last_t)).exp();
        }
    }

    pub(super) fn check(&mut self, t: f64, e: &[f64; 3]) -> bool {
        let ev = Vector3::new(e[0], e[1], e[2]);
        let norm = ev.norm();
        if !norm.is_finite() || norm > DIVERGED_NORM {
            self.stop = Some(StopReason::Diverged {
                norm,
                t,
                limit: DIVERGED_NORM,
            });
            if let Some(bound) = self.norm_bound_now() {
                self.record(Claim::NormBound, t, norm, bound, e);
            }
            return false;
        }
        self.max_norm = self.max_norm.max(norm);
        let (rel, eps) = (self.cfg.rel_tol, self.cfg.state_tol);
        if let Kind::Shell {
            alpha,
            radius,
            components,
            region,
        } = self.prep.kind
        {
            // the worst component relative to R; outside R nothing is certified, so leaving R
            // is itself a broken claim (R's boundary has V > γ_b: the basin cannot reach it)
            let k = (0..3)
                .max_by(|&a, &b| (e[a].abs() / region[a]).total_cmp(&(e[b].abs() / region[b])))
                .unwrap_or(0);
            if e[k].abs() > region[k] * (1.0 + rel) + eps {
                self.record(Claim::Region, t, e[k].abs(), region[k], e);
            }
            let v = self.prep.lyapunov.value(e);
            self.decay_excess(alpha, t);
            let bound = 1.0 + self.excess;
            // The slack is ≥ 0, so below `bound (1 + rel)` the claim holds whatever it is: the
            // gradient (the costliest part of a sample) is computed only above.
            if v > bound * (1.0 + rel) {
                let grad = self.prep.lyapunov.gradient(e);
                // first-order slack of V for an error ε in e, doubled for the curvature
                let slack = 2.0 * Vector3::new(grad[0], grad[1], grad[2]).norm() * eps;
                if v > bound * (1.0 + rel) + slack {
                    self.record(Claim::Attraction, t, v, bound, e);
                }
            }
            if self.excess == 0.0 || v <= 1.0 {
                if norm > radius * (1.0 + rel) + eps {
                    self.record(Claim::NormBound, t, norm, radius, e);
                }
                for i in 0..3 {
                    if e[i].abs() > components[i] * (1.0 + rel) + eps {
                        self.record(Claim::ComponentBound(i), t, e[i].abs(), components[i], e);
                    }
                }
            }
            self.excess = self.excess.min((v - 1.0).max(0.0));
            self.late(t, norm, e, v);
            return true;
        }
        let pe = self.prep.p * ev;
        let v = ev.dot(&pe);
        match self.prep.kind {
            Kind::Ellipsoid {
                alpha,
                radius,
                components,
            } => {
                self.decay_excess(alpha, t);
                let bound = 1.0 + self.excess;
                let slack = 2.0 * pe.norm() * eps + self.prep.lam_max * eps * eps;
                if v > bound * (1.0 + rel) + slack {
                    self.record(Claim::Attraction, t, v, bound, e);
                }
                let root = bound.sqrt();
                if let Some(r) = radius {
                    if norm > r * root * (1.0 + rel) + eps {
                        self.record(Claim::NormBound, t, norm, r * root, e);
                    }
                }
                if let Some(c) = components {
                    for i in 0..3 {
                        if e[i].abs() > c[i] * root * (1.0 + rel) + eps {
                            self.record(Claim::ComponentBound(i), t, e[i].abs(), c[i] * root, e);
                        }
                    }
                }
                self.excess = self.excess.min((v - 1.0).max(0.0));
            }
            Kind::Lemma1 { u_b, kappa } => {
                if let Some(u_b) = u_b {
                    let bound = (kappa * self.min_norm_in_basin).max(u_b);
                    if norm > bound * (1.0 + rel) + eps {
                        self.record(Claim::NormBound, t, norm, bound, e);
                    }
                    let inside = match self.prep.basin {
                        Basin::Ball(r) => norm < r,
                        Basin::Level(gamma) => v <= gamma,
                        Basin::Everywhere | Basin::Shell { .. } => true,
                    };
                    if inside {
                        self.min_norm_in_basin = self.min_norm_in_basin.min(norm);
                    }
                }
            }
            Kind::Shell { .. } => unreachable!("handled above"),
        }
        self.late(t, norm, e, v);
        true
    }

    /// Records the late-window maxima of one sample and its time.
    fn late(&mut self, t: f64, norm: f64, e: &[f64; 3], v: f64) {
        self.last_t = t;
        if t >= self.late_start {
            self.late_samples += 1;
            if norm > self.late_max_norm {
                self.late_max_norm = norm;
                self.late_max_norm_t = t;
            }
            for (m, x) in self.late_max_abs.iter_mut().zip(e) {
                *m = m.max(x.abs());
            }
            self.late_max_v = self.late_max_v.max(v);
        }
    }

    /// The current norm bound (for reporting a divergence).
    fn norm_bound_now(&self) -> Option<f64> {
        match self.prep.kind {
            Kind::Ellipsoid { radius, .. } => radius.map(|r| r * (1.0 + self.excess).sqrt()),
            Kind::Lemma1 { u_b, kappa } => u_b.map(|u| (kappa * self.min_norm_in_basin).max(u)),
            Kind::Shell { radius, .. } => (self.excess == 0.0).then_some(radius),
        }
    }
}

impl Observer for Checker<'_> {
    fn observe(
        &mut self,
        _sys: &RobotSystem<'_>,
        t: f64,
        y: &[f64; 6],
        _index: Option<usize>,
    ) -> ControlFlow<()> {
        let e = posture_error(&[y[0], y[1], y[2]], &[y[3], y[4], y[5]]);
        if self.check(t, &e) {
            ControlFlow::Continue(())
        } else {
            ControlFlow::Break(())
        }
    }
}
