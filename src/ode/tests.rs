//! Behaviour tests of the integrator.
