//! The one integration-test binary: drives the real `slipcert` executable.

mod certify;
mod common;
mod falsify;
mod paper;
mod simulate;
