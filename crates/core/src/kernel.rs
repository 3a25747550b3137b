//! The MPS weight and the constants of the ideal lattice.
//!
//! $$ w(r) = \frac{r_e}{r} - 1 \quad (0 < r < r_e), \qquad w(r) = 0 \text{ otherwise}, $$
//! $$ n^0 = \sum_{j \ne 0} w(r_{0j}), \qquad \lambda^0 = \frac{\sum_j r_{0j}^2\, w(r_{0j})}{\sum_j w(r_{0j})} $$
//! over the ideal lattice (lattice sums, not integrals).

use serde::Serialize;

/// The MPS weight w(r) for kernel radius `re`.
#[inline]
pub fn weight(r: f64, re: f64) -> f64 {
    if r > 0.0 && r < re {
        re / r - 1.0
    } else {
        0.0
    }
}

/// Constants of the ideal lattice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeConstants {
    /// Number of neighbours of an interior particle.
    pub neighbours: usize,
    /// n0 (dimensionless).
    pub n0: f64,
    /// λ0 (m², for the spacing given).
    pub lambda0: f64,
}

/// The offsets of lattice points (in units of l0) of the ideal lattice within `radius`
/// (units of l0) of the origin, origin excluded, in a fixed order.
pub fn lattice_offsets(lattice: Lattice, radius: f64) -> Vec<[f64; 2]> {
    let m = radius.ceil() as i64 + 2;
    let mut out = Vec::new();
    for j in -m..=m {
        for i in -m..=m {
            if i == 0 && j == 0 {
                continue;
            }
            let p = match lattice {
                Lattice::Square => [i as f64, j as f64],
                Lattice::Hex => [i as f64 + 0.5 * j as f64, j as f64 * 3f64.sqrt() / 2.0],
            };
            let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
            if r < radius {
                out.push(p);
            }
        }
    }
    out
}

/// n0 and λ0 for a lattice of spacing `l0` and kernel radius `radius · l0`.
pub fn lattice_constants(lattice: Lattice, radius: f64, l0: f64) -> LatticeConstants {
    let pts = lattice_offsets(lattice, radius);
    let (mut n0, mut m2) = (0.0, 0.0);
    for p in &pts {
        let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let w = weight(r, radius);
        n0 += w;
        m2 += r * r * w;
    }
    LatticeConstants { neighbours: pts.len(), n0, lambda0: m2 / n0 * l0 * l0 }
}

/// Cell area of the lattice (m²): l0² (square) or √3/2 l0² (hex).
pub fn cell_area(lattice: Lattice, l0: f64) -> f64 {
    match lattice {
        Lattice::Square => l0 * l0,
        Lattice::Hex => 3f64.sqrt() / 2.0 * l0 * l0,
    }
}

/// Distance between lattice rows (m): l0 (square) or √3/2 l0 (hex).
pub fn row_spacing(lattice: Lattice, l0: f64) -> f64 {
    match lattice {
        Lattice::Square => l0,
        Lattice::Hex => 3f64.sqrt() / 2.0 * l0,
    }
}

/// The discretisation of the Navier operator (physics.md §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum SchemeKind {
    /// The paper's operators as reconstructed: λ0 Laplacian, d/n0 divergence and rotation.
    Paper,
    /// r² Laplacian, corrected divergence and rotation, deficit traction (default).
    Consistent,
    /// Energy form: corrected deformation gradient plus a pair stabilisation (symmetric).
    Variational,
    /// Least squares on a quadratic Taylor basis (Tamai & Koshizuka 2014): strong-form
    /// Navier rows, traction rows on free and loaded surfaces; second order.
    Lsmps,
    /// Symmetric Galerkin on the clipped Voronoi cells with the lifted gradient of the
    /// quadratic fit: second order and symmetric (issue 13).
    Lifted,
}

impl SchemeKind {
    pub fn name(self) -> &'static str {
        match self {
            SchemeKind::Paper => "paper",
            SchemeKind::Consistent => "consistent",
            SchemeKind::Variational => "variational",
            SchemeKind::Lsmps => "lsmps",
            SchemeKind::Lifted => "lifted",
        }
    }

    /// Every scheme, in the order of the documentation.
    pub const ALL: [SchemeKind; 5] =
        [SchemeKind::Paper, SchemeKind::Consistent, SchemeKind::Variational, SchemeKind::Lsmps, SchemeKind::Lifted];

    /// The scheme of a name (`paper`, `consistent`, `variational`, `lsmps`, `lifted`).
    pub fn from_name(name: &str) -> Option<SchemeKind> {
        SchemeKind::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// Validated `kernel` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KernelSpec {
    /// r_e / l0, in (1, 6]; default the scheme's (`schemes::SchemeInfo::default_radius`: 2.1, 3.1 for `lsmps`).
    pub radius: f64,
    pub scheme: SchemeKind,
    /// Pair stabilisation factor α of the `variational` scheme, in [0, 100]; default 1.
    pub stabilization: f64,
}

/// Lattice of the particle arrangement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Lattice {
    /// Square lattice, spacing l0, cell area l0².
    Square,
    /// Hexagonal (triangular) lattice, rows √3/2·l0 apart, cell area √3/2·l0².
    Hex,
}
