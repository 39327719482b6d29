//! The one segment driver: integrates the closed loop from `t0` to `t_end` segment by segment
//! between the profiles' breakpoints, reporting samples to an observer. [`simulate`] and the
//! falsifier (`analysis::falsify`) both run on it.
//!
//! Every segment is a fresh integrator call (no step crosses a breakpoint, where the inputs
//! may jump: docs/math.md §7). At the start of a segment the system fixes the values of the
//! piecewise-constant profiles, and a [`SlipProfile::Feedback`] slip reads the state there —
//! its zero-order hold ([`RobotSystem::begin_segment`]). The integrator workspace is owned by
//! the caller ([`Driver`]), so a loop of runs allocates nothing per run.
//!
//! [`simulate`]: super::simulate

use std::ops::ControlFlow;

use super::reference::ReferenceProfile;
use super::robot::{posture_error, postures_for_error, RobotSystem};
use super::slip::SlipProfile;
use crate::ode::{Dop853, OdeError, Options, Stats};

/// Where the driver cuts the run into segments, besides the profiles' breakpoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segmenting {
    /// Longest segment (s), `> 0` (`+∞`: only the breakpoints cut).
    pub max_segment: f64,
    /// At the start of every segment but the first, move both postures by the rigid motion
    /// that puts the reference at the origin heading along +x ([`postures_for_error`]). The
    /// error, and so the closed loop, is unchanged; positions stay of the size of the error
    /// instead of growing with the distance travelled. The reported states are then these
    /// re-centred ones.
    pub recentre: bool,
}

impl Default for Segmenting {
    /// Cut only at the breakpoints, never re-centre (absolute postures, as [`super::simulate`]
    /// reports them).
    fn default() -> Self {
        Segmenting {
            max_segment: f64::INFINITY,
            recentre: false,
        }
    }
}

/// Which samples the observer receives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Observation<'g> {
    /// The states at these times (ascending, inside `[t0, t_end]`), from the integrator's
    /// 7th-order dense output; a grid time on a segment boundary is reported once, by the
    /// segment it starts (or by the last segment for `t_end`). The observer gets the index.
    Grid(&'g [f64]),
    /// After every accepted step, the dense output at `n = ⌈h / max_spacing⌉` equally spaced
    /// points of the step (its end included, its start not): every part of the run is sampled
    /// at spacing at most `max_spacing`.
    Steps {
        /// Largest spacing (s), `> 0`.
        max_spacing: f64,
    },
}

/// Receives the samples of a run.
pub trait Observer {
    /// The state `y` at time `t`, with the system as configured for the current segment (to
    /// read [`RobotSystem::signals`]); `index` is the grid index for [`Observation::Grid`],
    /// `None` for [`Observation::Steps`]. Returning `ControlFlow::Break(())` stops the run
    /// at the end of the current integrator step.
    fn observe(
        &mut self,
        sys: &RobotSystem<'_>,
        t: f64,
        y: &[f64; 6],
        index: Option<usize>,
    ) -> ControlFlow<()>;
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum DriveEnd {
    /// `t_end` was reached.
    Completed,
    /// The observer stopped the run.
    Stopped,
    /// The integrator failed on a segment.
    Failed(OdeError),
}

/// The result of [`Driver::run`].
#[derive(Debug, Clone, PartialEq)]
pub struct DriveOutcome {
    /// `t_end` when completed; otherwise the start of the segment where the run ended.
    pub t_reached: f64,
    /// Integrator work summed over the segments.
    pub stats: Stats,
    /// Segments integrated (fresh integrator calls, the last one included when it failed
    /// or was stopped).
    pub segments: usize,
    /// How it ended.
    pub end: DriveEnd,
}

/// The segment driver with its integrator workspace (reuse one per thread across runs).
#[derive(Debug, Clone)]
pub struct Driver {
    solver: Dop853<6>,
}

/// Relative distance to `t_end` under which a segment end is moved onto `t_end` (so no
/// segment of near-zero length is left at the end of the run).
const SNAP: f64 = 1e-9;

impl Driver {
    /// A driver whose integrator uses `options` (checked by [`Options::validate`]).
    pub fn new(options: Options) -> Result<Self, OdeError> {
        Ok(Driver {
            solver: Dop853::new(options)?,
        })
    }

    /// The integrator options.
    pub fn options(&self) -> &Options {
        self.solver.options()
    }

    /// Integrates `y` (`(x_ref, y_ref, θ_ref, x, y, θ)` at `t0`) to `t_end`. The segment
    /// starting at `a` ends at `b = min(next breakpoint of the reference or the slip after a,
    /// a + max_segment)`, moved onto `t_end` when `b ≥ t_end − 1e−9·(t_end − t0)`.
    ///
    /// On return `y` holds the state at `t_end` ([`DriveEnd::Completed`]), or — when the
    /// observer stopped the run or the integrator failed — the state at the start of the
    /// segment where that happened (as it was before any re-centring), at
    /// [`DriveOutcome::t_reached`].
    #[allow(clippy::too_many_arguments)]
    pub fn run<O: Observer + ?Sized>(
        &mut self,
        sys: &mut RobotSystem<'_>,
        reference: &ReferenceProfile,
        slip: &SlipProfile,
        t0: f64,
        t_end: f64,
        y: &mut [f64; 6],
        segmenting: &Segmenting,
        observation: Observation<'_>,
        observer: &mut O,
    ) -> DriveOutcome {
        let mut stats = Stats::default();
        let mut segments = 0usize;
        let mut a = t0;
        let mut first = true;
        while a < t_end {
            let b = segment_end(reference, slip, a, t0, t_end, segmenting);
            let y_before = *y;
            let e = posture_error(&[y[0], y[1], y[2]], &[y[3], y[4], y[5]]);
            sys.begin_segment_with_error(a, b, y, &e);
            if segmenting.recentre && !first {
                let (q_ref, q_pos) = postures_for_error(&e);
                *y = [q_ref[0], q_ref[1], q_ref[2], q_pos[0], q_pos[1], q_pos[2]];
            }
            first = false;
            let mut stopped = false;
            // The observer reads a copy configured for this segment while the integrator
            // evaluates the system itself (a few words; keeps the right-hand side inlined).
            let shared = sys.clone();
            let shared = &shared;
            let result = match observation {
                Observation::Grid(grid) => {
                    let lo = grid.partition_point(|&g| g < a);
                    let hi = if b == t_end {
                        grid.len()
                    } else {
                        grid.partition_point(|&g| g < b)
                    };
                    let mut index = lo;
                    self.solver
                        .integrate_until(sys, a, b, y, &grid[lo..hi], |t, yt| {
                            let flow = observer.observe(shared, t, yt, Some(index));
                            index += 1;
                            stopped |= flow.is_break();
                            flow
                        })
                }
                Observation::Steps { max_spacing } => self.solver.integrate_with_steps(
                    sys,
                    a,
                    b,
                    y,
                    &[],
                    |_, _| {},
                    |step| {
                        let (sa, sb) = (step.t_start(), step.t_end());
                        let n = ((sb - sa) / max_spacing).ceil().max(1.0) as usize;
                        let mut yk = [0.0; 6];
                        for k in 1..=n {
                            let tk = if k == n {
                                sb
                            } else {
                                sa + (sb - sa) * k as f64 / n as f64
                            };
                            step.eval_into(tk, &mut yk);
                            if observer.observe(shared, tk, &yk, None).is_break() {
                                stopped = true;
                                return ControlFlow::Break(());
                            }
                        }
                        ControlFlow::Continue(())
                    },
                ),
            };
            segments += 1;
            match result {
                Ok(s) => {
                    stats += s;
                    if stopped {
                        *y = y_before;
                        return DriveOutcome {
                            t_reached: a,
                            stats,
                            segments,
                            end: DriveEnd::Stopped,
                        };
                    }
                }
                Err(e) => {
                    *y = y_before;
                    return DriveOutcome {
                        t_reached: a,
                        stats,
                        segments,
                        end: DriveEnd::Failed(e),
                    };
                }
            }
            a = b;
        }
        DriveOutcome {
            t_reached: t_end,
            stats,
            segments,
            end: DriveEnd::Completed,
        }
    }
}

/// The number of segments [`Driver::run`] cuts `[t0, t_end]` into (the same rule, without
/// integrating).
pub fn segment_count(
    reference: &ReferenceProfile,
    slip: &SlipProfile,
    t0: f64,
    t_end: f64,
    segmenting: &Segmenting,
) -> usize {
    let mut n = 0;
    let mut a = t0;
    while a < t_end {
        n += 1;
        a = segment_end(reference, slip, a, t0, t_end, segmenting);
    }
    n
}

/// The end of the segment starting at `a` (the rule of [`Driver::run`]).
fn segment_end(
    reference: &ReferenceProfile,
    slip: &SlipProfile,
    a: f64,
    t0: f64,
    t_end: f64,
    segmenting: &Segmenting,
) -> f64 {
    let next = reference.next_breakpoint(a).min(slip.next_breakpoint(a));
    let b = next.min(a + segmenting.max_segment);
    if b >= t_end || t_end - b <= SNAP * (t_end - t0) {
        t_end
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Gains;
    use crate::sim::slip::{FeedbackLaw, Quadratic, SlipState};

    /// Records every sample (time, error, slip on the segment).
    #[derive(Default)]
    struct Record {
        samples: Vec<(f64, [f64; 3], f64)>,
        stop_after: Option<f64>,
    }

    impl Observer for Record {
        fn observe(
            &mut self,
            sys: &RobotSystem<'_>,
            t: f64,
            y: &[f64; 6],
            _index: Option<usize>,
        ) -> ControlFlow<()> {
            let s = sys.signals(t, y);
            self.samples.push((t, s.e, s.sigma));
            match self.stop_after {
                Some(t_stop) if t >= t_stop => ControlFlow::Break(()),
                _ => ControlFlow::Continue(()),
            }
        }
    }

    fn start() -> [f64; 6] {
        [0.0, 0.0, 0.0, 0.1, -0.2, 0.3]
    }

    fn options() -> Options {
        Options {
            rtol: 1e-10,
            atol: 1e-10,
            ..Options::default()
        }
    }

    #[test]
    fn recentring_changes_the_postures_but_not_the_error() {
        let reference = ReferenceProfile::Constant { v: 0.6, omega: 0.2 };
        let slip = SlipProfile::BangBang {
            amplitude: 0.1,
            omega: 2.5,
            phase: 0.3,
        };
        let run = |recentre: bool| {
            let mut driver = Driver::new(options()).unwrap();
            let mut sys = RobotSystem::new(Gains::PAPER, &reference, &slip);
            let mut y = start();
            let seg = Segmenting {
                max_segment: 2.0,
                recentre,
            };
            let out = driver.run(
                &mut sys,
                &reference,
                &slip,
                0.0,
                20.0,
                &mut y,
                &seg,
                Observation::Grid(&[20.0]),
                &mut Record::default(),
            );
            assert_eq!(out.end, DriveEnd::Completed);
            assert_eq!(out.t_reached, 20.0);
            (y, out.segments)
        };
        let (absolute, n_abs) = run(false);
        let (centred, n_cen) = run(true);
        assert_eq!(n_abs, n_cen);
        // The reference travelled ~12 m, but the re-centred one starts its last segment at
        // the origin.
        assert!(absolute[0].hypot(absolute[1]) > 5.0);
        assert!(centred[0].hypot(centred[1]) < 2.0);
        let e = |y: &[f64; 6]| posture_error(&[y[0], y[1], y[2]], &[y[3], y[4], y[5]]);
        let (ea, ec) = (e(&absolute), e(&centred));
        for i in 0..3 {
            assert!(
                (ea[i] - ec[i]).abs() < 1e-8,
                "e{}: {} vs {}",
                i + 1,
                ea[i],
                ec[i]
            );
        }
    }

    #[test]
    fn segments_end_at_breakpoints_and_at_most_max_segment_apart() {
        let reference = ReferenceProfile::Paper18;
        let slip = SlipProfile::RandomSign {
            seed: 3,
            amplitude: 0.1,
            dwell: 7.0,
        };
        let seg = Segmenting {
            max_segment: 4.0,
            recentre: false,
        };
        // Breakpoints 5, 20, …, 50 and 7, 14, …, 56; plus 4-s cuts in the long gaps.
        let n = segment_count(&reference, &slip, 0.0, 60.0, &seg);
        let mut driver = Driver::new(options()).unwrap();
        let mut sys = RobotSystem::new(Gains::PAPER, &reference, &slip);
        let mut rec = Record::default();
        let out = driver.run(
            &mut sys,
            &reference,
            &slip,
            0.0,
            60.0,
            &mut start(),
            &seg,
            Observation::Steps { max_spacing: 0.05 },
            &mut rec,
        );
        assert_eq!(out.segments, n);
        let mut cuts = vec![0.0];
        let mut t = 0.0;
        while t < 60.0 {
            let next = reference.next_breakpoint(t).min(slip.next_breakpoint(t));
            t = next.min(t + 4.0).min(60.0);
            cuts.push(t);
        }
        assert_eq!(cuts.len() - 1, n);
        // Steps mode: samples at most 0.05 s apart, the last one at t_end.
        for w in rec.samples.windows(2) {
            assert!(w[1].0 > w[0].0 && w[1].0 - w[0].0 <= 0.05 + 1e-12);
        }
        assert_eq!(rec.samples.last().unwrap().0, 60.0);
        // The slip is constant on each piece of the random profile.
        for &(t, _, s) in &rec.samples {
            let piece = ((t - 1e-9) / 7.0).floor().max(0.0);
            let want = slip.piece_value(piece * 7.0 + 3.5, &SlipState::default());
            assert_eq!(Some(s), want, "t = {t}");
        }
    }

    #[test]
    fn a_stopped_run_returns_the_state_at_the_start_of_its_segment() {
        let reference = ReferenceProfile::Constant { v: 0.6, omega: 0.0 };
        let slip = SlipProfile::Constant(0.05);
        let seg = Segmenting {
            max_segment: 1.0,
            recentre: false,
        };
        let mut driver = Driver::new(options()).unwrap();
        let mut sys = RobotSystem::new(Gains::PAPER, &reference, &slip);
        let mut rec = Record {
            stop_after: Some(3.4),
            ..Record::default()
        };
        let mut y = start();
        let out = driver.run(
            &mut sys,
            &reference,
            &slip,
            0.0,
            10.0,
            &mut y,
            &seg,
            Observation::Steps { max_spacing: 0.1 },
            &mut rec,
        );
        assert_eq!(out.end, DriveEnd::Stopped);
        assert_eq!((out.t_reached, out.segments), (3.0, 4));
        // y is the state at t = 3: the reference has moved 1.8 m along x.
        assert!((y[0] - 1.8).abs() < 1e-12 && y[1] == 0.0);
        assert!(rec.samples.last().unwrap().0 >= 3.4);
    }

    #[test]
    fn a_feedback_slip_holds_the_value_chosen_at_each_hold_instant() {
        let reference = ReferenceProfile::Constant { v: 0.6, omega: 0.0 };
        let slip = SlipProfile::Feedback {
            hold: 0.25,
            law: FeedbackLaw::WorstCase {
                quadratic: Quadratic::Norm,
                bound: 0.1,
            },
        };
        let mut driver = Driver::new(options()).unwrap();
        let mut sys = RobotSystem::new(Gains::PAPER, &reference, &slip);
        let mut rec = Record::default();
        let grid: Vec<f64> = (0..=400).map(|k| 0.0125 * k as f64).collect();
        let out = driver.run(
            &mut sys,
            &reference,
            &slip,
            0.0,
            5.0,
            &mut start(),
            &Segmenting::default(),
            Observation::Grid(&grid),
            &mut rec,
        );
        assert_eq!(out.segments, 20);
        assert_eq!(rec.samples.len(), grid.len());
        let mut signs = 0;
        for hold in 0..20 {
            let on: Vec<&(f64, [f64; 3], f64)> = rec
                .samples
                .iter()
                .filter(|s| s.0 >= 0.25 * hold as f64 && s.0 < 0.25 * (hold + 1) as f64)
                .collect();
            // One value per hold interval, chosen from the error at its start: the worst case
            // for ‖e‖² (σ = +M where −e2·v_x ≥ 0).
            let (_, e, s) = *on[0];
            assert!(on.iter().all(|x| x.2 == s));
            let v_x = 0.6 + Gains::PAPER.k1() * e[0];
            assert_eq!(s, if -e[1] * v_x >= 0.0 { 0.1 } else { -0.1 });
            signs += (s > 0.0) as i32;
        }
        assert!(signs > 0 && signs < 20, "the feedback switches: {signs}");
    }
}
