//! What the simulator does near an equilibrium: the nonlinear confirmation of the linear
//! prediction.
//!
//! [`simulate_near`] starts the six-state robot ([`crate::sim::simulate`]) on the straight
//! reference `(v_ref, 0)` with constant slip σ at the error `e* + δ (1, 1, 1)` (δ =
//! [`BehaviourConfig::perturbation`]), integrates to [`BehaviourConfig::t_end`] at
//! [`BehaviourConfig::tol`], and reads the last [`BehaviourConfig::window`] seconds sampled every
//! [`BehaviourConfig::step`] (the integrator's dense output). With `d(t) = ‖e(t) − e*‖∞`, `D1`,
//! `D2` its maxima over the first and second half of the window and `h` the half length, the
//! measured growth rate is `ln(D2/D1)/h` (≈ the largest real part while the motion is small).
//! The verdict, in this order:
//!
//! 1. the heading error leaves `|e3| ≤ 4π` (the simulator's rule): [`Behaviour::SpinsAway`];
//!    any other divergence: [`Behaviour::Diverges`];
//! 2. `D2 ≤` [`SETTLED`]: [`Behaviour::Settles`];
//! 3. `|rate| ≤ 1e−3·|Re λ_max| + 1e−6` (the amplitude holds while the linearization says it
//!    should grow or decay), `D2 > 1e−6` and at least three upward crossings of the mean by the
//!    component with the largest swing: [`Behaviour::LimitCycle`], with the period (mean spacing
//!    of those crossings, linearly interpolated) and the componentwise extremes;
//! 4. otherwise [`Behaviour::Approaches`] (rate < 0) or [`Behaviour::Departs`] (rate > 0): the
//!    run ended before the motion did.
//!
//! The run gets at most [`MAX_STEPS`] integrator steps. Near a fast equilibrium (large `v_ref`,
//! where the Jacobian's eigenvalues grow like `k2 v_ref²`) the error equation is stiff and the
//! explicit integrator would need millions of steps for a verdict; past the budget the answer is
//! [`Behaviour::Undecided`] (a status: the linear analysis still stands, the simulation did not
//! confirm it), not an error.

use serde::{Deserialize, Serialize};

use super::StabilityError;
use crate::analysis::equilibrium::Equilibrium;
use crate::model::{Gains, InvalidValue};
use crate::ode::{OdeError, Options};
use crate::sim::reference::ReferenceProfile;
use crate::sim::robot::postures_for_error;
use crate::sim::slip::SlipProfile;
use crate::sim::{simulate, Divergence, Sampling, SimConfig, SimError};

/// Late distance to the equilibrium below which the robot has settled there.
pub const SETTLED: f64 = 1e-9;

/// Longest run of [`simulate_near`] (s): a limit cycle costs about 50 ms per 800 s.
pub const MAX_T_END: f64 = 1e5;

/// Step budget of one [`simulate_near`] run: under a second of integration on one core. The paper's
/// operating points need at most a few 10⁵ steps for 800 s.
pub const MAX_STEPS: u64 = 1_000_000;

/// Settings of [`simulate_near`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BehaviourConfig {
    /// Length of the run (s).
    pub t_end: f64,
    /// Length of the window at the end of the run that is read (s), `< t_end`.
    pub window: f64,
    /// Sampling step in the window (s).
    pub step: f64,
    /// Initial offset δ of every error component from the equilibrium.
    pub perturbation: f64,
    /// Integrator rtol = atol.
    pub tol: f64,
}

impl Default for BehaviourConfig {
    /// The paper's horizon and tolerance: 800 s at 1e−12, the last 100 s read every 1 ms,
    /// starting 1e−3 off the equilibrium.
    fn default() -> Self {
        BehaviourConfig {
            t_end: 800.0,
            window: 100.0,
            step: 1e-3,
            perturbation: 1e-3,
            tol: 1e-12,
        }
    }
}

impl BehaviourConfig {
    /// Checks the rules: all finite and positive, `t_end ≤` [`MAX_T_END`], `window < t_end`, `step ≤ window/10`,
    /// `tol < 1`, at most 10⁷ window samples.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        for (name, v) in [
            ("t_end", self.t_end),
            ("window", self.window),
            ("step", self.step),
            ("perturbation", self.perturbation),
            ("tol", self.tol),
        ] {
            if !v.is_finite() {
                return Err(InvalidValue::not_finite(name, v));
            }
            if v <= 0.0 {
                return Err(InvalidValue::new(name, v, "positive"));
            }
        }
        if self.t_end > MAX_T_END {
            return Err(InvalidValue::new("t_end", self.t_end, "t_end <= 100000"));
        }
        if self.window >= self.t_end {
            return Err(InvalidValue::new("window", self.window, "window < t_end"));
        }
        if self.step > self.window / 10.0 || self.window / self.step > 1e7 {
            return Err(InvalidValue::new(
                "step",
                self.step,
                "window/1e7 <= step <= window/10",
            ));
        }
        if self.tol >= 1.0 {
            return Err(InvalidValue::new("tol", self.tol, "tol < 1"));
        }
        Ok(())
    }
}

/// What the simulation did (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Behaviour {
    /// Came to rest at the equilibrium.
    Settles {
        /// `D2`, the late distance to `e*`.
        distance: f64,
    },
    /// Still approaching the equilibrium at the end of the run.
    Approaches {
        /// `D2`.
        distance: f64,
    },
    /// Oscillates on a limit cycle around the equilibrium.
    LimitCycle {
        /// Period (s).
        period: f64,
        /// Componentwise minimum of `e` over the window.
        min: [f64; 3],
        /// Componentwise maximum.
        max: [f64; 3],
    },
    /// Still moving away from the equilibrium at the end of the run (no cycle reached yet).
    Departs {
        /// `D2`.
        distance: f64,
    },
    /// The heading error left `|e3| ≤ 4π`: the robot spins away.
    SpinsAway {
        /// When (s).
        t: f64,
        /// The heading error then (rad).
        e3: f64,
    },
    /// Another divergence (‖e‖ too large, integration stopped).
    Diverges {
        /// The simulator's sentence.
        reason: String,
    },
    /// The run spent [`MAX_STEPS`] integrator steps before `t_end` (a stiff error equation):
    /// no verdict from the simulation.
    Undecided {
        /// Time reached (s).
        t: f64,
        /// Steps spent.
        steps: u64,
    },
}

impl Behaviour {
    /// The kind in a few words.
    pub fn name(&self) -> &'static str {
        match self {
            Behaviour::Settles { .. } => "settles",
            Behaviour::Approaches { .. } => "approaches (still settling)",
            Behaviour::LimitCycle { .. } => "limit cycle",
            Behaviour::Departs { .. } => "departs (no cycle reached yet)",
            Behaviour::SpinsAway { .. } => "spins away",
            Behaviour::Diverges { .. } => "diverges",
            Behaviour::Undecided { .. } => "undecided (step budget spent)",
        }
    }

    /// Whether the run ended at (or still converging to) the equilibrium.
    pub fn settling(&self) -> bool {
        matches!(
            self,
            Behaviour::Settles { .. } | Behaviour::Approaches { .. }
        )
    }
}

/// A simulation near an equilibrium and its verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulatedBehaviour {
    /// The settings.
    pub config: BehaviourConfig,
    /// The initial error `e* + δ (1, 1, 1)`.
    pub start: [f64; 3],
    /// The verdict.
    pub behaviour: Behaviour,
    /// `ln(D2/D1)/h` (1/s), `None` when the run diverged or settled to rounding level.
    pub growth_rate: Option<f64>,
    /// The largest real part of the eigenvalues at `e*` (the linear prediction of the rate).
    pub predicted_rate: f64,
}

/// Simulates the robot near `eq` (module docs). `eq` must be an equilibrium on a straight line
/// (`ω_ref = 0`), as those of [`crate::analysis::equilibrium`].
pub fn simulate_near(
    gains: &Gains,
    eq: &Equilibrium,
    cfg: &BehaviourConfig,
) -> Result<SimulatedBehaviour, StabilityError> {
    cfg.validate()?;
    let e_star = [eq.e[0], eq.e[1], eq.e[2]];
    let start = e_star.map(|x| x + cfg.perturbation);
    let (q_ref, q_pos) = postures_for_error(&start);
    let t0 = cfg.t_end - cfg.window;
    let sim = SimConfig {
        gains: *gains,
        reference: ReferenceProfile::Constant {
            v: eq.theta.v_ref,
            omega: 0.0,
        },
        slip: SlipProfile::Constant(eq.theta.sigma),
        q0_pos: q_pos,
        q0_ref: q_ref,
        t_end: cfg.t_end,
        options: Options {
            rtol: cfg.tol,
            atol: cfg.tol,
            max_steps: MAX_STEPS,
            ..Options::default()
        },
        window: Some((t0, cfg.t_end)),
    };
    // The verdict of a diverged run is its first divergence: the rest of the run is not read.
    let sampling = Sampling {
        window_step: cfg.step,
        keep_window_samples: true,
        stop_at_divergence: true,
        ..Sampling::default()
    };
    let r = match simulate(&sim, &sampling) {
        Err(SimError::Ode(OdeError::TooManySteps { t, steps })) => {
            return Ok(SimulatedBehaviour {
                config: *cfg,
                start,
                behaviour: Behaviour::Undecided { t, steps },
                growth_rate: None,
                predicted_rate: eq.max_real_part(),
            })
        }
        r => r?,
    };
    let predicted_rate = eq.max_real_part();
    let out = |behaviour, growth_rate| SimulatedBehaviour {
        config: *cfg,
        start,
        behaviour,
        growth_rate,
        predicted_rate,
    };
    match &r.diverged {
        Some(Divergence::HeadingError { e3, t, .. }) => {
            return Ok(out(Behaviour::SpinsAway { t: *t, e3: *e3 }, None))
        }
        Some(d) => {
            return Ok(out(
                Behaviour::Diverges {
                    reason: d.to_string(),
                },
                None,
            ))
        }
        None => {}
    }
    let samples = &r.window_samples;
    let mid = t0 + 0.5 * cfg.window;
    let dist = |e: &[f64; 3]| (0..3).map(|i| (e[i] - e_star[i]).abs()).fold(0.0, f64::max);
    let (mut d1, mut d2) = (0.0f64, 0.0f64);
    for (t, e) in samples {
        if *t < mid {
            d1 = d1.max(dist(e));
        } else {
            d2 = d2.max(dist(e));
        }
    }
    if d2 <= SETTLED {
        return Ok(out(Behaviour::Settles { distance: d2 }, None));
    }
    let rate = (d2 / d1).ln() / (0.5 * cfg.window);
    let (min, max) = extremes(samples.iter().filter(|p| p.0 >= mid).map(|p| &p.1));
    let steady = rate.abs() <= 1e-3 * predicted_rate.abs() + 1e-6;
    if steady && d2 > 1e-6 {
        if let Some(period) = period(samples, mid, &min, &max) {
            let (min, max) = extremes(samples.iter().map(|p| &p.1));
            return Ok(out(Behaviour::LimitCycle { period, min, max }, Some(rate)));
        }
    }
    let behaviour = if rate < 0.0 {
        Behaviour::Approaches { distance: d2 }
    } else {
        Behaviour::Departs { distance: d2 }
    };
    Ok(out(behaviour, Some(rate)))
}

fn extremes<'a>(es: impl Iterator<Item = &'a [f64; 3]>) -> ([f64; 3], [f64; 3]) {
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for e in es {
        for i in 0..3 {
            min[i] = min[i].min(e[i]);
            max[i] = max[i].max(e[i]);
        }
    }
    (min, max)
}

/// Mean spacing of the upward crossings of the mid level by the component with the largest
/// swing over the samples from `from` on; `None` with fewer than three crossings.
fn period(samples: &[(f64, [f64; 3])], from: f64, min: &[f64; 3], max: &[f64; 3]) -> Option<f64> {
    let c = (0..3).max_by(|&a, &b| (max[a] - min[a]).total_cmp(&(max[b] - min[b])))?;
    let level = 0.5 * (min[c] + max[c]);
    let mut first = None;
    let mut last = 0.0;
    let mut count = 0usize;
    let late = samples.iter().filter(|p| p.0 >= from);
    for (a, b) in late.clone().zip(late.skip(1)) {
        let (ya, yb) = (a.1[c] - level, b.1[c] - level);
        if ya < 0.0 && yb >= 0.0 {
            let t = a.0 + (b.0 - a.0) * (-ya) / (yb - ya);
            first.get_or_insert(t);
            last = t;
            count += 1;
        }
    }
    (count >= 3).then(|| (last - first.expect("counted")) / (count - 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::equilibrium::straight_line;
    use crate::sim::scenario::{PaperRow, Scenario};

    fn run(v: f64, s: f64) -> SimulatedBehaviour {
        let q = straight_line(&Gains::PAPER, v, s).unwrap();
        simulate_near(&Gains::PAPER, &q, &BehaviourConfig::default()).unwrap()
    }

    #[test]
    fn stable_points_settle_where_the_paper_settles() {
        for (v, s) in [(0.6, 0.1), (0.3, 0.5)] {
            let b = run(v, s);
            assert!(matches!(b.behaviour, Behaviour::Settles { .. }), "{b:?}");
        }
    }

    #[test]
    fn sigma_half_oscillates_on_table_2_row_iii_and_sigma_one_spins_away() {
        let b = run(0.6, 0.5);
        let Behaviour::LimitCycle { period, min, max } = b.behaviour else {
            panic!("{b:?}")
        };
        let PaperRow::Envelope {
            min: pmin,
            max: pmax,
        } = Scenario::III.paper_table2()
        else {
            unreachable!()
        };
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(min[0], pmin[0]) <= 0.02,
            "e1 min {} vs {}",
            min[0],
            pmin[0]
        );
        assert!(
            rel(max[0], pmax[0]) <= 0.02,
            "e1 max {} vs {}",
            max[0],
            pmax[0]
        );
        // the cycle is born at the Hopf point with period 2π/ω ≈ 2.3 s and grows from there
        assert!(period > 1.0 && period < 20.0, "period {period}");
        assert!(b.predicted_rate > 0.0 && b.growth_rate.unwrap().abs() < 1e-3);
        let b = run(0.6, 1.0);
        assert!(matches!(b.behaviour, Behaviour::SpinsAway { .. }), "{b:?}");
    }

    #[test]
    fn bad_settings_are_refused() {
        let q = straight_line(&Gains::PAPER, 0.6, 0.1).unwrap();
        let cfg = BehaviourConfig {
            window: 900.0,
            ..BehaviourConfig::default()
        };
        assert_eq!(
            simulate_near(&Gains::PAPER, &q, &cfg)
                .unwrap_err()
                .to_string(),
            "window = 900 violates the rule window < t_end"
        );
    }
}
