//! The particle set (structure of arrays), as written to `particles.h5`.

use serde::Serialize;

use crate::geometry::Shape;
use crate::kernel::Lattice;
use crate::math::{Mat2, Vec2};

/// What a particle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Kind {
    /// A particle of the body: its displacement is unknown (possibly with a roller constraint).
    Free = 0,
    /// A ghost (or region) particle with a prescribed displacement.
    Fixed = 1,
    /// A mirror image of a body particle across a symmetry plane.
    Mirror = 2,
}

impl Kind {
    pub fn from_u8(k: u8) -> Option<Kind> {
        match k {
            0 => Some(Kind::Free),
            1 => Some(Kind::Fixed),
            2 => Some(Kind::Mirror),
            _ => None,
        }
    }
}

/// Particles in the reference configuration.
///
/// For every particle `p`: `U_p = reflection[p] · U_{partner[p]}` for mirrors, and the
/// identity otherwise (`partner[p] = p`). A body particle that lies on a symmetry plane has
/// the plane's unit normal in `roller[p]` (its normal displacement is zero); all other
/// particles have `[0, 0]` there.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleSet {
    /// Reference positions x_i (m).
    pub position: Vec<Vec2>,
    /// Volumes V_i = area × thickness (m³).
    pub volume: Vec<f64>,
    /// Group bitmask: bit k set when the particle belongs to group `group_names[k]`.
    pub groups: Vec<u32>,
    pub group_names: Vec<String>,
    pub kind: Vec<Kind>,
    /// The body particle a mirror particle images (`p` itself for the others).
    pub partner: Vec<u32>,
    /// The 2×2 map from the partner's displacement to this particle's (identity for non-mirrors).
    pub reflection: Vec<Mat2>,
    /// Unit normal of a symmetry plane the particle lies on, or `[0, 0]`.
    pub roller: Vec<Vec2>,
    /// Outward unit normal of a boundary-conforming particle on the boundary (layer 0 of
    /// `particles.boundary_layers`), `[0, 0]` for all others.
    pub normal: Vec<Vec2>,
    /// Lattice spacing l0 (m).
    pub spacing: f64,
    pub lattice: Lattice,
}

impl ParticleSet {
    pub fn len(&self) -> usize {
        self.position.len()
    }
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
    /// Index of a group by name.
    pub fn group_bit(&self, name: &str) -> Option<u32> {
        self.group_names.iter().position(|g| g == name).map(|k| 1u32 << k)
    }
    /// Number of particles of each kind: (free, fixed, mirror).
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for k in &self.kind {
            match k {
                Kind::Free => c.0 += 1,
                Kind::Fixed => c.1 += 1,
                Kind::Mirror => c.2 += 1,
            }
        }
        c
    }
}

/// A named group of particles: those of the body inside `region`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Group {
    pub name: String,
    pub region: Shape,
}

/// Validated `particles` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParticleSpec {
    /// Lattice spacing l0 (m), > 0.
    pub spacing: f64,
    pub lattice: Lattice,
    /// Random displacement of interior particles, as a fraction of l0, in [0, 0.45).
    pub jitter: f64,
    /// Seed of the jitter's random numbers.
    pub seed: u64,
    /// A lattice point (m); by default the lattice is cell-centred in the bounding box, or has
    /// a point on the bounding box's lower-left corner with boundary-conforming layers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub anchor: Option<[f64; 2]>,
    /// Layers of boundary-conforming particles on the free and loaded boundary, 0 (none: the
    /// lattice clipped to the geometry) to 4 ([`crate::conforming`]); with layers, volumes come
    /// from a Voronoi partition clipped to the geometry ([`crate::voronoi`]).
    #[serde(skip_serializing_if = "is_zero")]
    pub boundary_layers: u32,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<Group>,
}

fn is_zero(k: &u32) -> bool {
    *k == 0
}
