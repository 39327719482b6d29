//! Certificates: how they are found, what they claim, how they are written and how they
//! are checked exactly. In floors, each importing only the floors below it (checked by
//! `tests/cli/architecture.rs`):
//!
//! 1. the claim's vocabulary: [`basis`] (the bases `z(e)` of shell certificates, `V`, its
//!    derivatives, the candidate type), [`rays`] (f64 rays through sublevel sets: proposals),
//!    [`error`], `golden` (the golden-section search the κ, α and radius searches share);
//! 2. [`format`](mod@format) — the JSON format (`slipcert-certificate/2`, reads `/1`) — and
//!    [`bnb`], the rigorous branch-and-bound verifier of shell claims;
//! 3. [`verify`] — the exact re-check used by `slipcert verify` and by every export (its
//!    arithmetic is [`crate::exact`]) — and [`guarantee`], the f64 view of what a certificate
//!    promises;
//! 4. the searches on polytopic models: [`lemma1`] (existence SDP, the one-shot ρ SDP, the E1
//!    best radius, and the exactly checked proof that none exists) and [`ellipsoid`]
//!    (invariant attracting ellipsoids);
//! 5. [`shell`] — the search on the true dynamics (seeded by the E1 ellipsoid).

pub mod basis;
pub mod bnb;
pub mod ellipsoid;
pub mod error;
pub mod format;
pub(crate) mod golden;
pub mod guarantee;
pub mod lemma1;
pub mod rays;
pub mod shell;
pub mod verify;

pub use error::CertificateError;
pub use format::Certificate;
pub use guarantee::{Basin, Guarantee, Lyapunov};
pub use lemma1::{certify, Lemma1Config, Lemma1Domain, Lemma1Outcome};
pub use verify::VerifyReport;
