//! # mpscreep-core: the numerical core of mpscreep
//!
//! The method of Chikazawa et al., "A particle method for elastic and creep analysis"
//! (SMiRT18, 2005): particles instead of a mesh, elastic interactions that act like normal and
//! shear springs, and creep as the Blackburn curve split into two hardening units and one
//! steady unit, marched in time by the initial-strain method.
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
//! | creep | [`stages::creep`] | `creep.h5` |
//!
//! ## Notation (fixed for the whole code base)
//! | symbol | meaning |
//! |---|---|
//! | $i, j$ | a particle and one of its neighbours |
//! | $\mathbf{x}_i$ | reference position (m); neighbours are found once, in the reference configuration |
//! | $\mathbf{r}_{ij} = \mathbf{x}_j - \mathbf{x}_i$, $r_{ij} = \lvert\mathbf{r}_{ij}\rvert$ | pair vector and distance |
//! | $\mathbf{t}_{ij} = \mathbf{r}_{ij}/r_{ij}$, $\mathbf{s}_{ij} = (-t_y, t_x)$ | unit vectors along and across the pair |
//! | $w_{ij} = r_e/r_{ij} - 1$ for $0 < r_{ij} < r_e$ | the MPS weight, $r_e$ the kernel radius |
//! | $l_0$ | lattice spacing |
//! | $n^0 = \sum_j w_{ij}$ on the ideal lattice | number density |
//! | $\lambda^0 = \sum_j r_{ij}^2 w_{ij} / \sum_j w_{ij}$ on the ideal lattice | Laplacian constant |
//! | $d = 2$ | dimension |
//! | $\mathbf{U} = (u, v)$, $R = \partial_x v - \partial_y u$, $D = \partial_x u + \partial_y v$ | displacement, rotation, divergence |
//! | $V_i$ | particle volume = area × thickness (m³) |
//!
//! Units: length m, stress MPa, force MN, time h, temperature °C. Tensors are stored as
//! `[xx, yy, xy]` tensor components.

// Numerical kernels index several arrays with one loop variable, and `!(x > 0.0)` is the
// NaN-safe test used on purpose (NaN fails every comparison).
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod amg;
pub mod boundary;
pub mod cells;
pub mod conforming;
pub mod error;
pub mod fields;
pub mod generate;
pub mod geometry;
pub mod integrate;
pub mod kernel;
pub mod march;
pub mod material;
pub mod math;
pub mod neighbors;
pub mod operators;
pub mod particles;
pub mod preload;
pub mod problem;
pub mod recovery;
pub mod schedule;
pub mod schemes;
pub mod solve;
pub mod system;
pub mod voronoi;

pub use error::{Error, Result};
