//! The summary of a falsification run: what was found, how tight the certified bounds are,
//! and the verdict.

use super::checks::{Excursion, Prepared, CLAIM_SLOTS};
use super::trials::TrialResult;
use super::FalsifyConfig;
use crate::certificate::Guarantee;

/// The conclusion of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Verdict {
    /// No trajectory left a certified bound.
    Held,
    /// Trajectories left bounds of a `local` certificate (allowed: it speaks about the
    /// linearization only).
    LocalExcursions,
    /// A trajectory left a bound of a binding (`nonlinear`) certificate: a bug somewhere.
    Broken,
}

/// The largest value found and the trial that found it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    /// The value.
    pub value: f64,
    /// Index of the trial.
    pub trial: usize,
}

/// The largest late-window values found by one adversary kind.
#[derive(Debug, Clone, PartialEq)]
pub struct KindSummary {
    /// [`Adversary::kind`](super::Adversary::kind).
    pub kind: String,
    /// Trials of this kind.
    pub trials: usize,
    /// Largest late `‖e‖`.
    pub late_max_norm: f64,
    /// Largest late `|e_i|`.
    pub late_max_abs: [f64; 3],
}

/// The largest late `‖e‖` and `|e_i|` per adversary kind, sorted by kind, from each trial's
/// `(kind, late ‖e‖, late |e_i|)`.
pub(crate) fn by_kind(trials: impl Iterator<Item = (String, f64, [f64; 3])>) -> Vec<KindSummary> {
    let mut out: Vec<KindSummary> = Vec::new();
    for (kind, norm, abs) in trials {
        let pos = match out.iter().position(|k| k.kind == kind) {
            Some(p) => p,
            None => {
                out.push(KindSummary {
                    kind,
                    trials: 0,
                    late_max_norm: 0.0,
                    late_max_abs: [0.0; 3],
                });
                out.len() - 1
            }
        };
        let k = &mut out[pos];
        k.trials += 1;
        k.late_max_norm = k.late_max_norm.max(norm);
        for (m, a) in k.late_max_abs.iter_mut().zip(abs) {
            *m = m.max(a);
        }
    }
    out.sort_by(|a, b| a.kind.cmp(&b.kind));
    out
}

/// Everything a falsification run found.
#[derive(Debug, Clone, PartialEq)]
pub struct FalsifyReport {
    /// The configuration used.
    pub config: FalsifyConfig,
    /// Whether the certificate's claims bind the nonlinear robot (validity not `local`).
    pub binding: bool,
    /// Oscillation frequency (rad/s) of the linearization at the box's reference point
    /// ([`resonance`](super::resonance) at the centre of the `(v_ref, ω_ref)` rectangle).
    pub resonance: f64,
    /// The late window.
    pub late_window: (f64, f64),
    /// Per trial, in order.
    pub trials: Vec<TrialResult>,
    /// Largest late `‖e‖` (over trials that reached the window).
    pub found_norm: Option<Found>,
    /// Largest late `|e_i|`.
    pub found_components: Option<[Found; 3]>,
    /// Certified / found for `‖e‖` (when both exist).
    pub norm_ratio: Option<f64>,
    /// Certified / found per component.
    pub component_ratios: Option<[f64; 3]>,
    /// Per adversary kind, sorted by kind.
    pub by_kind: Vec<KindSummary>,
    /// Per claim the worst excursion over all trials with its trial index.
    pub worst_excursions: Vec<(usize, Excursion)>,
    /// Trials that stopped early.
    pub stopped: Vec<usize>,
    /// The conclusion.
    pub verdict: Verdict,
}

pub(super) fn summarize(
    cfg: &FalsifyConfig,
    prep: &Prepared,
    g: &Guarantee,
    resonance: f64,
    trials: Vec<TrialResult>,
) -> FalsifyReport {
    let reached: Vec<&TrialResult> = trials.iter().filter(|r| r.late_samples > 0).collect();
    let best = |f: &dyn Fn(&TrialResult) -> f64| -> Option<Found> {
        reached
            .iter()
            .map(|r| Found {
                value: f(r),
                trial: r.trial.index,
            })
            .fold(None, |acc: Option<Found>, x| match acc {
                Some(a) if a.value >= x.value => Some(a),
                _ => Some(x),
            })
    };
    let found_norm = best(&|r| r.late_max_norm);
    let found_components = match (
        best(&|r| r.late_max_abs[0]),
        best(&|r| r.late_max_abs[1]),
        best(&|r| r.late_max_abs[2]),
    ) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let norm_ratio = match (g.norm_bound, found_norm) {
        (Some(b), Some(f)) => Some(b / f.value),
        _ => None,
    };
    let component_ratios = match (g.component_bounds, found_components) {
        (Some(c), Some(f)) => Some([c[0] / f[0].value, c[1] / f[1].value, c[2] / f[2].value]),
        _ => None,
    };
    let by_kind = by_kind(
        trials
            .iter()
            .map(|r| (r.trial.adversary.kind(), r.late_max_norm, r.late_max_abs)),
    );
    let mut worst: [Option<(usize, Excursion)>; CLAIM_SLOTS] = [None; CLAIM_SLOTS];
    for r in &trials {
        for x in &r.excursions {
            let s = x.claim.slot();
            if worst[s].is_none_or(|(_, w)| x.ratio() > w.ratio()) {
                worst[s] = Some((r.trial.index, *x));
            }
        }
    }
    let worst_excursions: Vec<(usize, Excursion)> = worst.iter().flatten().copied().collect();
    let stopped: Vec<usize> = trials
        .iter()
        .filter(|r| r.stopped.is_some())
        .map(|r| r.trial.index)
        .collect();
    let any = !worst_excursions.is_empty() || !stopped.is_empty();
    let verdict = match (any, prep.binding) {
        (false, _) => Verdict::Held,
        (true, false) => Verdict::LocalExcursions,
        (true, true) => Verdict::Broken,
    };
    FalsifyReport {
        config: *cfg,
        binding: prep.binding,
        resonance,
        late_window: cfg.late_window_range(),
        trials,
        found_norm,
        found_components,
        norm_ratio,
        component_ratios,
        by_kind,
        worst_excursions,
        stopped,
        verdict,
    }
}
