//! The one error type of the certificate layer: input a search cannot take. Outcomes
//! (certified, proven impossible, not found, inconclusive) are values, never errors.

use thiserror::Error;

use crate::embedding::e1::E1Error;
use crate::lmi::LmiError;
use crate::model::InvalidValue;

/// Bad input to a certificate search, typed by the layer that refused it.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CertificateError {
    /// A setting or box value breaks its rule (e.g. `0 < beta < 1`).
    #[error(transparent)]
    Invalid(#[from] InvalidValue),
    /// The LMI layer rejected the problem (non-finite data, for example).
    #[error(transparent)]
    Lmi(#[from] LmiError),
    /// The E1 domain breaks a rule (e.g. a heading extent of π or more).
    #[error("domain: {0}")]
    Domain(#[from] E1Error),
}
