//! Simulation of the robot under lateral slip (docs/math.md §7).
//!
//! Six states, `y = (x_ref, y_ref, θ_ref, x, y, θ)`: the reference unicycle (3) and the robot
//! with lateral slip (2), `ẋ = v_x (cos θ − σ sin θ)`, `ẏ = v_x (sin θ + σ cos θ)`, `θ̇ = ω`,
//! driven by the Fierro–Lewis law (7) on the error (5) (`e3 = θ_ref − θ`, *not* wrapped).
//!
//! - [`reference`](mod@reference): the reference inputs `(v_ref, ω_ref)(t)` — the paper's (18),
//!   constant, a table, seeded random pieces.
//! - [`slip`]: the slip `σ` — constant, the paper's sinc, sinusoid, bang-bang, seeded random,
//!   zero-order-hold state feedback (e.g. the worst case for a quadratic), custom closure.
//! - [`robot`]: the right-hand side and the error map.
//! - [`driver`]: the one segment driver (breakpoints, observer, caller-owned integrator) that
//!   every simulation runs on — [`simulate`] here, the falsifier in `analysis`.
//! - [`scenario`]: the paper's simulations I–V (Table 1) and the validated [`SimConfig`].
//! - [`run`]: [`simulate`], sampling, window statistics and divergence detection.

pub mod driver;
pub mod reference;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod slip;

pub use driver::{DriveEnd, DriveOutcome, Driver, Observation, Observer, Segmenting};
pub use reference::{ReferenceProfile, TableProfile};
pub use robot::{posture_error, postures_for_error, RobotSystem};
pub use run::{simulate, Divergence, Sample, Sampling, SimResult, WindowStats};
pub use scenario::{Scenario, SimConfig};
pub use slip::{FeedbackLaw, Quadratic, SincConvention, SlipProfile, SlipState};

use thiserror::Error;

/// Bad simulation input, or an integration that could not be carried out. Every message names
/// the value and the rule it breaks. (A diverging robot is an *outcome*, not an error: see
/// [`SimResult::diverged`].)
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A number that must be finite is NaN or infinite.
    #[error("{name} = {} is not a finite number", crate::model::Num(*.value))]
    NotFinite {
        /// What the number is.
        name: String,
        /// Its value.
        value: f64,
    },
    /// A value outside its admissible range.
    #[error("{name} = {} violates the rule {rule}", crate::model::Num(*.value))]
    OutOfRange {
        /// What the value is.
        name: String,
        /// Its value.
        value: f64,
        /// The rule, e.g. `t_end > 0`.
        rule: &'static str,
    },
    /// A scenario name that is not one of the paper's I–V.
    #[error("unknown scenario {0:?}: expected one of I, II, III, IV, V")]
    UnknownScenario(String),
    /// A reference table (CSV) that cannot be used.
    #[error("reference table line {line}: {message}")]
    Table {
        /// 1-based line number in the file (0 when the table as a whole is at fault).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A gain was rejected by the model.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// The integrator refused its options or gave up.
    #[error("integration failed: {0}")]
    Ode(#[from] crate::ode::OdeError),
}

pub(crate) fn check_finite(name: &str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::NotFinite {
            name: name.to_string(),
            value,
        })
    }
}

pub(crate) fn check_rule(
    name: &str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<f64, SimError> {
    check_finite(name, value)?;
    if ok {
        Ok(value)
    } else {
        Err(SimError::OutOfRange {
            name: name.to_string(),
            value,
            rule,
        })
    }
}
