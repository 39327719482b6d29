//! The trials of a run (deterministic in the configuration) and running one of them on the
//! simulator's segment driver.

use std::f64::consts::PI;

use nalgebra::Vector3;

use super::adversaries::{resonance, Adversary, ReferencePlan, Target, FREQ_HI, FREQ_LO};
use super::checks::{Checker, Excursion, Prepared, StopReason};
use super::{FalsifyConfig, FalsifyError};
use crate::certificate::{Basin, Guarantee};
use crate::model::{Gains, ParamBox};
use crate::ode::Stats;
use crate::sim::slip::{splitmix64, splitmix_unit};
use crate::sim::{
    posture_error, postures_for_error, DriveEnd, Driver, Observation, RobotSystem, Segmenting,
};

/// Longest integration segment (s) between re-centrings of the postures.
const MAX_SEGMENT: f64 = 5.0;

/// How a trial's initial error was drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// `e0 = 0`.
    Zero,
    /// On the boundary of the sampled basin (scaled by `1 − 1e−9` to stay inside).
    Boundary,
    /// Uniform inside the sampled basin.
    Interior,
}

/// One trajectory to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trial {
    /// Index in the run.
    pub index: usize,
    /// The slip.
    pub adversary: Adversary,
    /// The reference inputs.
    pub reference: ReferencePlan,
    /// The initial error `e(0)`.
    pub e0: [f64; 3],
    /// How `e0` was drawn.
    pub start: Start,
}

/// The outcome of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    /// The trial.
    pub trial: Trial,
    /// Largest `‖e‖` over the late window (0 if the window was not reached).
    pub late_max_norm: f64,
    /// When it occurred.
    pub late_max_norm_t: f64,
    /// Largest `|e_i|` over the late window.
    pub late_max_abs: [f64; 3],
    /// Largest `V = eᵀPe` over the late window.
    pub late_max_v: f64,
    /// Number of late-window samples.
    pub late_samples: usize,
    /// Largest `‖e‖` over the whole run.
    pub max_norm: f64,
    /// Per claim the sample exceeding its bound by the largest ratio (only claims broken
    /// beyond the tolerance), in the order attraction, norm, e1, e2, e3.
    pub excursions: Vec<Excursion>,
    /// `Some(reason)` when the run stopped before `t_end` (diverged: `‖e‖ > 1e3` or
    /// non-finite, or the integrator gave up).
    pub stopped: Option<StopReason>,
    /// Time reached.
    pub t_reached: f64,
    /// The error at `t_reached`.
    pub final_error: [f64; 3],
    /// Integrator work.
    pub stats: Stats,
    /// Integration segments (fresh integrator calls).
    pub segments: usize,
}

/// `u ∈ [0, 1)` from the top 53 bits of `splitmix64(seed, k)`.
pub(super) fn unit(seed: u64, k: u64) -> f64 {
    splitmix_unit(seed, k)
}

/// A standard normal from two uniforms (Box–Muller).
fn normal(seed: u64, k: u64) -> f64 {
    let u1 = 1.0 - unit(seed, 2 * k); // (0, 1]
    let u2 = unit(seed, 2 * k + 1);
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

/// Builds the trial list of a run (deterministic in `cfg`). Trial `i` uses adversary kind
/// `i mod 10` (worst case for the certificate's V, for the oscillator energy and for ‖e‖;
/// four bang-bang trials with frequencies spread over `[FREQ_LO, FREQ_HI]·ω_res` by a golden-ratio
/// sequence; two random piecewise; one constant `±M_σ`) and start `i mod 3` (zero, basin
/// boundary, interior).
pub fn trials(
    gains: &Gains,
    g: &Guarantee,
    cfg: &FalsifyConfig,
) -> Result<Vec<Trial>, FalsifyError> {
    cfg.validate()?;
    let prep = Prepared::new(g)?;
    make_trials(gains, &prep, cfg)
}

/// A point of a shell basin `{V ≤ γ_b} ∩ R` to draw initial errors around (rays start
/// there): `0` when it is in the basin, else the first of 1000 seeded uniform points of `R`
/// that is. `Err` when none is found (no trial could start in the basin).
fn shell_centre(
    prep: &Prepared,
    gamma_b: f64,
    region: &[f64; 3],
) -> Result<[f64; 3], FalsifyError> {
    let level = gamma_b * (1.0 - 1e-9);
    let inside =
        |e: &[f64; 3]| (0..3).all(|i| e[i].abs() <= region[i]) && prep.lyapunov.value(e) <= level;
    if inside(&[0.0; 3]) {
        return Ok([0.0; 3]);
    }
    for k in 0..1000u64 {
        let e = [0, 1, 2].map(|i| region[i] * (2.0 * unit(0xCE27_E000, 3 * k + i as u64) - 1.0));
        if inside(&e) {
            return Ok(e);
        }
    }
    Err(FalsifyError::Guarantee(
        "no point of the shell basin {V ≤ γ_b} ∩ R found (0 is not in it, nor any of 1000 sampled points of R)"
            .into(),
    ))
}

pub(super) fn make_trials(
    gains: &Gains,
    prep: &Prepared,
    cfg: &FalsifyConfig,
) -> Result<Vec<Trial>, FalsifyError> {
    let centre = match prep.basin {
        Basin::Shell { gamma_b, region } => shell_centre(prep, gamma_b, &region)?,
        _ => [0.0; 3],
    };
    let b = &prep.pbox;
    let corners = reference_points(b);
    let m = prep.m_sigma;
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let mut bang = 0usize;
    let mut constant = 0usize;
    let mut random = 0usize;
    let list = (0..cfg.trials)
        .map(|i| {
            let seed = splitmix64(cfg.seed ^ 0x5EED_FA15_1F1E_0000, i as u64);
            let reference = if cfg.vary_reference {
                ReferencePlan::RandomPiecewise {
                    seed: splitmix64(seed, 100),
                    dwell: 2.0 + 8.0 * unit(seed, 101),
                }
            } else {
                let (v_ref, omega_ref) = corners[(i / 10) % corners.len()];
                ReferencePlan::Constant { v_ref, omega_ref }
            };
            let (v0, w0) = match reference {
                ReferencePlan::Constant { v_ref, omega_ref } => (v_ref, omega_ref),
                ReferencePlan::RandomPiecewise { .. } => (0.5 * (b.mu() + b.m_v()), 0.0),
            };
            let w_res = resonance(gains, v0, w0);
            let adversary = match i % 10 {
                0 => Adversary::WorstCase {
                    target: Target::CertificateV,
                },
                1 => Adversary::WorstCase {
                    target: Target::OscillatorEnergy,
                },
                2 => Adversary::WorstCase {
                    target: Target::Norm,
                },
                3..=6 => {
                    let u = (0.5 + bang as f64 * golden).fract();
                    bang += 1;
                    Adversary::BangBang {
                        freq: w_res * FREQ_LO * (FREQ_HI / FREQ_LO).powf(u),
                        phase: 2.0 * PI * unit(seed, 1),
                    }
                }
                7 | 8 => {
                    random += 1;
                    Adversary::RandomPiecewise {
                        seed: splitmix64(seed, 2),
                        dwell: PI / w_res * (0.5 + 1.5 * unit(seed, 3)),
                        extreme: random % 2 == 1,
                    }
                }
                _ => {
                    constant += 1;
                    Adversary::Constant {
                        sigma: if constant % 2 == 1 { m } else { -m },
                    }
                }
            };
            let start = match i % 3 {
                0 => Start::Zero,
                1 => Start::Boundary,
                _ => Start::Interior,
            };
            let e0 = initial_error(prep, cfg, start, seed, &centre);
            Trial {
                index: i,
                adversary,
                reference,
                e0,
                start,
            }
        })
        .collect();
    Ok(list)
}

/// The `(v_ref, ω_ref)` points of constant references: the rectangle's corners and centre
/// (duplicates removed, so a straight box with `μ = M_v`, `M_ω = 0` has one point).
fn reference_points(b: &ParamBox) -> Vec<(f64, f64)> {
    let mut pts = vec![
        (b.m_v(), 0.0),
        (b.mu(), -b.m_omega()),
        (b.m_v(), b.m_omega()),
        (b.mu(), b.m_omega()),
        (b.m_v(), -b.m_omega()),
        (0.5 * (b.mu() + b.m_v()), 0.0),
    ];
    let mut out: Vec<(f64, f64)> = Vec::new();
    for p in pts.drain(..) {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

/// A uniform direction on the unit sphere (seeded).
fn unit_direction(seed: u64) -> Vector3<f64> {
    let d = Vector3::new(normal(seed, 10), normal(seed, 11), normal(seed, 12));
    let n = d.norm();
    if n > 0.0 {
        d / n
    } else {
        Vector3::new(0.0, 0.0, 1.0)
    }
}

/// The fraction of the way to the basin's boundary: `1 − 1e−9` on it, uniform in volume
/// inside.
fn start_fraction(start: Start, seed: u64) -> f64 {
    match start {
        Start::Boundary => 1.0 - 1e-9,
        _ => unit(seed, 13).cbrt() * (1.0 - 1e-9),
    }
}

/// Draws `e0` inside the basin: for `Level(γ)` the set `{eᵀPe ≤ γ}`, for `Everywhere`
/// `{eᵀPe ≤ scale²}`, for `Ball(r)` the ball `‖e‖ < r`, for a shell basin
/// [`shell_initial_error`] around `centre`. Boundary points are scaled by `1 − 1e−9` so that
/// rounding keeps them inside.
fn initial_error(
    prep: &Prepared,
    cfg: &FalsifyConfig,
    start: Start,
    seed: u64,
    centre: &[f64; 3],
) -> [f64; 3] {
    let d = unit_direction(seed);
    let frac = start_fraction(start, seed);
    if let Basin::Shell { gamma_b, region } = prep.basin {
        return shell_initial_error(prep, gamma_b, &region, centre, &d, start, frac);
    }
    if start == Start::Zero {
        return [0.0; 3];
    }
    let e = match prep.basin {
        Basin::Ball(r) => d * (r * frac),
        Basin::Level(gamma) => prep.l_inv_t * d * (gamma.sqrt() * frac),
        Basin::Everywhere | Basin::Shell { .. } => prep.l_inv_t * d * (cfg.everywhere_scale * frac),
    };
    [e[0], e[1], e[2]]
}

/// `e0` in a shell basin `{V ≤ γ_b} ∩ R` (target level `γ_b (1 − 1e−9)`, so that rounding
/// keeps it inside): along the ray from `centre` (a point of the basin, [`shell_centre`]) in
/// direction `d`, the first crossing of the level (or of `∂R`, refined by bisection) for a
/// boundary start, a fraction `frac` of it for an interior one, `centre` itself for a zero
/// start.
fn shell_initial_error(
    prep: &Prepared,
    gamma_b: f64,
    region: &[f64; 3],
    centre: &[f64; 3],
    d: &Vector3<f64>,
    start: Start,
    frac: f64,
) -> [f64; 3] {
    let level = gamma_b * (1.0 - 1e-9);
    let v = |e: &[f64; 3]| prep.lyapunov.value(e);
    let inside = |e: &[f64; 3]| (0..3).all(|i| e[i].abs() <= region[i]) && v(e) <= level;
    if start == Start::Zero {
        return *centre;
    }
    let at = |s: f64| [0, 1, 2].map(|i| centre[i] + d[i] * s);
    // the ray leaves R at s_max
    let s_max = (0..3)
        .filter(|&i| d[i] != 0.0)
        .map(|i| {
            let wall = if d[i] > 0.0 { region[i] } else { -region[i] };
            (wall - centre[i]) / d[i]
        })
        .fold(f64::INFINITY, f64::min)
        * (1.0 - 1e-12);
    let steps = 400;
    let mut lo = 0.0;
    let mut hi = None;
    for k in 1..=steps {
        let s = s_max * k as f64 / steps as f64;
        if inside(&at(s)) {
            lo = s;
        } else {
            hi = Some(s);
            break;
        }
    }
    if let Some(mut hi) = hi {
        for _ in 0..50 {
            let m = 0.5 * (lo + hi);
            if inside(&at(m)) {
                lo = m;
            } else {
                hi = m;
            }
        }
    }
    let s = if start == Start::Boundary {
        lo
    } else {
        lo * frac
    };
    at(s)
}

/// Runs one trial (public for tests and benchmarks of single trajectories).
pub fn run_one(
    gains: &Gains,
    g: &Guarantee,
    cfg: &FalsifyConfig,
    trial: &Trial,
) -> Result<TrialResult, FalsifyError> {
    cfg.validate()?;
    let prep = Prepared::new(g)?;
    let mut driver = Driver::new(cfg.options)?;
    Ok(run_trial(&mut driver, gains, &prep, cfg, trial))
}

/// Runs `trial` on `driver` (whose integrator options are `cfg.options`): the trial's reference
/// and slip profiles, the initial postures realizing `e0`, segments of at most 5 s re-centred
/// at their starts, the claims checked on every step at spacing `≤ cfg.check_step`.
pub(super) fn run_trial(
    driver: &mut Driver,
    gains: &Gains,
    prep: &Prepared,
    cfg: &FalsifyConfig,
    trial: &Trial,
) -> TrialResult {
    let mut chk = Checker::new(prep, cfg, &trial.e0);
    let reference = trial.reference.profile(&prep.pbox);
    let slip = trial
        .adversary
        .slip_for(prep.m_sigma, &prep.lyapunov, &prep.p, gains, cfg.dt_hold);
    let (q_ref, q_pos) = postures_for_error(&trial.e0);
    let mut y = [q_ref[0], q_ref[1], q_ref[2], q_pos[0], q_pos[1], q_pos[2]];
    let mut stats = Stats::default();
    let mut segments = 0;
    let mut final_error = trial.e0;
    let mut t_reached = 0.0;
    if chk.check(0.0, &trial.e0) {
        let mut sys = RobotSystem::new(*gains, &reference, &slip);
        let out = driver.run(
            &mut sys,
            &reference,
            &slip,
            0.0,
            cfg.t_end,
            &mut y,
            &Segmenting {
                max_segment: MAX_SEGMENT,
                recentre: true,
            },
            Observation::Steps {
                max_spacing: cfg.check_step,
            },
            &mut chk,
        );
        stats = out.stats;
        segments = out.segments;
        if let DriveEnd::Failed(err) = out.end.clone() {
            chk.stop = Some(StopReason::Integration(err));
        }
        // `y` is the state at t_end or at the start of the segment where the run ended; in the
        // first segment that is e0 itself.
        if out.end == DriveEnd::Completed || out.t_reached > 0.0 {
            final_error = posture_error(&[y[0], y[1], y[2]], &[y[3], y[4], y[5]]);
        }
        t_reached = if chk.stop.is_some() {
            chk.last_t
        } else {
            out.t_reached
        };
    }
    TrialResult {
        trial: *trial,
        late_max_norm: chk.late_max_norm,
        late_max_norm_t: chk.late_max_norm_t,
        late_max_abs: chk.late_max_abs,
        late_max_v: chk.late_max_v,
        late_samples: chk.late_samples,
        max_norm: chk.max_norm,
        excursions: chk.worst.iter().flatten().copied().collect(),
        stopped: chk.stop,
        t_reached,
        final_error,
        stats,
        segments,
    }
}
