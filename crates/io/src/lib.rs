//! # mpscreep-io: the file formats of mpscreep
//!
//! The HDF5 stage files and restart checkpoints (schema `mpscreep/1`, docs/file-format.md), the
//! ParaView file `results.vtkhdf`, and `inspect`/`verify` of a file. Every file of the workspace
//! is written through one atomic writer ([`atomic`]: temporary name, fsync, rename, directory
//! fsync; [`hdf5::atomic_write`] for HDF5 files, [`atomic::write_file`] for plain files).
//! Depends on the numerical core for the types it stores, never on the application.

pub mod atomic;
pub mod error;
pub mod hdf5;
pub mod summary;
pub mod text;
pub mod vtkhdf;

pub use error::{Error, Result};
