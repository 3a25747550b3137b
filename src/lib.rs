//! # mpscreep: elastic and creep analysis of plane structures with the MPS particle method
//!
//! The application layer of mpscreep: the scene file ([`config`]: raw structs validated into
//! the core's types), the four stages ([`stages`]), the driver that checkpoints them to HDF5
//! ([`pipeline`]), parameter studies ([`sweep`]), `mpscreep check` ([`report`]) and the typed
//! errors with their exit codes ([`error`]). The numerics are in [`mpscreep_core`] (it knows
//! no files and no scene: its notation is stated once in its crate documentation), the file
//! formats in [`mpscreep_io`]; docs/architecture.md draws the layers.
//!
//! ## The pipeline
//! Four stages, each a function from typed inputs to typed outputs ([`stages`]); only the
//! driver ([`pipeline`]) touches files, hashes, progress bars and logs:
//!
//! | stage | function | writes |
//! |---|---|---|
//! | generate | [`stages::generate::generate`] | `particles.h5` |
//! | neighbors | [`stages::neighbors::build`] | `neighbors.h5` |
//! | preload | [`stages::preload::preload`] | `preload.h5` |
//! | creep | [`stages::creep::march`] | `creep.h5` |

pub mod config;
pub mod error;
pub mod pipeline;
pub mod report;
pub mod stages;
pub mod sweep;

pub use error::{Error, Result};
