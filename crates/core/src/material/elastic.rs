//! Linear isotropic elasticity in plane stress or plane strain, with a deviatoric eigenstrain
//! (the creep strain).
//!
//! Lamé constants of the plane problem: $\mu = E / (2(1+\nu))$ and
//! $\lambda = E\nu/(1-\nu^2)$ (plane stress) or $\lambda = E\nu/((1+\nu)(1-2\nu))$ (plane
//! strain). Stress with a creep strain $\varepsilon_c$ (trace-free in 3-D, so
//! $\varepsilon_{c,zz} = -(\varepsilon_{c,xx} + \varepsilon_{c,yy})$):
//!
//! - plane stress: $\sigma = \lambda\,\mathrm{tr}(\varepsilon - \varepsilon_c)\,I + 2\mu(\varepsilon - \varepsilon_c)$, $\sigma_{zz} = 0$;
//! - plane strain: $\sigma = \lambda\,\mathrm{tr}\,\varepsilon\, I + 2\mu(\varepsilon - \varepsilon_c)$,
//!   $\sigma_{zz} = \lambda\,\mathrm{tr}\,\varepsilon - 2\mu\,\varepsilon_{c,zz}$,
//!
//! traces over the plane. Units: MPa.

use crate::material::{Material, PlaneMode};
use crate::math::Sym2;

/// Elastic constants of the plane problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    pub plane: PlaneMode,
    /// Young's modulus (MPa).
    pub e: f64,
    pub nu: f64,
    /// λ of the plane problem (MPa).
    pub lambda: f64,
    /// Shear modulus μ (MPa).
    pub mu: f64,
}

impl Elastic {
    pub fn new(plane: PlaneMode, e: f64, nu: f64) -> Self {
        let mu = e / (2.0 * (1.0 + nu));
        let lambda = match plane {
            PlaneMode::Stress => e * nu / (1.0 - nu * nu),
            PlaneMode::Strain => e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
        };
        Elastic { plane, e, nu, lambda, mu }
    }

    pub fn from_material(m: &Material) -> Self {
        Self::new(m.plane, m.e, m.nu)
    }

    /// σ = C : ε (no eigenstrain), in-plane.
    #[inline]
    pub fn c_eps(&self, eps: Sym2) -> Sym2 {
        let tr = eps[0] + eps[1];
        [self.lambda * tr + 2.0 * self.mu * eps[0], self.lambda * tr + 2.0 * self.mu * eps[1], 2.0 * self.mu * eps[2]]
    }

    /// The creep stress σ_c with σ = C:ε − σ_c (in-plane part).
    #[inline]
    pub fn creep_stress(&self, eps_c: Sym2) -> Sym2 {
        match self.plane {
            PlaneMode::Stress => self.c_eps(eps_c),
            PlaneMode::Strain => [2.0 * self.mu * eps_c[0], 2.0 * self.mu * eps_c[1], 2.0 * self.mu * eps_c[2]],
        }
    }

    /// In-plane stress and σ_zz for total strain ε and creep strain ε_c.
    #[inline]
    pub fn stress(&self, eps: Sym2, eps_c: Sym2) -> (Sym2, f64) {
        let ce = self.c_eps(eps);
        let sc = self.creep_stress(eps_c);
        let s = [ce[0] - sc[0], ce[1] - sc[1], ce[2] - sc[2]];
        let szz = match self.plane {
            PlaneMode::Stress => 0.0,
            PlaneMode::Strain => self.lambda * (eps[0] + eps[1]) + 2.0 * self.mu * (eps_c[0] + eps_c[1]),
        };
        (s, szz)
    }
}

/// Von Mises stress $\sqrt{\tfrac12[(\sigma_{xx}-\sigma_{yy})^2 + (\sigma_{yy}-\sigma_{zz})^2 + (\sigma_{zz}-\sigma_{xx})^2] + 3\sigma_{xy}^2}$.
#[inline]
pub fn von_mises(s: Sym2, szz: f64) -> f64 {
    (0.5 * ((s[0] - s[1]).powi(2) + (s[1] - szz).powi(2) + (szz - s[0]).powi(2)) + 3.0 * s[2] * s[2]).sqrt()
}

/// The flow direction $n = \tfrac32 s / \sigma_{eq}$ (in-plane components; $n_{zz} = -(n_{xx}+n_{yy})$),
/// and σ_eq. Zero for a zero stress.
#[inline]
pub fn flow_direction(s: Sym2, szz: f64) -> (Sym2, f64) {
    let eq = von_mises(s, szz);
    if eq <= 0.0 {
        return ([0.0; 3], 0.0);
    }
    let p = (s[0] + s[1] + szz) / 3.0;
    let f = 1.5 / eq;
    ([f * (s[0] - p), f * (s[1] - p), f * s[2]], eq)
}

/// Equivalent strain of a deviatoric tensor $\sqrt{\tfrac23\, e:e}$ with $e_{zz} = -(e_{xx}+e_{yy})$.
#[inline]
pub fn equivalent_strain(e: Sym2) -> f64 {
    let ezz = -(e[0] + e[1]);
    ((2.0 / 3.0) * (e[0] * e[0] + e[1] * e[1] + ezz * ezz + 2.0 * e[2] * e[2])).sqrt()
}
