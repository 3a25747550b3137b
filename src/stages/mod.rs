//! The pipeline's stages: each a function from typed inputs to typed outputs. Only
//! [`crate::pipeline`] reads and writes their checkpoints.

pub mod generate;
pub mod neighbors;
pub mod creep;
pub mod preload;
