//! Gain tuning: search `(k1, k2, k3)` within ranges for the best certified objective on a box
//! (docs/math.md §3, §4).
//!
//! The search is a coarse grid, log-spaced in each gain (every point evaluated in parallel
//! and collected in grid order), then a compass (pattern) search on the log-gains from the
//! best grid point: the six neighbours `log k_i ± h` (clipped to the ranges) are evaluated in
//! parallel, the best strictly better one is taken, otherwise `h` is halved, until
//! `h < min_step` or the evaluation budget is spent. Ties are broken by grid/neighbour order,
//! so the result does not depend on the thread count.
//!
//! Every objective value is read off a certificate that passed the crate's exact check:
//!
//! - [`TuneObjective::MinBound`]: the ellipsoid certificate's bound (norm or one component),
//!   minimized;
//! - [`TuneObjective::MaxMSigma`]: the largest `M_σ` with an ellipsoid certificate
//!   (bisection of [`crate::analysis::frontier::largest_m_sigma_ellipsoid`]), maximized;
//! - [`TuneObjective::MaxAdmissible`]: Lemma 1's `δ_max = ρβd`, the largest `M_v M_σ` the
//!   certificate makes admissible, maximized;
//! - [`TuneObjective::MaxDecay`]: the ellipsoid certificate's decay rate `α`, maximized;
//! - [`TuneObjective::MaxMSigmaShell`]: the largest `M_σ` with a shell certificate proven on
//!   the true dynamics ([`crate::NonlinearPlan::tune`], the continuation in `M_σ` from the
//!   E1 seed with a budget of SDP solves), maximized. Every `M_σ` of the walk is proven by the
//!   shell verifier; the best point's certificate is exported and re-verified by the full
//!   `verify` ([`crate::certify_nonlinear`]). A stall below `hi` is the value reached ("none
//!   found beyond", a lower bound of the true largest `M_σ`).
//!
//! A gain point without a certificate has no value (it ranks below every certified point);
//! a point whose solver failed is counted apart, never as "no certificate".

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::frontier::largest_m_sigma_ellipsoid;
use crate::certificate::basis::Basis;
use crate::certificate::ellipsoid::{certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome};
use crate::certificate::format::Objective;
use crate::certificate::shell::{
    certify_nonlinear, check_box, NonlinearPlan, SearchError, WalkStatus,
};
use crate::certificate::{certify, Certificate, CertificateError, Lemma1Config, Lemma1Outcome};
use crate::embedding::Embedding;
use crate::model::{Gains, InvalidValue, ParamBox};

/// Largest number of grid points (product of the three axis sizes).
pub const MAX_GRID_POINTS: usize = 1_000_000;

/// Why tuning could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TuneError {
    /// A setting breaks its rule.
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
    /// A certificate search broke down (bad data for the solver layer, E1 domain).
    #[error(transparent)]
    Certificate(#[from] CertificateError),
    /// The shell search refused its input (bad settings, a box that is not one).
    #[error(transparent)]
    Shell(#[from] SearchError),
}

/// What is optimized.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TuneObjective {
    /// Smallest certified ellipsoid bound on `on` (norm or a component).
    MinBound {
        /// What is bounded.
        on: Objective,
    },
    /// Largest `M_σ ∈ (0, hi]` with an ellipsoid certificate, to `rel_tol · hi`.
    MaxMSigma {
        /// Upper end of the bisection.
        hi: f64,
        /// Relative tolerance of the bisection.
        rel_tol: f64,
    },
    /// Largest Lemma 1 `δ_max` (admissible `M_v M_σ`).
    MaxAdmissible,
    /// Largest ellipsoid decay rate `α`.
    MaxDecay,
    /// Largest `M_σ ∈ (0, hi]` with a shell certificate proven on the true dynamics
    /// ([`crate::NonlinearPlan::tune`]: the frontier's walk without the sextic, with
    /// `max_solves` as its budget; the embedding of [`TuneConfig`] is not used).
    MaxMSigmaShell {
        /// Upper end of the walk (it also places the E1 seed: `hi`, `hi/2`, …).
        hi: f64,
        /// The richer basis the stalled quadratic is lifted into (`None`: quadratic only).
        lift_to: Option<Basis>,
        /// Budget of SDP solves of each point's walk (deterministic, unlike a clock).
        max_solves: usize,
    },
}

impl TuneObjective {
    /// Whether larger is better.
    pub fn maximize(&self) -> bool {
        !matches!(self, TuneObjective::MinBound { .. })
    }

    /// `min-bound`, `max-msigma`, `max-admissible`, `max-decay`.
    pub fn name(&self) -> &'static str {
        match self {
            TuneObjective::MinBound { .. } => "min-bound",
            TuneObjective::MaxMSigma { .. } => "max-msigma",
            TuneObjective::MaxAdmissible => "max-admissible",
            TuneObjective::MaxDecay => "max-decay",
            TuneObjective::MaxMSigmaShell { .. } => "max-msigma",
        }
    }

    /// Whether the objective is read off shell certificates on the true dynamics
    /// ([`TuneObjective::MaxMSigmaShell`]) rather than the embedding's ellipsoid or Lemma 1.
    pub fn shell(&self) -> bool {
        matches!(self, TuneObjective::MaxMSigmaShell { .. })
    }

    /// The shell search of [`TuneObjective::MaxMSigmaShell`] at one gain point
    /// ([`NonlinearPlan::tune`]; `export`: write the walk's last proven candidate), `None`
    /// for the other objectives.
    pub fn shell_plan(&self, export: bool) -> Option<NonlinearPlan> {
        match *self {
            TuneObjective::MaxMSigmaShell {
                hi,
                lift_to,
                max_solves,
            } => Some(NonlinearPlan::tune(hi, lift_to, max_solves, export)),
            _ => None,
        }
    }
}

/// One gain's search range: `n` log-spaced values from `lo` to `hi`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GainRange {
    /// Smallest value (> 0).
    pub lo: f64,
    /// Largest value (≥ lo).
    pub hi: f64,
    /// Grid points (≥ 1; with 1 the point is `lo`, and `lo = hi` is required).
    pub n: usize,
}

impl GainRange {
    /// The `i`-th grid value (`lo·(hi/lo)^{i/(n−1)}`, exactly `hi` at the end).
    pub fn value(&self, i: usize) -> f64 {
        if self.n <= 1 || i == 0 {
            self.lo
        } else if i + 1 == self.n {
            self.hi
        } else {
            (self.lo.ln() + (self.hi.ln() - self.lo.ln()) * i as f64 / (self.n - 1) as f64).exp()
        }
    }

    /// Grid spacing in `ln k` (0 with one point).
    pub fn log_step(&self) -> f64 {
        if self.n <= 1 {
            0.0
        } else {
            (self.hi.ln() - self.lo.ln()) / (self.n - 1) as f64
        }
    }

    fn validate(&self, name: &'static str) -> Result<(), InvalidValue> {
        for v in [self.lo, self.hi] {
            if !v.is_finite() {
                return Err(InvalidValue::not_finite(name, v));
            }
        }
        if self.lo <= 0.0 {
            return Err(InvalidValue::new(name, self.lo, "gain range lo > 0"));
        }
        if self.hi < self.lo {
            return Err(InvalidValue::new(name, self.hi, "gain range lo <= hi"));
        }
        if self.n == 0 {
            return Err(InvalidValue::new(name, 0.0, "at least one grid point"));
        }
        if self.n == 1 && self.hi != self.lo {
            return Err(InvalidValue::new(
                name,
                self.hi,
                "one grid point needs lo = hi",
            ));
        }
        Ok(())
    }
}

/// Settings of [`tune`].
#[derive(Debug, Clone, PartialEq)]
pub struct TuneConfig {
    /// The box.
    pub pbox: ParamBox,
    /// Ranges of `k1`, `k2`, `k3`.
    pub ranges: [GainRange; 3],
    /// What is optimized.
    pub objective: TuneObjective,
    /// E0 (local) or E1 (nonlinear).
    pub embedding: Embedding,
    /// Lemma 1 settings (its embedding is replaced by [`TuneConfig::embedding`]).
    pub lemma1: Lemma1Config,
    /// Ellipsoid settings (embedding and objective replaced).
    pub ellipsoid: EllipsoidConfig,
    /// Evaluation budget of the refinement (0: grid only).
    pub refine_evals: usize,
    /// The refinement stops when its log-step falls below this.
    pub min_step: f64,
    /// Rows of the top table.
    pub top: usize,
}

impl TuneConfig {
    /// Checks the ranges (finite, `0 < lo ≤ hi`, `n ≥ 1`, at most [`MAX_GRID_POINTS`]),
    /// `min_step > 0`, and the objective's numbers.
    pub fn validate(&self) -> Result<(), TuneError> {
        for (r, name) in self.ranges.iter().zip(["k1 range", "k2 range", "k3 range"]) {
            r.validate(name)?;
        }
        let points = self
            .ranges
            .iter()
            .fold(1usize, |a, r| a.saturating_mul(r.n));
        if points > MAX_GRID_POINTS {
            return Err(TuneError::Invalid(InvalidValue::new(
                "grid points",
                points as f64,
                "at most 1000000 grid points",
            )));
        }
        if !(self.min_step.is_finite() && self.min_step > 0.0) {
            return Err(TuneError::Invalid(InvalidValue::new(
                "min_step",
                self.min_step,
                "min_step > 0 and finite",
            )));
        }
        // the shell search's rules are its plan's (checked once, there)
        if let Some(plan) = self.objective.shell_plan(false) {
            plan.validate()?;
            check_box(&self.pbox)?;
        }
        if let TuneObjective::MaxMSigma { hi, rel_tol } = self.objective {
            if !(hi.is_finite() && hi > 0.0) {
                return Err(TuneError::Invalid(InvalidValue::new(
                    "max",
                    hi,
                    "max > 0 and finite",
                )));
            }
            if !(rel_tol > 0.0 && rel_tol < 1.0) {
                return Err(TuneError::Invalid(InvalidValue::new(
                    "rel_tol",
                    rel_tol,
                    "0 < rel_tol < 1",
                )));
            }
        }
        Ok(())
    }

    /// Number of grid points.
    pub fn grid_points(&self) -> usize {
        self.ranges.iter().map(|r| r.n).product()
    }

    /// Grid point `p` (k1 slowest, k3 fastest).
    pub fn grid_gains(&self, p: usize) -> [f64; 3] {
        let [a, b, c] = &self.ranges;
        let (i, j, k) = (p / (b.n * c.n), (p / c.n) % b.n, p % c.n);
        [a.value(i), b.value(j), c.value(k)]
    }
}

/// What one gain point gave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum EvalStatus {
    /// A certificate, exactly verified, gives the value.
    Certified,
    /// The search found no certificate (or none exists).
    None,
    /// The solver failed.
    Inconclusive,
}

/// One evaluated gain point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Evaluation {
    /// `[k1, k2, k3]`.
    pub gains: [f64; 3],
    /// The objective value (`None` unless certified).
    pub value: Option<f64>,
    /// How the evaluation ended.
    pub status: EvalStatus,
}

/// Evaluates the objective at `gains` (module docs): the value and the certificate it is read
/// from (exactly verified by the searches).
pub fn evaluate(
    gains: [f64; 3],
    cfg: &TuneConfig,
) -> Result<(Evaluation, Option<Box<Certificate>>), TuneError> {
    evaluate_with(gains, cfg, true)
}

/// [`evaluate`] without the certificate where producing it costs extra: the shell objective's
/// value is the walk's last proven `M_σ` (proven by the shell verifier) without the export
/// (bounds of `{V ≤ 1} ∩ R` and the full re-verification) that [`evaluate`] adds. The value
/// is the same as [`evaluate`]'s.
pub fn evaluate_value(gains: [f64; 3], cfg: &TuneConfig) -> Result<Evaluation, TuneError> {
    evaluate_with(gains, cfg, false).map(|(e, _)| e)
}

/// A point's value, how its evaluation ended, and the certificate it is read off.
type Valued = (Option<f64>, EvalStatus, Option<Box<Certificate>>);

/// The shell objective at `g` (module docs): the walk, exported when `export`.
fn evaluate_shell(g: &Gains, cfg: &TuneConfig, export: bool) -> Result<Valued, TuneError> {
    let plan = cfg
        .objective
        .shell_plan(export)
        .expect("evaluate_shell is called for the shell objective");
    let out = certify_nonlinear(g, &cfg.pbox, &plan, |_| {})?;
    let cert = match out.walk_certificate {
        Some(Ok(c)) => Some(c),
        _ => None,
    };
    Ok(match (out.walk.status, out.walk.best) {
        (WalkStatus::Reached | WalkStatus::Stalled, Some(b)) => {
            (Some(b.m_sigma()), EvalStatus::Certified, cert)
        }
        _ => (None, EvalStatus::None, None),
    })
}

fn evaluate_with(
    gains: [f64; 3],
    cfg: &TuneConfig,
    export: bool,
) -> Result<(Evaluation, Option<Box<Certificate>>), TuneError> {
    let g = Gains::new(gains[0], gains[1], gains[2])?;
    let ell = |on: Objective| EllipsoidConfig {
        embedding: cfg.embedding,
        objective: on,
        record_time: false,
        ..cfg.ellipsoid
    };
    let from_ellipsoid =
        |out: EllipsoidOutcome, read: &dyn Fn(&Certificate) -> Option<f64>| match out {
            EllipsoidOutcome::Certified(c) => match read(&c) {
                Some(v) => (Some(v), EvalStatus::Certified, Some(c)),
                None => (None, EvalStatus::None, None),
            },
            EllipsoidOutcome::NotFound { .. } => (None, EvalStatus::None, None),
            EllipsoidOutcome::Inconclusive { .. } => (None, EvalStatus::Inconclusive, None),
        };
    let (value, status, cert) = match cfg.objective {
        TuneObjective::MaxMSigmaShell { .. } => evaluate_shell(&g, cfg, export)?,
        TuneObjective::MinBound { on } => {
            let out = certify_ellipsoid(&g, &cfg.pbox, &ell(on))?;
            from_ellipsoid(out, &|c| {
                c.ellipsoid_claims().map(|e| match on.index() {
                    None => e.radius,
                    Some(i) => e.component_bounds[i],
                })
            })
        }
        TuneObjective::MaxDecay => {
            let out = certify_ellipsoid(&g, &cfg.pbox, &ell(Objective::Norm))?;
            from_ellipsoid(out, &|c| c.ellipsoid_claims().map(|e| e.alpha))
        }
        TuneObjective::MaxAdmissible => {
            let c = Lemma1Config {
                embedding: cfg.embedding,
                record_time: false,
                ..cfg.lemma1
            };
            match certify(&g, &cfg.pbox, &c)? {
                Lemma1Outcome::Certified(cert) => match cert.lemma1_claims() {
                    Some(l) => (Some(l.delta_max), EvalStatus::Certified, Some(cert)),
                    None => (None, EvalStatus::None, None),
                },
                Lemma1Outcome::NoCertificate(_) => (None, EvalStatus::None, None),
                Lemma1Outcome::Inconclusive { .. } => (None, EvalStatus::Inconclusive, None),
            }
        }
        TuneObjective::MaxMSigma { hi, rel_tol } => {
            let e = ell(Objective::Norm);
            let f = largest_m_sigma_ellipsoid(&g, &cfg.pbox, &e, hi, rel_tol)?;
            match f.certified {
                Some(ms) => {
                    let b = cfg.pbox.with_m_sigma(ms)?;
                    match certify_ellipsoid(&g, &b, &e)? {
                        EllipsoidOutcome::Certified(c) => {
                            (Some(ms), EvalStatus::Certified, Some(c))
                        }
                        EllipsoidOutcome::NotFound { .. } => (None, EvalStatus::None, None),
                        EllipsoidOutcome::Inconclusive { .. } => {
                            (None, EvalStatus::Inconclusive, None)
                        }
                    }
                }
                None if f.inconclusive.is_empty() => (None, EvalStatus::None, None),
                None => (None, EvalStatus::Inconclusive, None),
            }
        }
    };
    Ok((
        Evaluation {
            gains,
            value,
            status,
        },
        cert,
    ))
}

/// Whether `a` is strictly better than `b` for `objective` (an uncertified value is worst).
pub fn better(objective: &TuneObjective, a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(x), Some(y)) => {
            if objective.maximize() {
                x > y
            } else {
                x < y
            }
        }
        (Some(_), None) => true,
        _ => false,
    }
}

/// Where gains stand against the paper's rule (17) for the box (`k3 > M_σ M_ω`;
/// `k2 > k1 k3 M_σ²/(4μ²)` when `k1 ≤ 2M_ω/M_σ`, else `k2 > k3 M_ω M_σ/μ²`), which makes
/// the linearized nominal system's frozen-time matrices Hurwitz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rule17 {
    /// The lower bound on `k2` (for these `k1`, `k3`).
    pub k2_min: f64,
    /// The lower bound on `k3`.
    pub k3_min: f64,
    /// `k2 / k2_min` (∞ when the bound is 0).
    pub k2_ratio: f64,
    /// `k3 / k3_min` (∞ when the bound is 0).
    pub k3_ratio: f64,
    /// Both strict inequalities hold.
    pub holds: bool,
}

/// Rule (17) of the paper for `gains` on `pbox` ([`Rule17`]).
pub fn rule17(gains: [f64; 3], pbox: &ParamBox) -> Rule17 {
    let [k1, k2, k3] = gains;
    let (mu, mw, ms) = (pbox.mu(), pbox.m_omega(), pbox.m_sigma());
    let k2_min = if ms == 0.0 || k1 <= 2.0 * mw / ms {
        k1 * k3 * ms * ms / (4.0 * mu * mu)
    } else {
        k3 * mw * ms / (mu * mu)
    };
    let k3_min = ms * mw;
    let ratio = |k: f64, m: f64| if m > 0.0 { k / m } else { f64::INFINITY };
    Rule17 {
        k2_min,
        k3_min,
        k2_ratio: ratio(k2, k2_min),
        k3_ratio: ratio(k3, k3_min),
        holds: k2 > k2_min && k3 > k3_min,
    }
}

/// The result of [`tune`].
#[derive(Debug, Clone, Serialize)]
pub struct TuneResult {
    /// The objective.
    pub objective: TuneObjective,
    /// Every grid point in grid order (k1 slowest).
    pub grid: Vec<Evaluation>,
    /// The refinement's evaluations, in order made.
    pub refinement: Vec<Evaluation>,
    /// The best point found (grid or refinement); `None` when no point is certified.
    pub best: Option<Evaluation>,
    /// The certificate of the best point (exactly verified; not serialized here).
    #[serde(skip)]
    pub certificate: Option<Box<Certificate>>,
    /// The best `top` distinct evaluations, best first.
    pub top: Vec<Evaluation>,
    /// Grid points whose solver failed.
    pub inconclusive: usize,
}

/// Runs the search (module docs). `progress` is called once per evaluation.
pub fn tune(cfg: &TuneConfig, progress: &(dyn Fn() + Sync)) -> Result<TuneResult, TuneError> {
    cfg.validate()?;
    let grid: Vec<Evaluation> = (0..cfg.grid_points())
        .into_par_iter()
        .map(|p| {
            let r = evaluate_value(cfg.grid_gains(p), cfg);
            progress();
            r
        })
        .collect::<Result<_, _>>()?;
    let inconclusive = grid
        .iter()
        .filter(|e| e.status == EvalStatus::Inconclusive)
        .count();
    let mut best: Option<Evaluation> = None;
    for e in &grid {
        if best.is_none_or(|b| better(&cfg.objective, e.value, b.value)) && e.value.is_some() {
            best = Some(*e);
        }
    }
    let mut refinement = Vec::new();
    if let Some(start) = best {
        let mut x = start.gains.map(f64::ln);
        let mut fx = start.value;
        let mut h = cfg
            .ranges
            .iter()
            .map(GainRange::log_step)
            .fold(0.0, f64::max)
            * 0.5; // 0 when every range is one point: no refinement
        let bounds: Vec<(f64, f64)> = cfg.ranges.iter().map(|r| (r.lo.ln(), r.hi.ln())).collect();
        while h >= cfg.min_step && refinement.len() < cfg.refine_evals {
            let mut cand: Vec<[f64; 3]> = Vec::new();
            for i in 0..3 {
                for s in [1.0, -1.0] {
                    let mut y = x;
                    y[i] = (y[i] + s * h).clamp(bounds[i].0, bounds[i].1);
                    if y != x && !cand.contains(&y) {
                        cand.push(y);
                    }
                }
            }
            let room = cfg.refine_evals - refinement.len();
            cand.truncate(room);
            if cand.is_empty() {
                h *= 0.5;
                continue;
            }
            let evals: Vec<Evaluation> = cand
                .par_iter()
                .map(|y| {
                    let r = evaluate_value(y.map(f64::exp), cfg);
                    progress();
                    r
                })
                .collect::<Result<_, _>>()?;
            let mut step: Option<(usize, Option<f64>)> = None;
            for (i, e) in evals.iter().enumerate() {
                let against = step.map_or(fx, |s| s.1);
                if better(&cfg.objective, e.value, against) {
                    step = Some((i, e.value));
                }
            }
            refinement.extend(evals.iter().copied());
            match step {
                Some((i, v)) => {
                    x = cand[i];
                    fx = v;
                    best = Some(evals[i]);
                }
                None => h *= 0.5,
            }
        }
    }
    let certificate = match best {
        Some(b) => evaluate(b.gains, cfg)?.1,
        None => None,
    };
    let mut all: Vec<Evaluation> = grid
        .iter()
        .chain(refinement.iter())
        .filter(|e| e.value.is_some())
        .copied()
        .collect();
    // stable sort: ties keep grid-then-refinement order
    all.sort_by(|a, b| {
        let (x, y) = (a.value.unwrap_or(f64::NAN), b.value.unwrap_or(f64::NAN));
        if cfg.objective.maximize() {
            y.total_cmp(&x)
        } else {
            x.total_cmp(&y)
        }
    });
    let mut top: Vec<Evaluation> = Vec::new();
    for e in all {
        if top.len() >= cfg.top {
            break;
        }
        if !top.iter().any(|t| t.gains == e.gains) {
            top.push(e);
        }
    }
    Ok(TuneResult {
        objective: cfg.objective,
        grid,
        refinement,
        best,
        certificate,
        top,
        inconclusive,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::verify::verify;

    fn cfg(objective: TuneObjective, n: [usize; 3], refine_evals: usize) -> TuneConfig {
        TuneConfig {
            pbox: ParamBox::new(0.1, 0.1 + 0.3 * std::f64::consts::PI, 0.7, 0.1).unwrap(),
            ranges: [
                GainRange {
                    lo: 0.5,
                    hi: 2.0,
                    n: n[0],
                },
                GainRange {
                    lo: 11.0,
                    hi: 44.0,
                    n: n[1],
                },
                GainRange {
                    lo: 0.4,
                    hi: 1.6,
                    n: n[2],
                },
            ],
            objective,
            embedding: Embedding::E0,
            lemma1: Lemma1Config {
                kappa_steps: 6,
                ..Lemma1Config::default()
            },
            ellipsoid: EllipsoidConfig::default(),
            refine_evals,
            min_step: 0.05,
            top: 5,
        }
    }

    #[test]
    fn the_grid_best_is_the_brute_force_best_and_refinement_only_improves() {
        let c = cfg(
            TuneObjective::MinBound {
                on: Objective::Norm,
            },
            [2, 2, 2],
            0,
        );
        let r = tune(&c, &|| {}).unwrap();
        // brute force with the same objective function
        let mut brute: Option<Evaluation> = None;
        for p in 0..c.grid_points() {
            let (e, _) = evaluate(c.grid_gains(p), &c).unwrap();
            if brute.is_none_or(|b| better(&c.objective, e.value, b.value)) && e.value.is_some() {
                brute = Some(e);
            }
        }
        let brute = brute.expect("some grid point certified");
        let best = r.best.unwrap();
        assert_eq!(best.gains, brute.gains);
        assert_eq!(best.value, brute.value);
        // a different point of the grid really is worse (the test could fail)
        assert!(r
            .grid
            .iter()
            .any(|e| e.value.is_none_or(|v| v > brute.value.unwrap())));
        let cert = r.certificate.as_ref().unwrap();
        let back = Certificate::from_json(&cert.to_json()).unwrap();
        assert!(verify(&back).unwrap().is_valid());
        assert_eq!(back.ellipsoid_claims().unwrap().radius, best.value.unwrap());
        assert_eq!(r.top[0], best);
        for w in r.top.windows(2) {
            assert!(w[0].value.unwrap() <= w[1].value.unwrap());
        }

        // refinement starts at the grid best and only moves to better points, within ranges
        let c2 = TuneConfig {
            refine_evals: 12,
            ..c.clone()
        };
        let r2 = tune(&c2, &|| {}).unwrap();
        assert!(r2.refinement.len() <= 12 && !r2.refinement.is_empty());
        let b2 = r2.best.unwrap();
        assert!(b2.value.unwrap() <= brute.value.unwrap());
        for (g, range) in b2.gains.iter().zip(&c2.ranges) {
            assert!(*g >= range.lo * (1.0 - 1e-12) && *g <= range.hi * (1.0 + 1e-12));
        }
    }

    /// The straight 0.6 m/s line, two k2 values, the quadratic shell walk with a small budget.
    fn shell_cfg(max_solves: usize) -> TuneConfig {
        TuneConfig {
            pbox: ParamBox::new(0.6, 0.6, 0.0, 0.1).unwrap(),
            ranges: [
                GainRange {
                    lo: 1.0,
                    hi: 1.0,
                    n: 1,
                },
                GainRange {
                    lo: 22.0,
                    hi: 88.0,
                    n: 2,
                },
                GainRange {
                    lo: 0.8,
                    hi: 0.8,
                    n: 1,
                },
            ],
            objective: TuneObjective::MaxMSigmaShell {
                hi: 0.1,
                lift_to: None,
                max_solves,
            },
            ..cfg(TuneObjective::MaxDecay, [1, 1, 1], 0)
        }
    }

    #[test]
    fn shell_tune_best_is_the_brute_force_best_and_its_certificate_verifies() {
        let c = shell_cfg(12);
        let r = tune(&c, &|| {}).unwrap();
        assert_eq!(r.grid.len(), 2);
        let mut brute: Option<Evaluation> = None;
        for p in 0..c.grid_points() {
            let e = evaluate_value(c.grid_gains(p), &c).unwrap();
            // the evaluation is deterministic: the search's grid value is this one
            assert_eq!(e, r.grid[p]);
            if brute.is_none_or(|b| better(&c.objective, e.value, b.value)) && e.value.is_some() {
                brute = Some(e);
            }
        }
        let brute = brute.expect("a shell certificate at some grid point");
        let best = r.best.unwrap();
        assert_eq!(best, brute);
        // the two gains differ (the test could pick the wrong one)
        assert_ne!(r.grid[0].value, r.grid[1].value);
        // the walk proved more than its E1 seed (M_σ = 0.1 / 2^k) somewhere
        let v = best.value.unwrap();
        assert!(v > 0.0 && v <= 0.1);
        // the exported certificate is the best point's, at its M_σ, and passes verify
        let cert = r
            .certificate
            .as_ref()
            .expect("the best point's certificate");
        let back = Certificate::from_json(&cert.to_json()).unwrap();
        assert!(verify(&back).unwrap().is_valid());
        assert!(back.shell_claims().is_some());
        assert_eq!(back.param_box.m_sigma, v);
        assert_eq!([back.gains.k1, back.gains.k2, back.gains.k3], best.gains);
    }

    #[test]
    fn shell_settings_are_checked() {
        let mut c = shell_cfg(0);
        assert!(tune(&c, &|| {})
            .unwrap_err()
            .to_string()
            .contains("budget >= 1"));
        c.objective = TuneObjective::MaxMSigmaShell {
            hi: 0.1,
            lift_to: Some(Basis::Trig),
            max_solves: 5,
        };
        assert!(tune(&c, &|| {})
            .unwrap_err()
            .to_string()
            .contains("holds the previous class's V"));
        c.objective = TuneObjective::MaxMSigmaShell {
            hi: f64::INFINITY,
            lift_to: None,
            max_solves: 5,
        };
        assert!(tune(&c, &|| {})
            .unwrap_err()
            .to_string()
            .contains("target > 0 and finite"));
    }

    #[test]
    fn same_result_on_one_thread() {
        let c = cfg(TuneObjective::MaxDecay, [1, 2, 2], 6);
        let c = TuneConfig {
            ranges: [
                GainRange {
                    lo: 1.0,
                    hi: 1.0,
                    n: 1,
                },
                c.ranges[1],
                c.ranges[2],
            ],
            ..c
        };
        let a = tune(&c, &|| {}).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = one.install(|| tune(&c, &|| {}).unwrap());
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
        assert!(a.best.is_some());
    }

    #[test]
    fn rule17_of_the_paper_gains() {
        // M_σ = 1, M_ω = 0.7, μ = 0.1: k2 > 1·0.8·1/(4·0.01) = 20, k3 > 0.7 (the paper: ~10% above)
        let b = ParamBox::new(0.1, 1.0425, 0.7, 1.0).unwrap();
        let r = rule17([1.0, 22.0, 0.8], &b);
        assert!((r.k2_min - 20.0).abs() < 1e-12 && (r.k3_min - 0.7).abs() < 1e-12);
        assert!(r.holds && (r.k2_ratio - 1.1).abs() < 1e-12);
        // k1 > 2 M_ω / M_σ = 1.4: the other branch, k2 > k3 M_ω M_σ / μ² = 0.8·0.7/0.01 = 56
        let r = rule17([2.0, 50.0, 0.8], &b);
        assert!((r.k2_min - 56.0).abs() < 1e-9 && !r.holds);
    }

    #[test]
    fn bad_ranges_are_refused() {
        let mut c = cfg(TuneObjective::MaxAdmissible, [2, 2, 2], 0);
        c.ranges[1].lo = 0.0;
        assert_eq!(
            tune(&c, &|| {}).unwrap_err().to_string(),
            "k2 range = 0 violates the rule gain range lo > 0"
        );
        let mut c = cfg(TuneObjective::MaxAdmissible, [2, 2, 2], 0);
        c.ranges[2].hi = 0.1;
        assert!(tune(&c, &|| {}).is_err());
    }
}
