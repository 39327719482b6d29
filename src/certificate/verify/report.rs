//! What a verification returns: every check in order ([`VerifyReport`]), or why the question
//! could not be asked ([`VerifyError`]).

use thiserror::Error;

use crate::model::InvalidValue;

/// One checked claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What was checked, e.g. `vertex 3 LMI: A_3ᵀP + PA_3 ⪯ −c3 I`.
    pub claim: String,
    /// Whether it holds exactly.
    pub passed: bool,
    /// The exact margin or, for a failure, by how much it fails.
    pub detail: String,
}

/// The outcome of a verification: every check, in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VerifyReport {
    /// All checks performed.
    pub checks: Vec<Check>,
    /// Eigenvalue brackets computed so far (at most [`super::MAX_BRACKETS`] per certificate).
    pub(super) brackets: u32,
}

impl VerifyReport {
    /// True when every check passed.
    pub fn is_valid(&self) -> bool {
        !self.checks.is_empty() && self.checks.iter().all(|c| c.passed)
    }

    /// The failed checks.
    pub fn failures(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| !c.passed)
    }

    /// `claim: detail` of the first failed check.
    pub fn first_failure(&self) -> Option<String> {
        self.failures()
            .next()
            .map(|c| format!("{}: {}", c.claim, c.detail))
    }

    pub(super) fn push(
        &mut self,
        claim: impl Into<String>,
        passed: bool,
        detail: impl Into<String>,
    ) {
        self.checks.push(Check {
            claim: claim.into(),
            passed,
            detail: detail.into(),
        });
    }
}

/// A certificate whose inputs are malformed (not a failed claim: the question cannot be
/// asked). The CLI maps this to exit code 2.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum VerifyError {
    /// An input value breaks its rule (gains, box, a non-finite number).
    #[error("invalid certificate input: {0}")]
    Invalid(#[from] InvalidValue),
    /// The inputs do not fit together (e.g. an E1 certificate without its model).
    #[error("invalid certificate input: {0}")]
    Input(String),
}
