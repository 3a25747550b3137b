//! File formats: the HDF5 checkpoints of schema `mpscreep/1` ([`hdf5`]).

pub mod hdf5;
