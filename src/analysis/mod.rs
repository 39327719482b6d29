//! analysis (being written).
