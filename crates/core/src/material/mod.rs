//! Material laws: the creep laws ([`creep`]) and the elastic constants.
//!
//! Units: stress MPa, time h, temperature °C (K inside the Arrhenius terms), strains as
//! fractions.

use serde::Serialize;

use creep::CreepSpec;

pub mod creep;

/// Plane stress (σ_zz = 0) or plane strain (ε_zz = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Hash)]
#[serde(rename_all = "lowercase")]
pub enum PlaneMode {
    Stress,
    Strain,
}

/// Validated `material` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Material {
    pub plane: PlaneMode,
    /// Young's modulus E (MPa), > 0.
    #[serde(rename = "E")]
    pub e: f64,
    /// Poisson's ratio ν, in (−1, 0.5).
    pub nu: f64,
    /// Thickness (m), > 0; default 1.
    pub thickness: f64,
    /// Temperature (°C), in (−273.15, 2000]; required with a creep law.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temperature: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub creep: Option<CreepSpec>,
}

pub mod elastic;
