//! The one integration-test binary: drives the real `slipcert` executable, and holds the
//! library tests that need several layers at once (`table2`: simulation and analysis;
//! `ellipsoid`: certificates against equilibria and simulations).

mod architecture;
mod certify;
mod common;
mod determinism;
mod ellipsoid;
mod falsify;
mod falsify_box;
mod frontier;
mod frontier_map;
mod hostile;
mod paper;
mod shard;
mod shell;
mod simulate;
mod stability;
mod table2;
mod tune;
