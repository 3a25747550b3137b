//! Per-particle result fields shared by the preload and creep stages.

use serde::Serialize;

use crate::math::{Sym2, Vec2};

/// The elastic (or creep-step) state of every particle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Fields {
    /// Displacement U (m).
    pub u: Vec<Vec2>,
    /// Rotation R = ∂v/∂x − ∂u/∂y.
    pub r: Vec<f64>,
    /// Divergence D = ∂u/∂x + ∂v/∂y.
    pub d: Vec<f64>,
    /// Total strain sym ∇U, `[xx, yy, xy]`.
    pub strain: Vec<Sym2>,
    /// Stress σ = C : (ε − ε_c), `[xx, yy, xy]` (MPa).
    pub stress: Vec<Sym2>,
    /// Out-of-plane stress σ_zz (MPa): zero in plane stress.
    pub stress_zz: Vec<f64>,
    /// Von Mises stress (MPa).
    pub von_mises: Vec<f64>,
}

/// Statistics of one linear solve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolverStats {
    /// `lu`, `cholesky`, `cg+amg`, `bicgstab+amg`, `bicgstab+ilu0`.
    pub method: String,
    /// Number of unknowns.
    pub dofs: usize,
    /// Non-zeros of the reduced matrix.
    pub nnz: usize,
    /// Wall times (s).
    pub assemble_seconds: f64,
    pub factor_seconds: f64,
    pub solve_seconds: f64,
    /// Iterations of an iterative solver (0 for a direct one).
    pub iterations: u64,
    /// Relative residual ‖K U − f‖ / ‖f‖ of the reduced system.
    pub residual: f64,
}

/// The three creep unit strains of every particle, `[xx, yy, xy]` tensor components
/// (ε_zz = −(ε_xx + ε_yy): creep is deviatoric).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CreepStrains {
    /// First hardening (Kelvin) unit.
    pub eps_c1: Vec<Sym2>,
    /// Second hardening (Kelvin) unit.
    pub eps_c2: Vec<Sym2>,
    /// Steady (Maxwell) unit.
    pub eps_c3: Vec<Sym2>,
}

impl CreepStrains {
    pub fn zeros(n: usize) -> Self {
        CreepStrains { eps_c1: vec![[0.0; 3]; n], eps_c2: vec![[0.0; 3]; n], eps_c3: vec![[0.0; 3]; n] }
    }
    /// Total creep strain of particle `i`.
    pub fn total(&self, i: usize) -> Sym2 {
        let (a, b, c) = (self.eps_c1[i], self.eps_c2[i], self.eps_c3[i]);
        [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]]
    }
}

/// A per-particle output field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Field {
    /// Displacement (m).
    U,
    /// Rotation ∂v/∂x − ∂u/∂y.
    R,
    /// Divergence ∂u/∂x + ∂v/∂y.
    D,
    /// Total strain (xx, yy, xy tensor components).
    #[serde(rename = "strain")]
    Strain,
    /// Stress (xx, yy, xy; MPa).
    #[serde(rename = "stress")]
    Stress,
    /// Von Mises stress (MPa), including σ_zz in plane strain.
    #[serde(rename = "von_mises")]
    VonMises,
    /// The three creep unit strains `eps_c1`, `eps_c2`, `eps_c3` (creep stage).
    #[serde(rename = "eps_c")]
    EpsC,
}

impl Field {
    pub const ALL: [Field; 7] = [Field::U, Field::R, Field::D, Field::Strain, Field::Stress, Field::VonMises, Field::EpsC];
    pub fn name(self) -> &'static str {
        match self {
            Field::U => "U",
            Field::R => "R",
            Field::D => "D",
            Field::Strain => "strain",
            Field::Stress => "stress",
            Field::VonMises => "von_mises",
            Field::EpsC => "eps_c",
        }
    }
}
