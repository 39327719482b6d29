//! Certificates: how they are found, what they claim, how they are written and how they
//! are checked exactly. Cut by method; no file imports a sibling that imports it back.
//!
//! * [`lemma1`] — Lemma 1 (existence SDP, κ search, back-off, the E1 best radius) and the
//!   exactly checked proof that no Lemma 1 certificate exists;
//! * [`ellipsoid`] — invariant attracting ellipsoids (α search, the E1 domain iteration,
//!   back-off);
//! * [`format`](mod@format) — the JSON format (`slipcert-certificate/2`, reads `/1`);
//! * [`verify`] — the exact re-check used by `slipcert verify` and by every export (its
//!   arithmetic is [`crate::exact`]);
//! * [`guarantee`] — the f64 view of what a certificate promises;
//! * [`error`] — the layer's error type;
//! * `golden` — the golden-section search the κ, α and radius searches share.
//! * [`shell`] — `V = z(e)ᵀPz(e)` on the true dynamics: bases and the branch-and-bound
//!   verifier;

pub mod basis;
pub mod bnb;
pub mod ellipsoid;
pub mod error;
pub mod format;
pub(crate) mod golden;
pub mod guarantee;
pub mod lemma1;
pub mod shell;
pub mod verify;

pub use error::CertificateError;
pub use format::Certificate;
pub use guarantee::{Basin, Guarantee, Lyapunov};
pub use lemma1::{certify, Lemma1Config, Lemma1Domain, Lemma1Outcome};
pub use verify::VerifyReport;
