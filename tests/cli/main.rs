//! The one integration-test binary: drives the real `slipcert` executable, and holds the
//! library tests that need several layers at once (`table2`: simulation and analysis;
//! `ellipsoid`: certificates against equilibria and simulations).

mod architecture;
mod certify;
mod common;
mod ellipsoid;
mod falsify;
mod frontier;
mod paper;
mod shell;
mod simulate;
mod table2;
