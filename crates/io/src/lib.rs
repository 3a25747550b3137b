//! # mpscreep-io: the file formats of mpscreep
//!
//! The HDF5 stage files and restart checkpoints (schema `mpscreep/1`, docs/file-format.md), the
//! ParaView file `results.vtkhdf`, and `inspect`/`verify` of a file. Every file is written
//! through one atomic writer ([`hdf5::atomic_write`]: temporary name, fsync, rename, directory
//! fsync). Depends on the numerical core for the types it stores, never on the application.

pub mod error;
pub mod hdf5;
pub mod vtkhdf;

pub use error::{Error, Result};
