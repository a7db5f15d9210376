//! The water touching the world: where its surface is (queries), things
//! that float on it and push it.

pub mod floater;
pub mod query;
pub mod surface;
pub mod wake;
