//! File formats: the HDF5 checkpoints of schema `mpscreep/1` ([`hdf5`]) and the ParaView
//! output `results.vtkhdf` ([`vtkhdf`]).

pub mod hdf5;
pub mod vtkhdf;
