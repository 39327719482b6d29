//! Analyses built on certificates and simulations: admissibility frontiers.

pub mod frontier;
