//! A plan: what [`super::certify_nonlinear`] runs, as data. A **walk** of basis classes from a
//! proven start towards a target `M_σ` — each class takes over, lifted, where the previous one
//! stalled — then **branches** from the walk's end, each in its own basis: continue to the
//! target, shrink the bound there, export. The presets are the searches the commands run.

use std::time::Duration;

use crate::certificate::basis::{Basis, ShellCandidate};
use crate::certificate::bnb::BnbOptions;
use crate::certificate::format::MAX_VERIFY_CELLS;

use super::error::SearchError;
use super::options::{Guards, SearchOptions, StepFloor, StepSize};
use super::transform::can_lift;

/// The `M_σ` a plan walks to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// The box's own `M_σ`.
    OfBox,
    /// This `M_σ` (the box's own is replaced).
    UpTo(f64),
}

/// Where the walk starts.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// The E1 ellipsoid of the box at the target `M_σ`, or halved up to `halvings` times
    /// (the first that E1 certifies), proven by the shell verifier.
    Seed {
        /// Most halvings of the target tried.
        halvings: usize,
    },
    /// This candidate (its own box), proven by the shell verifier first.
    Candidate(Box<ShellCandidate>),
}

/// One class of the walk.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkClass {
    /// Its basis (the previous class's `V` is lifted into it).
    pub basis: Basis,
    /// Its options.
    pub options: SearchOptions,
}

/// Shrinking the bound at the current box.
#[derive(Debug, Clone, PartialEq)]
pub struct Shrink {
    /// Most accepted rounds (at least 1).
    pub rounds: usize,
    /// Stop once the f64 ball bound is at most this (0: no such stop).
    pub until_bound: f64,
    /// Its options (the walk options are not read).
    pub options: SearchOptions,
}

/// One stage of a branch.
#[derive(Debug, Clone, PartialEq)]
pub enum Stage {
    /// Steps in `M_σ` towards the target.
    Walk(SearchOptions),
    /// Rounds of bound shrinking at the current box.
    Shrink(Shrink),
}

/// When a branch's last proven candidate is exported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportWhen {
    /// Only at the target (a walk stage that stops below it ends the branch: none found).
    AtTarget,
    /// Whatever its `M_σ` (a search that resumes from there).
    Always,
}

/// A line of the plan after the walk, in its own basis: the walk's last proven `V` written in
/// it (and proven again), then its stages in order, then the export.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// Its basis.
    pub basis: Basis,
    /// Its stages.
    pub stages: Vec<Stage>,
    /// When it is exported.
    pub export: ExportWhen,
}

impl Branch {
    /// Whether a stage shrinks the bound.
    pub fn shrinks(&self) -> bool {
        self.stages.iter().any(|s| matches!(s, Stage::Shrink(_)))
    }
}

/// SDP solves the classes before the walk's last leave it: `min(most, budget / divisor)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reserve {
    /// At most this many.
    pub most: usize,
    /// At most this part of the budget.
    pub divisor: usize,
}

/// A search on the true dynamics, as data (module page).
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearPlan {
    /// The `M_σ` to reach.
    pub target: Target,
    /// The start.
    pub start: Start,
    /// The walk's classes, in order (at least one).
    pub walk: Vec<WalkClass>,
    /// The last class's share of the budget, kept from the classes before it.
    pub reserve_last: Option<Reserve>,
    /// Export the walk's last proven candidate (the frontier's answer, below the target when
    /// the walk stalled).
    pub export_walk: bool,
    /// The branches, in the order they are reported (strongest basis first).
    pub branches: Vec<Branch>,
    /// SDP solves of the walk; each branch may spend what the walk left.
    pub budget: usize,
    /// Wall-clock limit of the whole search: at the limit every line stops where it is and
    /// reports what it proved (a partial answer, never a wrong one).
    pub time_limit: Option<Duration>,
    /// The verifier options of the exports (proof, bounds of `{V ≤ 1} ∩ R`).
    pub export: BnbOptions,
}

/// Most halvings of the target tried for the E1 seed (`target / 1024` at the smallest).
pub const SEED_HALVINGS: usize = 10;

/// Default budget of SDP solves.
pub const DEFAULT_BUDGET: usize = 400;

/// The shrink rounds of `certify --nonlinear` by default.
pub const DEFAULT_SHRINK_ROUNDS: usize = 1;

impl NonlinearPlan {
    /// `certify --nonlinear` (target: the box's `M_σ`): the quadratic walk from the E1 seed,
    /// then four branches from its end, strongest first — the quartic and the lifted basis
    /// continue from the quadratic's last `V` to the box, the trig basis (no seed: a quadratic
    /// in `e` is not a function of `sin e3`), the quadratic itself — each shrunk
    /// [`DEFAULT_SHRINK_ROUNDS`] round at the box and exported. No sextic class: its SDPs
    /// take tens of seconds each.
    ///
    /// The steps are wider than the frontier's: a band β = 0.15 (fewer, surer steps to a box
    /// the classes reach anyway), the richer classes' first step a tenth of the box's `M_σ`, a
    /// step floor of a hundredth of it (at most 0.005) so the quadratic hands over to the
    /// richer classes sooner; the shrink rounds sample a wide band (β = 0.5, trust region 0.2)
    /// so one round may move `{V ≤ 1}` by up to a quarter in `V`. No predictor: the dilated
    /// `V` reaches further in `M_σ` but ends looser at a box the classes reach anyway.
    pub fn certify() -> Self {
        let mut walk = SearchOptions::default();
        walk.sampler.beta = 0.15;
        walk.walk.min_step = StepFloor::Scaled {
            absolute: 0.001,
            of_target: 0.01,
            at_most: 0.005,
            of_seed: 0.25,
        };
        let mut richer = walk.clone();
        richer.walk.first_step = StepSize::OfTarget(0.1);
        let mut shrink = walk.clone();
        shrink.sampler.beta = 0.5;
        shrink.step.rho = 0.2;
        let shrink = Stage::Shrink(Shrink {
            rounds: DEFAULT_SHRINK_ROUNDS,
            until_bound: 0.0,
            options: shrink,
        });
        let branch = |basis: Basis, walk: Option<&SearchOptions>| Branch {
            basis,
            stages: walk
                .map(|o| Stage::Walk(o.clone()))
                .into_iter()
                .chain([shrink.clone()])
                .collect(),
            export: ExportWhen::AtTarget,
        };
        NonlinearPlan {
            target: Target::OfBox,
            start: Start::Seed {
                halvings: SEED_HALVINGS,
            },
            walk: vec![WalkClass {
                basis: Basis::Quadratic,
                options: walk.clone(),
            }],
            reserve_last: None,
            export_walk: false,
            branches: vec![
                branch(Basis::Quartic, Some(&richer)),
                branch(Basis::Trig, Some(&richer)),
                branch(Basis::Lifted, Some(&richer)),
                branch(Basis::Quadratic, None),
            ],
            budget: DEFAULT_BUDGET,
            time_limit: None,
            export: walk.verifier,
        }
    }

    /// [`NonlinearPlan::certify`] with `rounds` shrink rounds per branch (0: none — a richer
    /// branch then holds the quadratic's own `V` where the quadratic reached the box, and is
    /// reported as the same).
    pub fn certify_with_shrink(rounds: usize) -> Self {
        let mut plan = Self::certify();
        for b in &mut plan.branches {
            b.stages.retain_mut(|s| match s {
                Stage::Shrink(s) => {
                    s.rounds = rounds;
                    rounds > 0
                }
                Stage::Walk(_) => true,
            });
        }
        plan
    }

    /// `frontier --nonlinear` up to `up_to`: the walk quadratic → quartic → sextic with the
    /// default budget, the walk's last proven candidate exported.
    pub fn frontier(up_to: f64) -> Self {
        Self::frontier_with(up_to, Some(Basis::Quartic), Some(Basis::Sextic))
            .expect("the quartic then the sextic is a valid walk")
    }

    /// The frontier's walk: the quadratic, then `lift` (a basis that holds the quadratic's
    /// `V`: lifted or quartic) where it stalls, then `then` (only the sextic, after the
    /// quartic: its `z` begins with the quartic's) where that stalls in turn.
    ///
    /// The richer classes use the predictor (the previous `V` dilated linearly in `M_σ`:
    /// without it every quartic step on the (18) box beyond about 0.04 was refuted). The last
    /// class (the sextic) gets the options it was found to need where the quartic's flat top
    /// stalls: a wide band (β = 0.2, 2000 rays), trust region 0.1, margin 0.5 % of α, α factors
    /// 1 and 0.7, six counterexample rounds with two shells of points around each
    /// counterexample, outer guards at 1–1.6× the band's crossing with `V` growing outward
    /// there too, steps of 4.3 % of its start with a floor of half that (its SDPs are long:
    /// no series of ever smaller steps), and its proofs held to `verify`'s cell cap so its
    /// last proven candidate exports; the classes before it leave it
    /// `min(40, budget / 4)` solves.
    pub fn frontier_with(
        up_to: f64,
        lift: Option<Basis>,
        then: Option<Basis>,
    ) -> Result<Self, SearchError> {
        if then.is_some() && (then != Some(Basis::Sextic) || lift != Some(Basis::Quartic)) {
            return Err(SearchError::Plan {
                what: format!(
                    "class {} after {}",
                    then.map_or("none", |b| b.name()),
                    lift.map_or("the quadratic", |b| b.name())
                ),
                rule: "the sextic follows the quartic (the only class whose z begins with the previous class's)",
            });
        }
        let base = SearchOptions::default();
        let mut richer = base.clone();
        richer.step.predictor = 1.0;
        let mut walk = vec![WalkClass {
            basis: Basis::Quadratic,
            options: base.clone(),
        }];
        walk.extend(lift.map(|basis| WalkClass {
            basis,
            options: richer.clone(),
        }));
        walk.extend(then.map(|basis| {
            let mut o = richer.clone();
            o.step.rho = 0.1;
            o.step.alpha_factors = vec![1.0, 0.7];
            o.step.margin = 0.005;
            o.walk.first_step = StepSize::OfStart(0.043);
            o.walk.min_step = StepFloor::OfFirstStep(0.5);
            o.sampler.beta = 0.2;
            o.sampler.rays = 2000;
            o.step.cex_rounds = 6;
            o.sampler.cex_shells = 2;
            o.sampler.outer_guard_factors = vec![1.0, 1.1, 1.2, 1.35, 1.6];
            o.step.guards = Guards::BandAndOutward;
            o.verifier.max_cells = o.verifier.max_cells.min(MAX_VERIFY_CELLS);
            WalkClass { basis, options: o }
        }));
        let plan = NonlinearPlan {
            target: Target::UpTo(up_to),
            start: Start::Seed {
                halvings: SEED_HALVINGS,
            },
            reserve_last: then.map(|_| Reserve {
                most: 40,
                divisor: 4,
            }),
            walk,
            export_walk: true,
            branches: Vec::new(),
            budget: DEFAULT_BUDGET,
            time_limit: None,
            export: base.verifier,
        };
        Ok(plan)
    }

    /// `tune --nonlinear` at one gain point: the frontier's walk up to `up_to` without the
    /// sextic (its SDPs take tens of seconds: too long per gain point), with `budget` solves;
    /// `export` writes the walk's last proven candidate.
    pub fn tune(up_to: f64, lift: Option<Basis>, budget: usize, export: bool) -> Self {
        let mut plan = Self::frontier_with(up_to, None, None).expect("the quadratic alone");
        if let Some(basis) = lift {
            let mut o = SearchOptions::default();
            o.step.predictor = 1.0;
            plan.walk.push(WalkClass { basis, options: o });
        }
        plan.budget = budget;
        plan.export_walk = export;
        plan
    }

    /// Continues `candidate` (proven first) in its own basis towards `up_to` with `options`:
    /// the plan of a search that resumes from a certificate.
    pub fn resume(candidate: ShellCandidate, up_to: f64, options: SearchOptions) -> Self {
        NonlinearPlan {
            target: Target::UpTo(up_to),
            walk: vec![WalkClass {
                basis: candidate.basis,
                options: options.clone(),
            }],
            start: Start::Candidate(Box::new(candidate)),
            reserve_last: None,
            export_walk: true,
            branches: Vec::new(),
            budget: DEFAULT_BUDGET,
            time_limit: None,
            export: options.verifier,
        }
    }

    /// The target `M_σ` for a box whose own is `box_m_sigma`.
    pub fn target_m_sigma(&self, box_m_sigma: f64) -> f64 {
        match self.target {
            Target::OfBox => box_m_sigma,
            Target::UpTo(m) => m,
        }
    }

    /// Checks every rule of the plan and of each stage's options (the only place they are
    /// checked).
    pub fn validate(&self) -> Result<(), SearchError> {
        let option = |ok: bool, name, value: f64, rule| {
            if ok {
                Ok(())
            } else {
                Err(SearchError::Option { name, value, rule })
            }
        };
        option(
            self.budget >= 1,
            "budget",
            self.budget as f64,
            "budget >= 1",
        )?;
        if let Target::UpTo(m) = self.target {
            option(
                m.is_finite() && m > 0.0,
                "target",
                m,
                "target > 0 and finite",
            )?;
        }
        if let Some(t) = self.time_limit {
            option(
                t > Duration::ZERO,
                "time_limit",
                t.as_secs_f64(),
                "time limit > 0",
            )?;
        }
        let Some(first) = self.walk.first() else {
            return Err(SearchError::Plan {
                what: "walk".into(),
                rule: "at least one class",
            });
        };
        let mut prev = match &self.start {
            Start::Seed { .. } => Basis::Quadratic,
            Start::Candidate(c) => {
                c.validate()?;
                c.basis
            }
        };
        if !can_lift(prev, first.basis) {
            return Err(SearchError::Plan {
                what: format!(
                    "first class {} from a {} start",
                    first.basis.name(),
                    prev.name()
                ),
                rule: "the start's V must be a function of the first class's basis",
            });
        }
        for (k, class) in self.walk.iter().enumerate() {
            class.options.validate()?;
            if k > 0 && (class.basis == prev || !can_lift(prev, class.basis)) {
                return Err(SearchError::Plan {
                    what: format!("class {} after {}", class.basis.name(), prev.name()),
                    rule: "each class is richer and holds the previous class's V (quadratic → lifted, quartic or sextic; quartic → sextic)",
                });
            }
            prev = class.basis;
        }
        for b in &self.branches {
            for stage in &b.stages {
                match stage {
                    Stage::Walk(o) => o.validate()?,
                    Stage::Shrink(s) => {
                        option(
                            s.rounds >= 1,
                            "shrink.rounds",
                            s.rounds as f64,
                            "rounds >= 1 (no shrink: no stage)",
                        )?;
                        option(
                            s.until_bound.is_finite() && s.until_bound >= 0.0,
                            "shrink.until_bound",
                            s.until_bound,
                            "until_bound >= 0 and finite",
                        )?;
                        s.options.validate()?;
                    }
                }
            }
        }
        option(
            self.export.max_cells >= 1,
            "export.max_cells",
            self.export.max_cells as f64,
            "max_cells >= 1",
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_presets_are_valid_and_bad_plans_are_refused_by_rule() {
        NonlinearPlan::certify().validate().unwrap();
        NonlinearPlan::certify_with_shrink(0).validate().unwrap();
        NonlinearPlan::frontier(0.2).validate().unwrap();
        NonlinearPlan::tune(0.2, Some(Basis::Lifted), 12, false)
            .validate()
            .unwrap();
        let e = NonlinearPlan::frontier_with(0.2, Some(Basis::Lifted), Some(Basis::Sextic))
            .unwrap_err();
        assert!(
            e.to_string().contains("the sextic follows the quartic"),
            "{e}"
        );
        let mut p = NonlinearPlan::frontier(0.2);
        p.budget = 0;
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "budget = 0 violates the rule budget >= 1"
        );
        let mut p = NonlinearPlan::frontier(0.2);
        p.walk.swap(1, 2); // sextic before quartic: the quartic does not hold the sextic's V
        assert!(matches!(p.validate(), Err(SearchError::Plan { .. })));
        let mut p = NonlinearPlan::frontier(f64::NAN);
        assert!(matches!(
            p.validate(),
            Err(SearchError::Option { name: "target", .. })
        ));
        p.target = Target::UpTo(0.1);
        p.walk[0].options.sampler.beta = 2.0;
        assert!(matches!(
            p.validate(),
            Err(SearchError::Option {
                name: "sampler.beta",
                ..
            })
        ));
        let mut p = NonlinearPlan::certify();
        p.walk[0].basis = Basis::Trig; // no trig V holds the E1 seed
        assert!(matches!(p.validate(), Err(SearchError::Plan { .. })));
    }

    #[test]
    fn the_certify_preset_keeps_the_shrink_rounds_it_is_given() {
        let p = NonlinearPlan::certify_with_shrink(3);
        assert!(p.branches.iter().all(|b| b
            .stages
            .iter()
            .any(|s| matches!(s, Stage::Shrink(s) if s.rounds == 3))));
        let names: Vec<_> = p.branches.iter().map(|b| b.basis.name()).collect();
        assert_eq!(names, ["quartic", "trig", "lifted", "quadratic"]);
        assert!(NonlinearPlan::certify_with_shrink(0)
            .branches
            .iter()
            .all(|b| !b.shrinks()));
    }
}
