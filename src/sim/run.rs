//! Running one simulation on the [segment driver](super::driver): sampling, window
//! statistics, divergence detection.

use std::f64::consts::PI;
use std::fmt;
use std::ops::ControlFlow;

use serde::{Serialize, Serializer};

use super::driver::{segment_count, DriveEnd, Driver, Observation, Observer, Segmenting};
use super::robot::{posture_error, RobotSystem, Signals};
use super::scenario::SimConfig;
use super::{check_rule, SimError};
use crate::ode::{OdeError, Stats};

/// What to record besides the final state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Step of the output grid `0, Δ, 2Δ, …, t_end` (always ending at `t_end`) whose samples
    /// are kept in [`SimResult::samples`]; `None`: keep none.
    pub output_step: Option<f64>,
    /// Step of the dense grid over the steady-state window (window ends included) on which
    /// the window statistics are taken.
    pub window_step: f64,
    /// Keep the dense window samples `(t, e)` in [`SimResult::window_samples`].
    pub keep_window_samples: bool,
    /// Divergence rule: `|e3|` beyond this (rad) anywhere sampled.
    pub max_abs_e3: f64,
    /// Divergence rule: `‖e‖` beyond this anywhere sampled.
    pub max_norm: f64,
    /// End the run at the first broken divergence rule instead of integrating on to `t_end`:
    /// for callers that need only whether, when and how the robot diverged
    /// ([`SimResult::diverged`] is the same either way). [`SimResult::t_reached`] and the final
    /// state are then those of the start of the segment in which it stopped, the statistics
    /// the work done.
    pub stop_at_divergence: bool,
}

/// Interval (s) of the coarse monitoring grid always checked for divergence.
pub const MONITOR_STEP: f64 = 0.5;

impl Default for Sampling {
    /// No output samples; window sampled every 1 ms; diverged when `|e3| > 4π` or `‖e‖ > 1e3`;
    /// the run goes on to `t_end` after a divergence.
    fn default() -> Self {
        Sampling {
            output_step: None,
            window_step: 1e-3,
            keep_window_samples: false,
            max_abs_e3: 4.0 * PI,
            max_norm: 1e3,
            stop_at_divergence: false,
        }
    }
}

/// Statistics of the error over the steady-state window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowStats {
    /// Window start.
    pub t0: f64,
    /// Window end.
    pub t1: f64,
    /// Componentwise minimum of `e` over the window samples.
    pub min: [f64; 3],
    /// Componentwise maximum.
    pub max: [f64; 3],
    /// Maximum of `‖e‖₂`.
    pub max_norm: f64,
    /// Number of samples taken.
    pub count: usize,
}

/// One sample on the output grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time.
    pub t: f64,
    /// State `(x_ref, y_ref, θ_ref, x, y, θ)`.
    pub y: [f64; 6],
    /// Error, inputs, slip and control at that time.
    pub signals: Signals,
}

/// The outcome of a simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct SimResult {
    /// The time reached: `t_end`, or earlier if the state became non-finite.
    pub t_reached: f64,
    /// State at `t_reached`.
    pub final_state: [f64; 6],
    /// Error (5) at `t_reached`.
    pub final_error: [f64; 3],
    /// Window statistics; `None` if the run stopped before the window.
    pub window: Option<WindowStats>,
    /// Samples on the output grid (empty unless [`Sampling::output_step`] is set).
    pub samples: Vec<Sample>,
    /// Dense window samples `(t, e)` (empty unless [`Sampling::keep_window_samples`]).
    pub window_samples: Vec<(f64, [f64; 3])>,
    /// Integrator work summed over all segments.
    pub stats: Stats,
    /// Number of integration segments (breakpoints + 1).
    pub segments: usize,
    /// Largest `|e3|` seen on any sample.
    pub max_abs_e3: f64,
    /// `Some(reason)` if the robot diverged (the rule broken and when), else `None`.
    pub diverged: Option<Divergence>,
}

/// Why a simulation counts as diverged. `Display` gives the sentence of the reports;
/// serialized as that sentence.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Divergence {
    /// The heading error left `|e3| ≤ limit` ([`Sampling::max_abs_e3`]).
    HeadingError {
        /// The sampled `e3` (rad).
        e3: f64,
        /// When.
        t: f64,
        /// The limit (rad).
        limit: f64,
    },
    /// `‖e‖` exceeded the limit ([`Sampling::max_norm`]) or became NaN.
    ErrorNorm {
        /// The sampled `‖e‖`.
        norm: f64,
        /// When.
        t: f64,
        /// The limit.
        limit: f64,
    },
    /// The integration could not continue: the state became non-finite or the step size
    /// underflowed. The run ends at the start of that segment.
    IntegrationStopped(OdeError),
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Divergence::HeadingError { e3, t, limit } => write!(
                f,
                "heading error e3 = {e3:.3} rad at t = {t:.3} s exceeds {limit:.3} rad (|e3| <= 4 pi rule)"
            ),
            Divergence::ErrorNorm { norm, t, limit } => {
                write!(f, "|e| = {norm:.3e} at t = {t:.3} s exceeds {limit:.3e}")
            }
            Divergence::IntegrationStopped(e) => write!(f, "integration stopped: {e}"),
        }
    }
}

impl Serialize for Divergence {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

const OUT: u8 = 1;
const WIN: u8 = 2;
const MON: u8 = 4;

/// `0, step, 2 step, …` up to `t1`, always ending exactly at `t1` (points computed as
/// `t0 + k·step`, not accumulated).
fn uniform(t0: f64, t1: f64, step: f64) -> impl Iterator<Item = f64> {
    let n = ((t1 - t0) / step * (1.0 + 1e-12)).floor() as u64;
    let last_on_grid = (t0 + n as f64 * step - t1).abs() <= 1e-9 * step;
    (0..=n)
        .map(move |k| {
            if k == n && last_on_grid {
                t1
            } else {
                t0 + k as f64 * step
            }
        })
        .chain((!last_on_grid).then_some(t1))
}

/// Merges sorted time lists with flags into one sorted list, OR-ing flags of equal times.
fn merge_grids(lists: Vec<(Vec<f64>, u8)>) -> (Vec<f64>, Vec<u8>) {
    let total: usize = lists.iter().map(|l| l.0.len()).sum();
    let mut times = Vec::with_capacity(total);
    let mut flags = Vec::with_capacity(total);
    let mut idx = vec![0usize; lists.len()];
    loop {
        let mut best: Option<f64> = None;
        for (l, &i) in lists.iter().zip(&idx) {
            if let Some(&t) = l.0.get(i) {
                best = Some(best.map_or(t, |b: f64| b.min(t)));
            }
        }
        let Some(t) = best else { break };
        let mut f = 0u8;
        for (l, i) in lists.iter().zip(idx.iter_mut()) {
            if l.0.get(*i) == Some(&t) {
                f |= l.1;
                *i += 1;
            }
        }
        times.push(t);
        flags.push(f);
    }
    (times, flags)
}

/// Runs the simulation of `cfg`: validates it, integrates the six ODEs from 0 to `t_end`
/// segment by segment between the union of the reference's and the slip's breakpoints (the
/// [segment driver](super::driver): each segment a fresh integrator start, so no step crosses
/// a discontinuity of the inputs), and samples as `sampling` asks. The run continues to
/// `t_end` even after a divergence rule is broken, unless [`Sampling::stop_at_divergence`] is
/// set (then it stops there), or the state becomes non-finite or the step size underflows (then
/// it stops and reports why in [`SimResult::diverged`]).
/// Deterministic: same input, same output bits.
pub fn simulate(cfg: &SimConfig, sampling: &Sampling) -> Result<SimResult, SimError> {
    cfg.validate()?;
    if let Some(dt) = sampling.output_step {
        check_rule("output step", dt, dt > 0.0, "output step > 0")?;
    }
    check_rule(
        "window step",
        sampling.window_step,
        sampling.window_step > 0.0,
        "window step > 0",
    )?;
    let t_end = cfg.t_end;
    let (w0, w1) = cfg.resolved_window();

    let mut lists = vec![
        (
            uniform(w0, w1, sampling.window_step).collect::<Vec<_>>(),
            WIN,
        ),
        (uniform(0.0, t_end, MONITOR_STEP).collect(), MON),
    ];
    if let Some(dt) = sampling.output_step {
        lists.push((uniform(0.0, t_end, dt).collect(), OUT));
    }
    let (times, flags) = merge_grids(lists);

    let mut driver = Driver::new(cfg.options)?;
    let mut sys = RobotSystem::new(cfg.gains, &cfg.reference, &cfg.slip);
    let mut y = [
        cfg.q0_ref[0],
        cfg.q0_ref[1],
        cfg.q0_ref[2],
        cfg.q0_pos[0],
        cfg.q0_pos[1],
        cfg.q0_pos[2],
    ];

    let mut acc = Accumulator {
        sampling,
        flags: &flags,
        win: WindowStats {
            t0: w0,
            t1: w1,
            min: [f64::INFINITY; 3],
            max: [f64::NEG_INFINITY; 3],
            max_norm: 0.0,
            count: 0,
        },
        samples: Vec::new(),
        window_samples: Vec::new(),
        max_abs_e3: 0.0,
        diverged: None,
    };
    if let Some(dt) = sampling.output_step {
        acc.samples.reserve((t_end / dt) as usize + 2);
    }
    if sampling.keep_window_samples {
        acc.window_samples
            .reserve(((w1 - w0) / sampling.window_step) as usize + 2);
    }

    let segmenting = Segmenting::default();
    let out = driver.run(
        &mut sys,
        &cfg.reference,
        &cfg.slip,
        0.0,
        t_end,
        &mut y,
        &segmenting,
        Observation::Grid(&times),
        &mut acc,
    );
    let segments = match out.end {
        DriveEnd::Completed | DriveEnd::Stopped => out.segments,
        DriveEnd::Failed(e @ (OdeError::NonFinite { .. } | OdeError::StepSizeUnderflow { .. })) => {
            acc.diverged = Some(Divergence::IntegrationStopped(e));
            segment_count(&cfg.reference, &cfg.slip, 0.0, t_end, &segmenting)
        }
        DriveEnd::Failed(e) => return Err(SimError::Ode(e)),
    };
    let final_error = posture_error(&[y[0], y[1], y[2]], &[y[3], y[4], y[5]]);
    Ok(SimResult {
        t_reached: out.t_reached,
        final_state: y,
        final_error,
        window: (acc.win.count > 0).then_some(acc.win),
        samples: acc.samples,
        window_samples: acc.window_samples,
        stats: out.stats,
        segments,
        max_abs_e3: acc.max_abs_e3,
        diverged: acc.diverged,
    })
}

struct Accumulator<'s> {
    sampling: &'s Sampling,
    /// Per grid time, which lists it belongs to.
    flags: &'s [u8],
    win: WindowStats,
    samples: Vec<Sample>,
    window_samples: Vec<(f64, [f64; 3])>,
    max_abs_e3: f64,
    diverged: Option<Divergence>,
}

impl Observer for Accumulator<'_> {
    fn observe(
        &mut self,
        sys: &RobotSystem<'_>,
        t: f64,
        y: &[f64; 6],
        index: Option<usize>,
    ) -> ControlFlow<()> {
        let flags = index
            .and_then(|i| self.flags.get(i))
            .copied()
            .unwrap_or(MON);
        self.record(sys, t, y, flags);
        if self.sampling.stop_at_divergence && self.diverged.is_some() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

impl Accumulator<'_> {
    fn record(&mut self, sys: &RobotSystem<'_>, t: f64, y: &[f64; 6], flags: u8) {
        let e = posture_error(&[y[0], y[1], y[2]], &[y[3], y[4], y[5]]);
        let norm = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
        self.max_abs_e3 = self.max_abs_e3.max(e[2].abs());
        if self.diverged.is_none() {
            if e[2].abs() > self.sampling.max_abs_e3 {
                self.diverged = Some(Divergence::HeadingError {
                    e3: e[2],
                    t,
                    limit: self.sampling.max_abs_e3,
                });
            } else if norm.is_nan() || norm > self.sampling.max_norm {
                self.diverged = Some(Divergence::ErrorNorm {
                    norm,
                    t,
                    limit: self.sampling.max_norm,
                });
            }
        }
        if flags & WIN != 0 {
            let w = &mut self.win;
            for (i, &ei) in e.iter().enumerate() {
                w.min[i] = w.min[i].min(ei);
                w.max[i] = w.max[i].max(ei);
            }
            w.max_norm = w.max_norm.max(norm);
            w.count += 1;
            if self.sampling.keep_window_samples {
                self.window_samples.push((t, e));
            }
        }
        if flags & OUT != 0 {
            self.samples.push(Sample {
                t,
                y: *y,
                signals: sys.signals(t, y),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::reference::ReferenceProfile;
    use crate::sim::scenario::Scenario;
    use crate::sim::slip::SlipProfile;

    #[test]
    fn uniform_grid_ends_at_t1() {
        let g: Vec<f64> = uniform(0.0, 1.0, 0.25).collect();
        assert_eq!(g, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        let g: Vec<f64> = uniform(0.0, 1.0, 0.3).collect();
        assert_eq!(g.len(), 5);
        assert_eq!(*g.last().unwrap(), 1.0);
        let g: Vec<f64> = uniform(770.0, 800.0, 1e-3).collect();
        assert_eq!(g.len(), 30_001);
        assert_eq!((g[0], g[30_000]), (770.0, 800.0));
    }

    #[test]
    fn merging_grids_ors_the_flags_of_equal_times() {
        let (t, f) = merge_grids(vec![(vec![0.0, 1.0, 2.0], 1), (vec![1.0, 1.5], 2)]);
        assert_eq!(t, vec![0.0, 1.0, 1.5, 2.0]);
        assert_eq!(f, vec![1, 3, 2, 1]);
    }

    #[test]
    fn no_slip_constant_reference_converges_and_samples_grid() {
        let mut cfg = Scenario::V.config();
        cfg.slip = SlipProfile::Constant(0.0);
        cfg.t_end = 60.0;
        cfg.window = None;
        let s = Sampling {
            output_step: Some(0.5),
            keep_window_samples: true,
            window_step: 0.01,
            ..Sampling::default()
        };
        let r = simulate(&cfg, &s).unwrap();
        assert_eq!(r.samples.len(), 121);
        assert_eq!(r.samples[0].t, 0.0);
        assert_eq!(r.samples[120].t, 60.0);
        assert_eq!(r.window_samples.len(), 3001);
        assert_eq!(r.segments, 1);
        assert!(r.diverged.is_none());
        // The reference moves straight along x at 0.3 m/s.
        assert!((r.final_state[0] - 18.0).abs() < 1e-9 && r.final_state[1].abs() < 1e-12);
        // Sample at t = 0 is the initial state; the final sample equals the final state.
        assert_eq!(r.samples[0].y[3..], [0.5, -0.75, -PI / 6.0]);
        assert_eq!(r.samples[120].y, r.final_state);
        let w = r.window.unwrap();
        assert_eq!((w.t0, w.t1, w.count), (30.0, 60.0, 3001));
        assert!(
            w.max_norm < 1e-2,
            "no slip: the error decays, max |e| = {}",
            w.max_norm
        );
    }

    #[test]
    fn segments_follow_the_breakpoints() {
        let mut cfg = Scenario::II.config();
        cfg.t_end = 60.0;
        cfg.window = None;
        let r = simulate(&cfg, &Sampling::default()).unwrap();
        assert_eq!(r.segments, 9);
        cfg.slip = SlipProfile::RandomPiecewise {
            seed: 7,
            amplitude: 0.1,
            dwell: 4.0,
        };
        let r = simulate(&cfg, &Sampling::default()).unwrap();
        // Breakpoints 4, 8, …, 56 (14) and (18)'s eight; shared: 20, 40.
        assert_eq!(r.segments, 14 + 8 - 2 + 1);
    }

    #[test]
    fn splitting_a_constant_profile_does_not_change_the_result() {
        // The same constant reference as a two-knot-per-10 s table: same solution to ~1e-10.
        let mut cfg = Scenario::V.config();
        cfg.t_end = 100.0;
        cfg.window = None;
        let a = simulate(&cfg, &Sampling::default()).unwrap();
        let tab = super::super::TableProfile::new(
            (0..=10).map(|k| k as f64 * 10.0).collect(),
            vec![0.3; 11],
            vec![0.0; 11],
        )
        .unwrap();
        cfg.reference = ReferenceProfile::Table(tab);
        let b = simulate(&cfg, &Sampling::default()).unwrap();
        assert_eq!(b.segments, 10);
        for i in 0..3 {
            assert!((a.final_error[i] - b.final_error[i]).abs() < 1e-10);
        }
    }

    #[test]
    fn divergence_reads_and_serializes_as_its_sentence() {
        let d = Divergence::HeadingError {
            e3: 12.5721,
            t: 9.25,
            limit: 4.0 * PI,
        };
        let text =
            "heading error e3 = 12.572 rad at t = 9.250 s exceeds 12.566 rad (|e3| <= 4 pi rule)";
        assert_eq!(d.to_string(), text);
        assert_eq!(
            serde_json::to_string(&Some(d)).unwrap(),
            format!("\"{text}\"")
        );
        let n = Divergence::ErrorNorm {
            norm: 1234.5,
            t: 2.0,
            limit: 1e3,
        };
        assert_eq!(
            n.to_string(),
            "|e| = 1.234e3 at t = 2.000 s exceeds 1.000e3"
        );
        let i = Divergence::IntegrationStopped(OdeError::NonFinite { t: 1.5 });
        assert_eq!(
            i.to_string(),
            "integration stopped: state or derivative is not finite at t = 1.5"
        );
        assert_eq!(serde_json::to_string(&None::<Divergence>).unwrap(), "null");
    }

    #[test]
    fn stopping_at_divergence_reports_the_same_divergence_with_less_work() {
        // IV spins away at t ≈ 9.3 s; integrated on, the heading error keeps growing.
        let mut cfg = Scenario::IV.config();
        cfg.t_end = 60.0;
        cfg.window = None;
        let on = simulate(&cfg, &Sampling::default()).unwrap();
        let stop = Sampling {
            stop_at_divergence: true,
            ..Sampling::default()
        };
        let off = simulate(&cfg, &stop).unwrap();
        assert!(
            matches!(on.diverged, Some(Divergence::HeadingError { .. })),
            "{:?}",
            on.diverged
        );
        assert_eq!(off.diverged, on.diverged);
        assert_eq!(on.t_reached, 60.0);
        let Some(Divergence::HeadingError { t, .. }) = off.diverged else {
            unreachable!()
        };
        assert!(off.t_reached <= t && t < 60.0, "{} {t}", off.t_reached);
        assert!(
            off.stats.steps < on.stats.steps,
            "{} vs {}",
            off.stats.steps,
            on.stats.steps
        );
        // a run that does not diverge is not affected
        let ii = Scenario::II.config();
        assert_eq!(
            simulate(&ii, &stop).unwrap(),
            simulate(&ii, &Sampling::default()).unwrap()
        );
    }

    #[test]
    fn bad_sampling_is_rejected() {
        let cfg = Scenario::II.config();
        let s = Sampling {
            output_step: Some(0.0),
            ..Sampling::default()
        };
        assert_eq!(
            simulate(&cfg, &s).unwrap_err().to_string(),
            "output step = 0 violates the rule output step > 0"
        );
    }

    #[test]
    fn same_input_gives_the_same_result_bits() {
        let mut cfg = Scenario::III.config();
        cfg.t_end = 100.0;
        cfg.window = None;
        let s = Sampling {
            output_step: Some(1.0),
            ..Sampling::default()
        };
        assert_eq!(simulate(&cfg, &s).unwrap(), simulate(&cfg, &s).unwrap());
    }
}
