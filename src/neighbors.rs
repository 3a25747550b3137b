//! The neighbour table: a cell list built once in the reference configuration, stored as CSR.

use crate::config::SchemeKind;
use crate::math::Mat2;

/// Neighbours j of every particle i with 0 < r_ij < r_e, in increasing index order.
#[derive(Debug, Clone, PartialEq)]
pub struct NeighborTable {
    /// `index[offsets[i]..offsets[i+1]]` are the neighbours of i.
    pub offsets: Vec<u64>,
    pub index: Vec<u32>,
    /// Kernel radius r_e (m).
    pub re: f64,
    /// Number density n0 of the ideal lattice.
    pub n0: f64,
    /// λ0 = Σ r² w / Σ w over the ideal lattice (m²).
    pub lambda0: f64,
    /// The scheme the table was built for.
    pub scheme: SchemeKind,
    /// Inverse moment matrices M_i⁻¹ of the scheme's corrected gradient (empty for `paper`).
    pub minv: Vec<Mat2>,
}

impl NeighborTable {
    /// Neighbours of particle i.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.index[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Number of (directed) pairs.
    pub fn nnz(&self) -> usize {
        self.index.len()
    }
}
