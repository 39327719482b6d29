//! Certificates: how they are found, what they claim, how they are written and how they
//! are checked exactly.
//!
//! * [`lemma1`] — the Lemma 1 search (existence SDP, κ search, back-off, self-check);
//! * [`ellipsoid`] — invariant attracting ellipsoids (α search, back-off, self-check);
//! * [`nonlinear`] — the E1 searches: self-consistent domains for ellipsoids, Lemma 1's best
//!   radius;
//! * [`golden`] — the golden-section search they share;
//! * [`file`](mod@file) — the JSON format (`slipcert-certificate/2`, reads `/1`);
//! * [`verify`] — the exact re-check used by `slipcert verify` and by every export;
//! * [`shell`] — `V = z(e)ᵀPz(e)` on the true dynamics: bases and the branch-and-bound
//!   verifier (issue 8);
//! * [`exact`] — exact rational arithmetic (LDLᵀ definiteness, sound square roots and
//!   trigonometric bounds).

pub mod ellipsoid;
pub mod exact;
pub mod file;
pub mod golden;
pub mod lemma1;
pub mod nonlinear;
pub mod shell;
pub mod verify;

pub use file::Certificate;
pub use lemma1::{certify, Lemma1Config, Lemma1Outcome};
pub use verify::{verify_certificate, VerifyReport};
