//! The search for shell certificates `V = z(e)ᵀ P z(e)` on the true (nonlinear) dynamics
//! (`docs/math.md §9`): [`certify_nonlinear`] runs a [`NonlinearPlan`].
//!
//! What a shell certificate claims, its bases and the rigorous verifier live below this
//! search ([`crate::certificate::basis`], [`crate::certificate::bnb`]); the search only
//! proposes, and keeps what the verifier proved.
//!
//! # Why a homotopy
//!
//! An SDP fitted to samples of a shell that it is free to move fits the samples and gets steep
//! between them; the shell moves, counterexamples chase it. Here the shell cannot move far:
//! each step starts from a candidate that is already **proven** (for a box Θ) and solves the
//! step SDP (`step_sdp.rs`) on samples of that candidate's extended shell (`sampler.rs`)
//! inside a trust region, and hands the result to the verifier; its counterexamples join the
//! samples (`step.rs`). The loops (`continuation.rs`) grow `M_σ` step by step, or shrink the bound at
//! fixed Θ. The start is the E1 invariant ellipsoid of the box, proven again by the shell
//! verifier ([`seed`]); a class that stalls hands its `V`, written in a richer basis
//! ([`transform`]), to the next.
//!
//! # Files
//!
//! * [`plan`] — what to run, as data, and the presets of the commands;
//! * [`driver`] — the one driver, [`certify_nonlinear`];
//! * [`options`] — the options of a stage, nested by what they steer;
//! * [`outcome`], [`record`] — what it gives and reports (typed, never text to parse);
//! * [`seed`], [`transform`], [`bound`] and the crate-internal `sampler`, `step_sdp`,
//!   `step`, `continuation` — the pieces of the search;
//! * [`export`](mod@export) — a proven candidate written as a `"method": "shell"` certificate
//!   and re-checked by `verify`;
//! * [`error`] — bad input and breakdowns.

pub mod bound;
pub(crate) mod continuation;
pub mod driver;
pub mod error;
pub mod export;
pub mod options;
pub mod outcome;
pub mod plan;
pub mod record;
pub(crate) mod sampler;
pub mod seed;
pub(crate) mod step;
pub(crate) mod step_sdp;
pub mod transform;

pub use driver::{certify_nonlinear, check_box};
pub use error::SearchError;
pub use export::{export, NotExported, ShellExport};
pub use options::{
    Guards, RayOrigin, RowSelection, SamplerOptions, SearchOptions, StepFloor, StepOptions,
    StepSize, WalkOptions,
};
pub use outcome::{
    BranchOutcome, BranchStatus, ExportFailure, NonlinearOutcome, Proven, StageKind, StageReport,
    StopReason, WalkReport, WalkStatus,
};
pub use plan::{
    Branch, ExportWhen, NonlinearPlan, Reserve, Shrink, Stage, Start, Target, WalkClass,
    DEFAULT_BUDGET, DEFAULT_SHRINK_ROUNDS, SEED_HALVINGS,
};
pub use record::{Checked, Event, Line, SdpResult, StepRecord};

#[cfg(test)]
mod tests;
