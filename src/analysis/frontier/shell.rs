//! The nonlinear frontier: the largest `M_σ` for which a shell certificate
//! `V = z(e)ᵀPz(e)` is **proven on the true dynamics** (`docs/math.md §9`), found by the
//! homotopy in `M_σ` of [`continuation`] instead of bisection.
//!
//! Bisection would need a fresh search per probe, and a search that fails says nothing (no
//! proof that none exists), so the bracket it brackets is not a bracket. The continuation
//! walks up in `M_σ` from a proven start and every accepted step is proven by the rigorous
//! verifier ([`verify_shell`](crate::certificate::bnb::verify_shell)); what it returns is the
//! last proven `M_σ` and the first step it could not take ("none found beyond", never "none
//! exists").
//!
//! The walk ([`largest_m_sigma_shell`]):
//! 1. the seed: the E1 invariant ellipsoid of the box at `hi`, or at `hi/2`, `hi/4`, … (at
//!    most [`SEED_HALVINGS`] halvings) — the first that E1 certifies ([`e1_seed`]), proven by
//!    the verifier ([`prove`]);
//! 2. the quadratic class, continued from the seed towards `hi`;
//! 3. when the quadratic stalls below `hi`: its last proven `V` written in a richer basis
//!    ([`lift`], the same function of `e`, so it is proven again at once) and continued there
//!    ([`ShellFrontierConfig::lift_to`], the quartic by default); when it gets no further the
//!    quadratic is reported (the same `V` in the simpler basis);
//! 4. when the quartic stalls below `hi` in turn: its last proven `V` lifted into the sextic
//!    ([`ShellFrontierConfig::then_to`], by default; the sextic's `z` is the quartic's plus
//!    the ten cubic monomials) and continued with the sampler's drift options
//!    ([`drift_options`]: a wide band, outer guards with `V` growing outward, points around
//!    each counterexample, proofs held to `verify`'s cell cap). On the (18) box the quartic
//!    stalls near `M_σ = 0.0468` and the sextic takes it to 0.05 in two steps; each sextic
//!    SDP takes 30–200 s, so the class is the walk's last. Each stage reports which class
//!    proved what; when the sextic gets no further the quartic is reported;
//! 5. the last proven candidate is exported ([`export`]: bounds of `{V ≤ 1} ∩ R`, rounding,
//!    re-verification by the full `verify`), so the reported bounds are the ones `verify`
//!    checks.
//!
//! The pieces are public so that `certify --nonlinear` makes the same calls at its box's `M_σ`
//! without the export of a stalled candidate: [`walk`] (steps 1–4), [`stage`] (one class of
//! steps 2–4) and [`walk_options`] (the step floor below).
//!
//! The budget is [`ContinuationOptions::max_solves`] SDP solves for the whole walk (all
//! classes together; the classes before the last leave it [`then_reserve`] of them): deterministic, unlike a wall clock. The smallest step in `M_σ` is
//! capped by the seed: `min_step ≤ M_σ,seed / 4`: a box whose frontier is small gets a floor of its own scale.

use std::time::Instant;

use serde::Serialize;
use thiserror::Error;

use crate::certificate::format::{ShellClaims, MAX_VERIFY_CELLS};
use crate::certificate::shell::continuation::{
    continuation, e1_seed, lift, prove, ContinuationOptions, Proven, SearchError,
};
use crate::certificate::shell::{export, ShellExport};

use crate::certificate::basis::Basis;
use crate::certificate::Certificate;
use crate::model::{Gains, ParamBox};

/// Most halvings of `hi` tried for the E1 seed (`hi / 1024` at the smallest).
pub const SEED_HALVINGS: usize = 10;

/// Settings of [`largest_m_sigma_shell`].
#[derive(Debug, Clone)]
pub struct ShellFrontierConfig {
    /// Upper end of the walk: the target `M_σ` (finite, `> 0`).
    pub hi: f64,
    /// The richer basis the quadratic is lifted into when it stalls (`None`: quadratic only).
    /// Must contain `e` linearly ([`Basis::contains_e_linearly`]), not be the quadratic.
    pub lift_to: Option<Basis>,
    /// Options of the continuation and its verifier; `max_solves` is the budget of the whole
    /// walk.
    pub options: ContinuationOptions,
    /// [`ContinuationOptions::predictor`] of the richer classes (the lift and beyond; the
    /// quadratic class uses `options.predictor`). Default [`LIFT_PREDICTOR`].
    pub lift_predictor: f64,
    /// The class the lifted class is lifted into in turn when it stalls below `hi` (`None`:
    /// no further class); continued with [`drift_options`]. Only [`Basis::Sextic`] after
    /// [`Basis::Quartic`] (the sextic's `z` begins with the quartic's). Default: the sextic.
    pub then_to: Option<Basis>,
}

/// The predictor of the lifted class: the previous `V` dilated linearly in `M_σ`
/// (measured on the (18) box, continuing the committed quartic certificate at
/// `M_σ = 0.038`: without it every step beyond ≈ 0.0405 was infeasible or refuted; with it
/// the step to 0.043 was proven by its first SDP, and it went on to 0.044875). At a box both
/// reach, the dilated `V` ends looser (V's box: quartic `‖e‖ ≤ 1.884` against 1.560), so
/// `certify --nonlinear` continues its richer classes without it.
pub const LIFT_PREDICTOR: f64 = 1.0;

impl ShellFrontierConfig {
    /// `hi` with the default continuation options, lifting into the quartic basis.
    pub fn new(hi: f64) -> Self {
        ShellFrontierConfig {
            hi,
            lift_to: Some(Basis::Quartic),
            options: ContinuationOptions::default(),
            lift_predictor: LIFT_PREDICTOR,
            then_to: Some(Basis::Sextic),
        }
    }
}

/// SDP solves of the walk's budget kept for the last class ([`ShellFrontierConfig::then_to`]):
/// [`THEN_RESERVE`], at most a quarter of the budget. Measured on the (18) box: the quartic's
/// failing steps near its stall cost up to 36 solves each (three α, four trust regions, three
/// counterexample rounds); from scratch with the default 400 the quadratic took 162 and the
/// quartic the other 238 (to `M_σ = 0.04715`, before its step floor), and the sextic never
/// ran. Lifted from the quartic's stall, the sextic's steps to 0.05 took 2–3 solves.
pub fn then_reserve(max_solves: usize) -> usize {
    THEN_RESERVE.min(max_solves / 4)
}

/// Most SDP solves [`then_reserve`] keeps for the last class (the budget the sextic's drift
/// runs from the (18) box's 0.044875 quartic were given).
pub const THEN_RESERVE: usize = 40;

/// Step of the last class ([`ShellFrontierConfig::then_to`]) as a fraction of the `M_σ` it
/// starts from (0.002 at the (18) box's 0.0468), and its floor (half of it: one halving).
pub const THEN_STEP: f64 = 0.043;

/// The continuation options of the last class ([`ShellFrontierConfig::then_to`]) from
/// `options` (the walk's; their budget, verifier, predictor and progress are kept) and the
/// `M_σ` it starts from: the drift options the sextic was measured to need on the (18) box
/// (`examples/shell_probe.rs`, docs/math.md §9): a band β = 0.2, 2000 rays, trust region
/// 0.1, margin 0.5 % of α, α factors 1 and 0.7, six counterexample rounds with two shells of
/// points around each counterexample, outer guards at 1–1.6× the band's outer crossing with
/// `V` growing outward there too. Its steps are [`THEN_STEP`] of the start, its floor half
/// of that (a sextic SDP takes 30–200 s: no long series of ever smaller steps), and every
/// proof is held to `verify`'s cell cap ([`MAX_VERIFY_CELLS`]): a candidate whose proof
/// needs more cells than a certificate file may ask for is not accepted, so the class's last
/// proven candidate exports.
pub fn drift_options(options: &ContinuationOptions, from_m_sigma: f64) -> ContinuationOptions {
    let mut o = options.clone();
    o.rho = 0.1;
    o.alpha_factors = vec![1.0, 0.7];
    o.margin = 0.005;
    o.step = THEN_STEP * from_m_sigma;
    o.min_step = 0.5 * o.step;
    o.beta = 0.2;
    o.rays = 2000;
    o.cex_rounds = 6;
    o.cex_shells = 2;
    o.outer_guard_factors = vec![1.0, 1.1, 1.2, 1.35, 1.6];
    o.outer_monotone = true;
    o.bnb.max_cells = o.bnb.max_cells.min(MAX_VERIFY_CELLS);
    o
}

/// Bad input to [`largest_m_sigma_shell`] (outcomes are [`ShellFrontierStatus`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ShellFrontierError {
    /// A setting breaks its rule.
    #[error("{name} = {value} violates the rule {rule}")]
    Config {
        /// The setting.
        name: &'static str,
        /// Its value, as given.
        value: String,
        /// The rule.
        rule: &'static str,
    },
    /// The box with a trial `M_σ` is not a parameter box.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// The search refused its input (a bug or bad options).
    #[error(transparent)]
    Search(#[from] SearchError),
}

/// How the walk ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ShellFrontierStatus {
    /// `hi` itself is proven.
    Reached,
    /// The walk stopped below `hi` (step floor or budget): none found beyond the last proven
    /// `M_σ` — not a proof that none exists.
    Stalled,
    /// The SDP solver broke down during the walk; what was proven before stays proven.
    SolverFailure,
    /// E1 certifies no ellipsoid on the box down to `hi / 2^SEED_HALVINGS`: no start.
    NoSeed,
    /// The E1 seed was not proven by the shell verifier (budget): no start.
    SeedNotProven,
}

/// One class of the walk (quadratic, then the lifted class, then the last class).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageReport {
    /// The basis of this stage.
    pub basis: Basis,
    /// Where it started (a proven `M_σ`).
    pub from_m_sigma: f64,
    /// The largest `M_σ` it proved.
    pub reached_m_sigma: f64,
    /// The smallest `M_σ` above `reached_m_sigma` it tried and could not prove.
    pub failed_at: Option<f64>,
    /// Why it stopped, in words.
    pub reason: String,
    /// SDP solves (unknown, 0, when the solver broke down: the continuation returns no
    /// partial result).
    pub solves: usize,
    /// Attempted steps (each an SDP and, when solved, a proof).
    pub attempts: usize,
    /// The SDP solver broke down in this class (what it proved is lost with it).
    pub solver_failure: bool,
    /// Wall-clock seconds.
    pub time_s: f64,
}

/// The last proven candidate, as its exported certificate states it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShellFrontierBest {
    /// Its `M_σ`.
    pub m_sigma: f64,
    /// Its basis.
    pub basis: Basis,
    /// Decay rate `α`.
    pub alpha: f64,
    /// Basin level `γ_b`.
    pub gamma_b: f64,
    /// Half-widths of the proven region `R`.
    pub region: [f64; 3],
    /// Sound bound of `‖e‖` on `{V ≤ 1} ∩ R` (`None`: the export was inconclusive).
    pub radius: Option<f64>,
    /// Sound bounds of `|e_i|` on `{V ≤ 1} ∩ R`.
    pub component_bounds: Option<[f64; 3]>,
    /// Cells of the verifier's proof of this candidate.
    pub cells: u64,
    /// Certified margin of that proof (`≤ 0`).
    pub margin: f64,
    /// Why the export gave no certificate, if it did not.
    pub export_note: Option<String>,
}

/// What [`largest_m_sigma_shell`] found (serializable: `frontier --nonlinear --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShellFrontier {
    /// The target `M_σ`.
    pub hi: f64,
    /// How the walk ended.
    pub status: ShellFrontierStatus,
    /// The `M_σ` of the E1 seed.
    pub seed_m_sigma: Option<f64>,
    /// The last proven candidate.
    pub proven: Option<ShellFrontierBest>,
    /// The smallest `M_σ` above the last proven one that was tried and not proven.
    pub failed_at: Option<f64>,
    /// Why it stopped, in words.
    pub reason: String,
    /// The classes walked, in order.
    pub stages: Vec<StageReport>,
    /// SDP solves, all stages.
    pub solves: usize,
    /// Wall-clock seconds of the whole walk (export included).
    pub time_s: f64,
}

/// [`ShellFrontier`] with the proven candidate and its certificate.
#[derive(Debug, Clone)]
pub struct ShellFrontierRun {
    /// The report.
    pub report: ShellFrontier,
    /// The last proven candidate with the verifier's report.
    pub best: Option<Proven>,
    /// Its certificate ([`export`]ed and re-verified), when the export succeeded.
    pub certificate: Option<Box<Certificate>>,
}

/// The smallest attempted `M_σ` (of a trace's steps) above `reached`.
fn failed_beyond(attempted: impl IntoIterator<Item = f64>, reached: f64) -> Option<f64> {
    attempted
        .into_iter()
        .filter(|&m| m > reached)
        .fold(None, |a: Option<f64>, m| Some(a.map_or(m, |a| a.min(m))))
}

/// The E1 seed of `pbox` at `hi`, `hi/2`, … ([`SEED_HALVINGS`]); `None` when E1 certifies
/// none of them.
fn seed(
    gains: &Gains,
    pbox: &ParamBox,
    hi: f64,
) -> Result<Option<(f64, crate::certificate::basis::ShellCandidate)>, ShellFrontierError> {
    let mut m = hi;
    for _ in 0..=SEED_HALVINGS {
        let b = pbox.with_m_sigma(m)?;
        if let Some(c) = e1_seed(gains, &b)? {
            return Ok(Some((m, c)));
        }
        m *= 0.5;
    }
    Ok(None)
}

/// The export of the walk's last proven candidate into `report.proven` and a certificate.
fn finish(
    mut report: ShellFrontier,
    best: Option<Proven>,
    opts: &ContinuationOptions,
    t0: Instant,
) -> ShellFrontierRun {
    let mut certificate = None;
    if let Some(b) = &best {
        let (radius, components, note) = match export(&b.candidate, &opts.bnb) {
            Ok(ShellExport::Certified(c)) => {
                let s: Option<&ShellClaims> = c.shell_claims();
                let r = s.map(|s| (s.radius, s.component_bounds));
                certificate = Some(c);
                (r.map(|r| r.0), r.map(|r| r.1), None)
            }
            Ok(ShellExport::Refuted(x)) => (
                None,
                None,
                Some(format!(
                    "the export's proof found a counterexample at e = {:?} (a bug)",
                    x.e
                )),
            ),
            Ok(ShellExport::Inconclusive(why)) => (None, None, Some(why.to_string())),
            Err(e) => (None, None, Some(e.to_string())),
        };
        let c = &b.candidate;
        report.proven = Some(ShellFrontierBest {
            m_sigma: c.pbox.m_sigma(),
            basis: c.basis,
            alpha: c.alpha,
            gamma_b: c.gamma_b,
            region: b.report.region.unwrap_or([f64::NAN; 3]),
            radius,
            component_bounds: components,
            cells: b.report.cells,
            margin: b.report.margin,
            export_note: note,
        });
    }
    report.time_s = t0.elapsed().as_secs_f64();
    ShellFrontierRun {
        report,
        best,
        certificate,
    }
}

/// The walk of [`largest_m_sigma_shell`] without the export: `report.proven` is `None` and
/// `report.time_s` is the walk's; `best` is the last proven candidate. For callers that
/// export something else (`certify --nonlinear` exports only a candidate at its box's `M_σ`).
#[derive(Debug, Clone)]
pub struct ShellWalk {
    /// The report (without `proven`).
    pub report: ShellFrontier,
    /// The last proven candidate.
    pub best: Option<Proven>,
}

/// The continuation options of the walk from a seed at `seed_m_sigma`: the smallest step is
/// at most `seed_m_sigma / 4` (module page).
pub fn walk_options(options: &ContinuationOptions, seed_m_sigma: f64) -> ContinuationOptions {
    // the step floor relative to the seed: the (18) box's frontier lies two orders of
    // magnitude below the straight lines', where the absolute floor 0.001 is a large step
    // (smaller first steps, tried too, made the quadratic SDP fail numerically there)
    let mut o = options.clone();
    o.min_step = o.min_step.min(seed_m_sigma / 4.0);
    o
}

/// What one class of the walk gave ([`stage`]).
#[derive(Debug, Clone)]
pub struct StageOutcome {
    /// Its report.
    pub report: StageReport,
    /// The largest-`M_σ` candidate proven in the stage's basis (`None` when the lift was not
    /// proven or the solver broke down).
    pub best: Option<Proven>,
}

/// One class of the walk: `from` (proven) written in `basis` ([`lift`], skipped when it is
/// already in `basis`), proven again, and continued towards `hi` with `options` (whose
/// `max_solves` is this stage's budget). A solver breakdown is a stage with
/// `solver_failure`, not an `Err`.
pub fn stage(
    from: &Proven,
    basis: Basis,
    hi: f64,
    options: &ContinuationOptions,
) -> Result<StageOutcome, ShellFrontierError> {
    let ts = Instant::now();
    let from_m = from.candidate.pbox.m_sigma();
    let mut report = StageReport {
        basis,
        from_m_sigma: from_m,
        reached_m_sigma: from_m,
        failed_at: None,
        reason: String::new(),
        solves: 0,
        attempts: 0,
        solver_failure: false,
        time_s: 0.0,
    };
    let start = if from.candidate.basis == basis {
        from.clone()
    } else {
        let lifted = lift(&from.candidate, basis)?;
        match prove(&lifted, &options.bnb)? {
            Some(p) => p,
            None => {
                report.reason = format!(
                    "the {}'s V written in the {} basis was not proven (verifier budget)",
                    from.candidate.basis.name(),
                    basis.name()
                );
                report.time_s = ts.elapsed().as_secs_f64();
                return Ok(StageOutcome { report, best: None });
            }
        }
    };
    match continuation(&start, hi, options) {
        Ok(res) => {
            let reached = res.best.candidate.pbox.m_sigma();
            report.reached_m_sigma = reached;
            report.failed_at = failed_beyond(res.trace.iter().map(|r| r.m_sigma), reached);
            report.reason = res.reason;
            report.solves = res.solves;
            report.attempts = res.trace.len();
            report.time_s = ts.elapsed().as_secs_f64();
            Ok(StageOutcome {
                report,
                best: Some(res.best),
            })
        }
        Err(SearchError::Solver { status, alpha }) => {
            // what this class proved before the failure is lost with it (the continuation
            // returns no partial result)
            report.reason = format!(
                "the SDP solver failed ({status}) at α = {alpha} in the {} class",
                basis.name()
            );
            report.solver_failure = true;
            report.time_s = ts.elapsed().as_secs_f64();
            Ok(StageOutcome { report, best: None })
        }
        Err(e) => Err(e.into()),
    }
}

/// The largest `M_σ ≤ cfg.hi` with a shell certificate for `pbox` (its own `M_σ` replaced),
/// found by the walk of the module page. Every `M_σ` it reports as proven was proven by the
/// verifier; a stop below `hi` is "none found beyond", not "none exists". `Err` only for bad
/// settings ([`ShellFrontierError`]); a solver breakdown ends the walk with
/// [`ShellFrontierStatus::SolverFailure`], keeping what was proven.
pub fn largest_m_sigma_shell(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &ShellFrontierConfig,
) -> Result<ShellFrontierRun, ShellFrontierError> {
    let t0 = Instant::now();
    let w = walk(gains, pbox, cfg)?;
    Ok(finish(w.report, w.best, &cfg.options, t0))
}

/// The walk of [`largest_m_sigma_shell`] (steps 1–4 of the module page) without the export.
pub fn walk(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &ShellFrontierConfig,
) -> Result<ShellWalk, ShellFrontierError> {
    let t0 = Instant::now();
    if !(cfg.hi.is_finite() && cfg.hi > 0.0) {
        return Err(ShellFrontierError::Config {
            name: "hi",
            value: cfg.hi.to_string(),
            rule: "hi > 0 and finite",
        });
    }
    if pbox.m_v() <= 0.0 {
        return Err(ShellFrontierError::Config {
            name: "m_v",
            value: pbox.m_v().to_string(),
            rule: "M_v > 0 (without speed the slip does not act)",
        });
    }
    if let Some(b) = cfg.lift_to {
        if b == Basis::Quadratic || !b.contains_e_linearly() {
            return Err(ShellFrontierError::Config {
                name: "lift_to",
                value: b.name().to_string(),
                rule:
                    "a basis richer than the quadratic that contains e linearly (lifted, quartic)",
            });
        }
    }
    if let Some(b) = cfg.then_to {
        if b != Basis::Sextic || cfg.lift_to != Some(Basis::Quartic) {
            return Err(ShellFrontierError::Config {
                name: "then_to",
                value: b.name().to_string(),
                rule: "the sextic after the quartic (lift_to = quartic): the only class whose z begins with the lifted class's",
            });
        }
    }
    let mut report = ShellFrontier {
        hi: cfg.hi,
        status: ShellFrontierStatus::NoSeed,
        seed_m_sigma: None,
        proven: None,
        failed_at: None,
        reason: String::new(),
        stages: Vec::new(),
        solves: 0,
        time_s: 0.0,
    };
    let done = |mut report: ShellFrontier, best: Option<Proven>| {
        report.time_s = t0.elapsed().as_secs_f64();
        Ok(ShellWalk { report, best })
    };
    let Some((m0, cand)) = seed(gains, pbox, cfg.hi)? else {
        report.reason = format!(
            "E1 certifies no ellipsoid on the box for M_σ from {} down to {}",
            cfg.hi,
            cfg.hi / f64::from(1u32 << SEED_HALVINGS)
        );
        return done(report, None);
    };
    report.seed_m_sigma = Some(m0);
    let Some(start) = prove(&cand, &cfg.options.bnb)? else {
        report.status = ShellFrontierStatus::SeedNotProven;
        report.reason =
            format!("the E1 seed at M_σ = {m0} was not proven by the shell verifier (budget)");
        return done(report, None);
    };
    let options = walk_options(&cfg.options, m0);
    let mut best = start;
    let mut stage_bases = vec![Basis::Quadratic];
    stage_bases.extend(cfg.lift_to);
    stage_bases.extend(cfg.then_to);
    report.status = ShellFrontierStatus::Stalled;
    for (k, &basis) in stage_bases.iter().enumerate() {
        if best.candidate.pbox.m_sigma() >= cfg.hi {
            break;
        }
        let from = best.candidate.pbox.m_sigma();
        let left = cfg.options.max_solves.saturating_sub(report.solves);
        if left == 0 {
            report.reason = format!("budget of {} SDP solves spent", cfg.options.max_solves);
            break;
        }
        // the classes before the last one leave it its share of the budget (then_reserve)
        let reserve = if cfg.then_to.is_some() && k < 2 {
            then_reserve(cfg.options.max_solves)
        } else {
            0
        };
        let Some(left) = left.checked_sub(reserve).filter(|&l| l > 0) else {
            continue;
        };
        let base = if k == 2 {
            // the last class (then_to): the drift options it needs (drift_options)
            drift_options(&options, from)
        } else {
            options.clone()
        };
        let opts = ContinuationOptions {
            max_solves: left,
            predictor: if basis == Basis::Quadratic {
                options.predictor
            } else {
                cfg.lift_predictor
            },
            ..base
        };
        let out = stage(&best, basis, cfg.hi, &opts)?;
        let r = out.report.clone();
        report.stages.push(out.report);
        report.solves += r.solves;
        report.reason = r.reason;
        match out.best {
            // the previous class's candidate is kept when the richer class gets no further
            // (the lifted V is the same function, the simpler basis says so)
            Some(p) => {
                report.failed_at = r.failed_at;
                report.status = ShellFrontierStatus::Stalled;
                if r.reached_m_sigma > from {
                    best = p;
                }
            }
            None if r.solver_failure => report.status = ShellFrontierStatus::SolverFailure,
            // the lift was not proven: the walk ends with the previous class
            None => break,
        }
    }
    if best.candidate.pbox.m_sigma() >= cfg.hi {
        report.status = ShellFrontierStatus::Reached;
        report.failed_at = None;
        report.reason = "target reached".into();
    }
    done(report, Some(best))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_failure_is_the_smallest_attempt_beyond_the_reached_value() {
        let t = [0.06, 0.07, 0.09, 0.075, 0.072];
        assert_eq!(failed_beyond(t, 0.07), Some(0.072));
        assert_eq!(failed_beyond(t, 0.09), None);
    }

    /// The committed quartic certificate of Simulation V's box (straight 0.3 m/s, M_σ = 0.5),
    /// proven again.
    fn committed_quartic() -> Proven {
        use crate::certificate::basis::ShellCandidate;
        use crate::certificate::format::CertificateFile;
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/certificates/shell-quartic-straight-v0.3-msigma0.5.json"
        );
        let doc = CertificateFile::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
        let cand = ShellCandidate::from_certificate(&doc.certificates[0]).unwrap();
        prove(&cand, &ContinuationOptions::default().bnb)
            .unwrap()
            .expect("the committed certificate is proven")
    }

    /// The last class of the walk: the quartic's V lifted into the sextic and continued with
    /// the drift options goes beyond the quartic's M_σ, says so in the sextic's name, and what
    /// it proved exports into a certificate that `verify` accepts (its proof was held to
    /// verify's cell cap). Fewer rays than the walk's keep the test short; the rest is the
    /// walk's stage.
    #[test]
    fn the_sextic_stage_continues_a_quartic_and_its_result_exports() {
        let q = committed_quartic();
        let m0 = q.candidate.pbox.m_sigma();
        let hi = m0 * (1.0 + THEN_STEP);
        let o = ContinuationOptions {
            max_solves: 8,
            ..drift_options(&ContinuationOptions::default(), m0)
        };
        assert!(o.bnb.max_cells <= MAX_VERIFY_CELLS);
        assert!(o.outer_monotone && o.cex_shells == 2);
        let o = ContinuationOptions { rays: 600, ..o };
        let out = stage(&q, Basis::Sextic, hi, &o).unwrap();
        let r = &out.report;
        assert_eq!(r.basis, Basis::Sextic);
        assert_eq!(r.from_m_sigma, m0);
        assert!(!r.solver_failure, "{r:?}");
        assert!(r.reached_m_sigma > m0, "{r:?}");
        let best = out.best.unwrap();
        assert_eq!(best.candidate.basis, Basis::Sextic);
        assert_eq!(best.candidate.pbox.m_sigma(), r.reached_m_sigma);
        assert!(best.report.cells <= MAX_VERIFY_CELLS);
        let Ok(ShellExport::Certified(c)) = export(&best.candidate, &o.bnb) else {
            panic!("the stage's result does not export")
        };
        let v = crate::certificate::verify::verify_own_export(&c);
        assert!(v.is_valid(), "{:?}", v.first_failure());
    }

    /// The last class's share: never the whole of a small budget (`--budget 1` still walks).
    #[test]
    fn the_reserve_of_the_last_class_is_at_most_a_quarter_of_the_budget() {
        assert_eq!(then_reserve(400), THEN_RESERVE);
        assert_eq!(then_reserve(100), 25);
        assert_eq!(then_reserve(3), 0);
    }

    #[test]
    fn bad_settings_are_refused() {
        let b = ParamBox::new(0.6, 0.6, 0.0, 0.1).unwrap();
        for hi in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = largest_m_sigma_shell(&Gains::PAPER, &b, &ShellFrontierConfig::new(hi))
                .unwrap_err();
            assert!(e.to_string().contains("hi > 0"), "{e}");
        }
        let cfg = ShellFrontierConfig {
            lift_to: Some(Basis::Trig),
            ..ShellFrontierConfig::new(0.1)
        };
        let e = largest_m_sigma_shell(&Gains::PAPER, &b, &cfg).unwrap_err();
        assert!(e.to_string().contains("lift_to = trig"), "{e}");
        // the sextic lifts only from the quartic
        for lift_to in [None, Some(Basis::Lifted)] {
            let cfg = ShellFrontierConfig {
                lift_to,
                ..ShellFrontierConfig::new(0.1)
            };
            let e = largest_m_sigma_shell(&Gains::PAPER, &b, &cfg).unwrap_err();
            assert!(e.to_string().contains("then_to = sextic"), "{e}");
        }
        let cfg = ShellFrontierConfig {
            then_to: Some(Basis::Trig),
            ..ShellFrontierConfig::new(0.1)
        };
        let e = largest_m_sigma_shell(&Gains::PAPER, &b, &cfg).unwrap_err();
        assert!(e.to_string().contains("then_to = trig"), "{e}");
    }
}
