//! lmi (being written).
