//! embedding (being written).
