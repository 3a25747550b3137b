//! Material laws: the creep laws ([`creep`]) and the elastic constants.
//!
//! Units: stress MPa, time h, temperature °C (K inside the Arrhenius terms), strains as
//! fractions.

pub mod creep;
pub mod elastic;
