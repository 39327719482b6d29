//! The options of one stage of the search, nested by what they steer: where the samples lie
//! ([`SamplerOptions`]), the step SDP and its retries ([`StepOptions`]), the steps in `M_σ`
//! ([`WalkOptions`]) and the verifier ([`BnbOptions`]). Every rule is checked once, by
//! [`SearchOptions::validate`].

use crate::certificate::bnb::BnbOptions;

use super::error::SearchError;

/// Where the sampler's rays start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RayOrigin {
    /// From `e = 0`.
    Zero,
    /// From the f64 minimizer of the previous `V`: when the slip moves the sublevel set away
    /// from the origin, `V(0)` approaches 1 and rays from 0 miss much of the band.
    Minimizer,
}

/// Rows that keep the new shell where the samples are (not used for the quadratic basis,
/// whose sublevel sets are ellipsoids already).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Guards {
    /// No guard rows (a basis whose sublevel sets may then move freely between samples).
    Off,
    /// `V ≤ 1 − β/2` at inner points, `V ≥ γ_b (1 + β/2)` at the outer guard points of the
    /// rays, and `V` growing outward (`(e − o)·∇V ≥ 0`) at the band samples.
    Band,
    /// [`Guards::Band`], and `V` growing outward at the outer guard points too, so the new
    /// shell cannot reappear between the outer guards.
    BandAndOutward,
}

/// Which sampled rows enter each SDP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowSelection {
    /// An active-set loop: the rows nearest to active under the previous candidate plus an
    /// even cover, then the violated ones, until every row holds (the full-row SDP's answer
    /// with far fewer rows per solve).
    ActiveSet,
    /// Every row in every solve (the reference the active set is tested against).
    All,
}

/// The samples of the band `{1 − β ≤ V_prev ≤ γ_b (1 + β)}` the step SDP is posed on.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerOptions {
    /// Rays (a Fibonacci sphere scaled by the set's extent).
    pub rays: usize,
    /// Points per ray, stratified between the crossings of the band's two levels.
    pub points_per_ray: usize,
    /// Band extension `β ∈ (0, 1)`.
    pub beta: f64,
    /// Where the rays start.
    pub origin: RayOrigin,
    /// Where the outer guard points sit along each ray, as multiples (`≥ 1`) of the ray's
    /// crossing of `γ_b (1 + β)`.
    pub outer_guard_factors: Vec<f64>,
    /// Points added around each counterexample of the verifier: the corners and face centres
    /// of the boxes `e ± k·δ` (`k = 1 … cex_shells`, `δ_a = cex_spread · r_a`, `r` the
    /// verifier's region), 26 per `k`; 0: only the counterexample itself.
    pub cex_shells: usize,
    /// Relative spread `δ_a / r_a` of the points around a counterexample.
    pub cex_spread: f64,
}

/// The step SDP (`docs/math.md §9`) and how a failing step is retried.
#[derive(Debug, Clone, PartialEq)]
pub struct StepOptions {
    /// Least sampled margin `m` (fraction of α).
    pub margin: f64,
    /// Most sampled margin rewarded by the objective (fraction of α).
    pub margin_cap: f64,
    /// Weight of the bound `t / t_prev` in the objective of a step in `M_σ`.
    pub bound_weight: f64,
    /// Initial trust region `ρ` (in the scaled entries `P̃`).
    pub rho: f64,
    /// Smallest trust region tried before the step gives up.
    pub min_rho: f64,
    /// Multipliers of the previous α tried in turn.
    pub alpha_factors: Vec<f64>,
    /// Rounds of "add the verifier's counterexamples and re-solve" per trust region.
    pub cex_rounds: usize,
    /// Guard rows.
    pub guards: Guards,
    /// Rows per solve.
    pub rows: RowSelection,
    /// Predictor of a step from `m` to `m'`: the previous `V` dilated, `V(e/λ)` with
    /// `λ = (m'/m)^predictor`, centres the trust region and carries the samples. For the
    /// linearized error dynamics the push of the slip is linear in `M_σ`, so `1` puts the
    /// samples where the new shell is expected; `0` is the previous `V` itself. No predictor
    /// for the trig basis (no dilation of `sin e3`) nor at fixed Θ.
    pub predictor: f64,
}

/// A step size in `M_σ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepSize {
    /// This many units of `M_σ`.
    Absolute(f64),
    /// A fraction of the plan's target `M_σ`.
    OfTarget(f64),
    /// A fraction of the `M_σ` the stage starts from.
    OfStart(f64),
}

/// The smallest step in `M_σ` before a stage stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepFloor {
    /// `min(max(absolute, min(of_target·target, at_most)), of_seed·seed)`: a floor of the
    /// box's own scale (a box whose frontier is small gets a small floor), never above
    /// `at_most` (else the first failure would end the walk) nor above a fraction of the
    /// seed's `M_σ`.
    Scaled {
        /// The floor for a target of ordinary scale.
        absolute: f64,
        /// At least this fraction of the target (0: none).
        of_target: f64,
        /// At most this (caps `of_target`).
        at_most: f64,
        /// At most this fraction of the seed's `M_σ`.
        of_seed: f64,
    },
    /// A fraction of the stage's first step (a class whose SDPs are long takes no long
    /// series of ever smaller steps).
    OfFirstStep(f64),
}

/// The steps in `M_σ` of a walk stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkOptions {
    /// The first step (grown by 1.5 after a proven step, halved after a failed one).
    pub first_step: StepSize,
    /// The floor.
    pub min_step: StepFloor,
}

impl WalkOptions {
    /// The first step and the floor of a stage from `start` towards `target`, with the seed
    /// at `seed`.
    pub(crate) fn resolve(&self, target: f64, start: f64, seed: f64) -> (f64, f64) {
        let first = match self.first_step {
            StepSize::Absolute(h) => h,
            StepSize::OfTarget(f) => f * target,
            StepSize::OfStart(f) => f * start,
        };
        let floor = match self.min_step {
            StepFloor::Scaled {
                absolute,
                of_target,
                at_most,
                of_seed,
            } => absolute
                .max((of_target * target).min(at_most))
                .min(of_seed * seed),
            StepFloor::OfFirstStep(f) => f * first,
        };
        (first, floor)
    }
}

/// Everything one stage of the search is steered by.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchOptions {
    /// Where the samples lie.
    pub sampler: SamplerOptions,
    /// The step SDP.
    pub step: StepOptions,
    /// The steps in `M_σ` (not read at fixed Θ).
    pub walk: WalkOptions,
    /// The rigorous verifier every candidate is handed to.
    pub verifier: BnbOptions,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            sampler: SamplerOptions {
                rays: 1500,
                points_per_ray: 3,
                beta: 0.05,
                origin: RayOrigin::Zero,
                outer_guard_factors: vec![1.0, 1.3],
                cex_shells: 0,
                cex_spread: 0.01,
            },
            step: StepOptions {
                margin: 0.02,
                margin_cap: 0.3,
                bound_weight: 0.05,
                rho: 0.05,
                min_rho: 0.005,
                alpha_factors: vec![1.0, 0.7, 1.4],
                cex_rounds: 3,
                guards: Guards::Band,
                rows: RowSelection::ActiveSet,
                predictor: 0.0,
            },
            walk: WalkOptions {
                first_step: StepSize::Absolute(0.01),
                min_step: StepFloor::Scaled {
                    absolute: 0.001,
                    of_target: 0.0,
                    at_most: f64::INFINITY,
                    of_seed: 0.25,
                },
            },
            verifier: BnbOptions {
                max_cells: 3_000_000,
                max_counterexamples: 64,
                ..BnbOptions::default()
            },
        }
    }
}

/// `Err` naming `name`, its value and the rule.
fn rule(ok: bool, name: &'static str, value: f64, rule: &'static str) -> Result<(), SearchError> {
    if ok {
        Ok(())
    } else {
        Err(SearchError::Option { name, value, rule })
    }
}

impl SearchOptions {
    /// Checks every option against its rule (the only place they are checked).
    pub fn validate(&self) -> Result<(), SearchError> {
        let s = &self.sampler;
        rule(s.rays >= 1, "sampler.rays", s.rays as f64, "rays >= 1")?;
        rule(
            s.points_per_ray >= 1,
            "sampler.points_per_ray",
            s.points_per_ray as f64,
            "points_per_ray >= 1",
        )?;
        rule(
            s.beta > 0.0 && s.beta < 1.0,
            "sampler.beta",
            s.beta,
            "0 < beta < 1",
        )?;
        for &f in &s.outer_guard_factors {
            rule(
                f.is_finite() && f >= 1.0,
                "sampler.outer_guard_factors",
                f,
                "each factor finite and >= 1",
            )?;
        }
        rule(
            s.cex_spread.is_finite() && s.cex_spread > 0.0,
            "sampler.cex_spread",
            s.cex_spread,
            "cex_spread > 0 and finite",
        )?;
        let t = &self.step;
        rule(
            t.margin.is_finite() && t.margin >= 0.0,
            "step.margin",
            t.margin,
            "margin >= 0 and finite",
        )?;
        rule(
            t.margin_cap.is_finite() && t.margin_cap >= t.margin,
            "step.margin_cap",
            t.margin_cap,
            "margin_cap >= margin and finite",
        )?;
        rule(
            t.bound_weight.is_finite() && t.bound_weight >= 0.0,
            "step.bound_weight",
            t.bound_weight,
            "bound_weight >= 0 and finite",
        )?;
        rule(
            t.min_rho.is_finite() && t.min_rho > 0.0,
            "step.min_rho",
            t.min_rho,
            "min_rho > 0 and finite",
        )?;
        rule(
            t.rho.is_finite() && t.rho >= t.min_rho,
            "step.rho",
            t.rho,
            "rho >= min_rho and finite",
        )?;
        rule(
            !t.alpha_factors.is_empty(),
            "step.alpha_factors",
            t.alpha_factors.len() as f64,
            "at least one factor",
        )?;
        for &f in &t.alpha_factors {
            rule(
                f.is_finite() && f > 0.0,
                "step.alpha_factors",
                f,
                "each factor > 0 and finite",
            )?;
        }
        rule(
            t.predictor.is_finite() && t.predictor >= 0.0,
            "step.predictor",
            t.predictor,
            "predictor >= 0 and finite",
        )?;
        let positive = |x: f64| x.is_finite() && x > 0.0;
        match self.walk.first_step {
            StepSize::Absolute(h) | StepSize::OfTarget(h) | StepSize::OfStart(h) => rule(
                positive(h),
                "walk.first_step",
                h,
                "first step > 0 and finite",
            )?,
        }
        match self.walk.min_step {
            StepFloor::Scaled {
                absolute,
                of_target,
                at_most,
                of_seed,
            } => {
                rule(positive(absolute), "walk.min_step", absolute, "floor > 0")?;
                rule(
                    of_target.is_finite() && of_target >= 0.0,
                    "walk.min_step.of_target",
                    of_target,
                    ">= 0 and finite",
                )?;
                rule(at_most > 0.0, "walk.min_step.at_most", at_most, "> 0")?;
                rule(positive(of_seed), "walk.min_step.of_seed", of_seed, "> 0")?;
            }
            StepFloor::OfFirstStep(f) => rule(
                positive(f) && f <= 1.0,
                "walk.min_step",
                f,
                "0 < fraction of the first step <= 1",
            )?,
        }
        let v = &self.verifier;
        rule(
            v.max_cells >= 1,
            "verifier.max_cells",
            v.max_cells as f64,
            "max_cells >= 1",
        )?;
        rule(
            v.bound_tolerance > 0.0 && v.bound_tolerance < 1.0,
            "verifier.bound_tolerance",
            v.bound_tolerance,
            "0 < bound_tolerance < 1",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid_and_every_rule_refuses_its_value() {
        SearchOptions::default().validate().unwrap();
        let bad = |f: &dyn Fn(&mut SearchOptions)| {
            let mut o = SearchOptions::default();
            f(&mut o);
            o.validate().unwrap_err()
        };
        let e = bad(&|o| o.sampler.beta = 1.0);
        assert!(
            matches!(
                e,
                SearchError::Option {
                    name: "sampler.beta",
                    ..
                }
            ),
            "{e}"
        );
        let e = bad(&|o| o.step.alpha_factors.clear());
        assert!(matches!(
            e,
            SearchError::Option {
                name: "step.alpha_factors",
                ..
            }
        ));
        let e = bad(&|o| o.step.rho = 0.001);
        assert!(matches!(
            e,
            SearchError::Option {
                name: "step.rho",
                ..
            }
        ));
        let e = bad(&|o| o.walk.first_step = StepSize::OfTarget(f64::NAN));
        assert!(matches!(
            e,
            SearchError::Option {
                name: "walk.first_step",
                ..
            }
        ));
        let e = bad(&|o| o.sampler.outer_guard_factors = vec![1.0, 0.5]);
        assert_eq!(
            e.to_string(),
            "sampler.outer_guard_factors = 0.5 violates the rule each factor finite and >= 1"
        );
    }

    #[test]
    fn a_scaled_floor_follows_the_target_and_the_seed() {
        let w = WalkOptions {
            first_step: StepSize::OfTarget(0.1),
            min_step: StepFloor::Scaled {
                absolute: 0.001,
                of_target: 0.01,
                at_most: 0.005,
                of_seed: 0.25,
            },
        };
        // target 0.5: first step 0.05, floor max(0.001, min(0.005, 0.005)) = 0.005
        assert_eq!(w.resolve(0.5, 0.4, 1.0), (0.05, 0.005));
        // target 2: the floor is capped at 0.005; a seed at 0.008 caps it at 0.002
        assert_eq!(w.resolve(2.0, 0.4, 0.008).1, 0.002);
        let d = WalkOptions {
            first_step: StepSize::OfStart(0.043),
            min_step: StepFloor::OfFirstStep(0.5),
        };
        let (h, f) = d.resolve(0.05, 0.04, 0.01);
        assert!((h - 0.043 * 0.04).abs() < 1e-18 && (f - 0.5 * h).abs() < 1e-18);
    }
}
