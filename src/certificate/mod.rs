//! Certificates: what they assert, their files, and their exact verification (DESIGN.md §6).
pub mod exact;
