//! The search's error: bad input or a breakdown that is not an outcome. An infeasible or
//! failed SDP is not an error (it is a step's record and the step is retried smaller); "none
//! found" is a [`super::StopReason`], never an `Err`.

use thiserror::Error;

use crate::certificate::basis::{Basis, ShellError};
use crate::certificate::error::CertificateError;
use crate::lmi::LmiError;
use crate::model::ModelError;

/// Bad input to the search, or a breakdown below it.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SearchError {
    /// An option of a stage breaks its rule.
    #[error("{name} = {value} violates the rule {rule}")]
    Option {
        /// The option (its path in [`super::SearchOptions`] or [`super::NonlinearPlan`]).
        name: &'static str,
        /// Its value.
        value: f64,
        /// The rule.
        rule: &'static str,
    },
    /// A plan whose stages do not fit together (e.g. a lift no candidate can make).
    #[error("the plan's {what} violates the rule {rule}")]
    Plan {
        /// The part of the plan.
        what: String,
        /// The rule.
        rule: &'static str,
    },
    /// A candidate cannot be written in another basis (the same `V` has no form there).
    #[error("cannot lift a {} candidate into the {} basis", .from.name(), .to.name())]
    Lift {
        /// The candidate's basis.
        from: Basis,
        /// The basis asked for.
        to: Basis,
    },
    /// The box (or a box with a trial `M_σ`) is not a parameter box.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A candidate is malformed (wrong size, not symmetric, a non-finite number).
    #[error(transparent)]
    Candidate(#[from] ShellError),
    /// The E1 ellipsoid search of the seed refused its input.
    #[error(transparent)]
    Seed(#[from] CertificateError),
    /// The step SDP was malformed (a bug) or Clarabel could not be set up.
    #[error(transparent)]
    Lmi(#[from] LmiError),
}
