//! Shared helpers of the integration tests (and of `benches/convergence.rs`).
//!
//! - [`model`]: a scene from YAML text run through `generate` → `neighbors` in memory;
//! - [`Model::system`]: the elastic system of that scene exactly as the `preload` stage builds
//!   it, optionally with a *given* displacement on the ghost (fixed) particles instead of the
//!   scene's clamp values (how the prototypes impose an exact solution on the clamp);
//! - [`Model::field`] and [`Model::apply`]: a displacement field sampled on the particles and
//!   the row forces K·U of a scheme applied to it (through `Scheme::row`, no solve);
//! - closed forms: [`uniaxial`] (tension patch) and [`timoshenko_goodier`] (cantilever);
//! - scene texts of the two verification problems: [`tension_yaml`], [`cantilever_yaml`], and
//!   [`fast_solver`] (BiCGSTAB in debug builds, where faer's sparse LU is ~10× slower).
//!
//! Everything panics with a readable message on a library error: these are test helpers.
//! Sign convention of the library: K = −V ∂L/∂U, so for a field U the row force is
//! K_p U = −V_p L_p(U), with L the discrete Navier operator μ∇²U + (λ+μ)∇D.
#![allow(dead_code)]

use std::path::Path;

use mpscreep::config::{PlaneMode, Scene};
use mpscreep::stages::{generate, neighbors};
use mpscreep_core::boundary::{edge_forces, loaded_edges, prescribed_displacements, LoadedEdge};
use mpscreep_core::material::elastic::Elastic;
use mpscreep_core::math::Vec2;
use mpscreep_core::neighbors::NeighborTable;
use mpscreep_core::particles::{Kind, ParticleSet};
use mpscreep_core::schemes::{self, RowAccumulator, Scheme, SchemeInput};
use mpscreep_core::system::{ElasticSystem, Solution};

/// Parses and validates a scene given as YAML text (panics with the library's message).
pub fn scene(yaml: &str) -> Scene {
    Scene::from_yaml(yaml, Path::new("test.yaml"), &[]).unwrap_or_else(|e| panic!("scene rejected: {e}\n{yaml}"))
}

/// A scene with its particles and neighbour table.
pub struct Model {
    pub scene: Scene,
    pub particles: ParticleSet,
    pub table: NeighborTable,
}

/// The elastic system of a [`Model`] with its loaded edges and per-edge forces.
pub struct System<'a> {
    pub sys: ElasticSystem<'a>,
    pub edges: Vec<LoadedEdge>,
    pub forces: Vec<Vec<Vec2>>,
}

impl System<'_> {
    /// Solves at load factor 1 (panics on a solver error).
    pub fn solve(&self) -> Solution {
        self.sys.solve(1.0, None).unwrap_or_else(|e| panic!("solve failed: {e}"))
    }
    /// Resultant of the traction forces of edge `k` (MN).
    pub fn resultant(&self, k: usize) -> Vec2 {
        self.forces[k].iter().fold([0.0; 2], |a, f| [a[0] + f[0], a[1] + f[1]])
    }
}

/// Runs `generate` and `neighbors` on a scene given as YAML text.
pub fn model(yaml: &str) -> Model {
    let scene = scene(yaml);
    let particles = generate::generate(&scene).unwrap_or_else(|e| panic!("generate failed: {e}"));
    let table = neighbors::build(&particles, &scene.kernel).unwrap_or_else(|e| panic!("neighbors failed: {e}"));
    Model { scene, particles, table }
}

impl Model {
    pub fn elastic(&self) -> Elastic {
        Elastic::from_material(&self.scene.material)
    }

    /// The scene's scheme built on this model.
    pub fn scheme(&self) -> Box<dyn Scheme + '_> {
        let input = SchemeInput::new(&self.scene.problem(), &self.particles, &self.table);
        schemes::build(self.scene.kernel.scheme, input).unwrap_or_else(|e| panic!("scheme failed: {e}"))
    }

    /// Indices of the body (free) particles.
    pub fn body(&self) -> Vec<usize> {
        (0..self.particles.len()).filter(|&p| self.particles.kind[p] == Kind::Free).collect()
    }

    /// The elastic system as `stages::preload::system` builds it, except that with
    /// `ghost = Some(f)` every fixed particle carries `f(x)` (m, at load factor 1) instead of
    /// the scene's clamp or displacement value. Returns the library's error unchanged.
    pub fn try_system(&self, ghost: Option<&dyn Fn(Vec2) -> Vec2>) -> mpscreep::Result<System<'_>> {
        let scheme = self.scheme();
        let edges = loaded_edges(self.scene.problem().body(), &self.particles, &self.table, scheme.traction_rule())?;
        let forces = edge_forces(self.scene.problem().body(), &edges);
        let traction = mpscreep_core::preload::particle_loads(scheme.as_ref(), &self.particles, &edges, &forces);
        let prescribed: Vec<Vec2> = match ghost {
            None => prescribed_displacements(&self.scene.boundary, &self.particles),
            Some(f) => (0..self.particles.len())
                .map(|p| if self.particles.kind[p] == Kind::Fixed { f(self.particles.position[p]) } else { [0.0; 2] })
                .collect(),
        };
        let sys = ElasticSystem::new(
            &self.particles,
            &self.table,
            scheme,
            self.elastic(),
            &prescribed,
            traction,
            &self.scene.solver,
            faer::Par::Seq,
        )?;
        Ok(System { sys, edges, forces })
    }

    /// The loaded edges and their per-particle forces (MN, at load factor 1) of the scene's
    /// scheme, without assembling the system.
    pub fn loads(&self) -> (Vec<LoadedEdge>, Vec<Vec<Vec2>>) {
        let scheme = self.scheme();
        let edges = loaded_edges(self.scene.problem().body(), &self.particles, &self.table, scheme.traction_rule())
            .unwrap_or_else(|e| panic!("loaded edges failed: {e}"));
        let forces = edge_forces(self.scene.problem().body(), &edges);
        (edges, forces)
    }

    /// [`Model::try_system`], panicking on an error.
    pub fn system(&self, ghost: Option<&dyn Fn(Vec2) -> Vec2>) -> System<'_> {
        self.try_system(ghost).unwrap_or_else(|e| panic!("system failed: {e}"))
    }

    /// A field sampled the way the system represents it: `f(x_p)` on body and ghost
    /// particles, `S_p f(x_partner)` on mirror particles (S_p the reflection).
    pub fn field(&self, f: impl Fn(Vec2) -> Vec2) -> Vec<Vec2> {
        let p = &self.particles;
        (0..p.len())
            .map(|i| match p.kind[i] {
                Kind::Mirror => {
                    let v = f(p.position[p.partner[i] as usize]);
                    let s = p.reflection[i];
                    [s[0][0] * v[0] + s[0][1] * v[1], s[1][0] * v[0] + s[1][1] * v[1]]
                }
                _ => f(p.position[i]),
            })
            .collect()
    }

    /// The row forces K_p·U (MN) of `scheme` for the field `u` (one value per particle) at
    /// every body particle; zero at ghosts and mirrors.
    pub fn apply(&self, scheme: &dyn Scheme, u: &[Vec2]) -> Vec<Vec2> {
        let n = self.particles.len();
        let mut acc = RowAccumulator::new(n);
        let mut blocks = Vec::new();
        let mut f = vec![[0.0; 2]; n];
        for p in self.body() {
            scheme.row(p, &mut acc, &mut blocks);
            let mut r = [0.0; 2];
            for (l, b) in &blocks {
                let v = u[*l as usize];
                r[0] += b[0][0] * v[0] + b[0][1] * v[1];
                r[1] += b[1][0] * v[0] + b[1][1] * v[1];
            }
            f[p] = r;
        }
        f
    }

    /// max over body particles of |U − U_exact| / max over body particles of |U_exact|
    /// (Euclidean norms).
    pub fn max_rel_error(&self, u: &[Vec2], exact: impl Fn(Vec2) -> Vec2) -> f64 {
        let (mut err, mut umax) = (0.0f64, 0.0f64);
        for p in self.body() {
            let e = exact(self.particles.position[p]);
            err = err.max(norm([u[p][0] - e[0], u[p][1] - e[1]]));
            umax = umax.max(norm(e));
        }
        err / umax
    }

    /// Mean u_y over the body particles of the column with the largest x, divided by the mean
    /// of `exact` there: the tip deflection ratio of a cantilever.
    pub fn tip_ratio(&self, u: &[Vec2], exact: impl Fn(Vec2) -> Vec2) -> f64 {
        let body = self.body();
        let xmax = body.iter().map(|&p| self.particles.position[p][0]).fold(f64::NEG_INFINITY, f64::max);
        let (mut a, mut b) = (0.0, 0.0);
        for &p in &body {
            let x = self.particles.position[p];
            if (x[0] - xmax).abs() < 0.25 * self.particles.spacing {
                a += u[p][1];
                b += exact(x)[1];
            }
        }
        a / b
    }
}

pub fn norm(v: Vec2) -> f64 {
    (v[0] * v[0] + v[1] * v[1]).sqrt()
}

/// (E', ν') of the plane problem: (E, ν) in plane stress, (E/(1−ν²), ν/(1−ν)) in plane strain.
pub fn plane_constants(plane: PlaneMode, e: f64, nu: f64) -> (f64, f64) {
    match plane {
        PlaneMode::Stress => (e, nu),
        PlaneMode::Strain => (e / (1.0 - nu * nu), nu / (1.0 - nu)),
    }
}

/// Uniaxial stress σ along y: u = −ν' σ x / E', v = σ y / E' (origin fixed).
pub fn uniaxial(plane: PlaneMode, e: f64, nu: f64, sigma: f64, x: Vec2) -> Vec2 {
    let (eb, nub) = plane_constants(plane, e, nu);
    [-nub * sigma * x[0] / eb, sigma * x[1] / eb]
}

/// Timoshenko & Goodier's cantilever (clamped at x = 0, loaded at x = l, depth d, −d/2 ≤ y ≤
/// d/2) under an end shear of resultant `p` (MN per metre of thickness, positive along +y),
/// with the plane problem's (E', ν'): the displacement and σ_xy(y). Same formula as
/// `prototypes/solve_tests.py::tg_exact`.
pub fn timoshenko_goodier(x: Vec2, p: f64, l: f64, d: f64, e: f64, nu: f64) -> (Vec2, f64) {
    let (x, y) = (x[0], x[1]);
    let i = d * d * d / 12.0;
    let ux = -p * y / (6.0 * e * i) * ((6.0 * l - 3.0 * x) * x + (2.0 + nu) * (y * y - d * d / 4.0));
    let uy = p / (6.0 * e * i) * (3.0 * nu * y * y * (l - x) + (4.0 + 5.0 * nu) * d * d * x / 4.0 + (3.0 * l - x) * x * x);
    let sxy = p / (2.0 * i) * (d * d / 4.0 - y * y);
    ([ux, uy], sxy)
}

/// Support layout of the tension patch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TensionLayout {
    /// As `configs/tension.yaml`: symmetry planes at x = 0 and y = 0, free right side.
    Symmetry,
    /// As the prototypes: ghost layers below y = 0 (to carry the exact field), free sides.
    Ghost,
}

/// Tension patch: width `nx`·l0, height 2·`nx`·l0 (l0 = 1 mm), traction `sigma` (MPa) on the
/// top edge, E = 200 GPa, ν = 0.3.
pub fn tension_yaml(layout: TensionLayout, scheme: &str, lattice: &str, plane: &str, nx: usize, sigma: f64) -> String {
    let l0 = 0.001;
    let (w, h) = (nx as f64 * l0, 2.0 * nx as f64 * l0);
    let supports = match layout {
        TensionLayout::Symmetry => "  - {name: left, edge: left, symmetry: true}\n  - {name: bottom, edge: bottom, symmetry: true}\n",
        TensionLayout::Ghost => "  - {name: bottom, edge: bottom, clamp: true}\n",
    };
    format!(
        "version: 1\n\
         geometry: {{rectangle: {{min: [0, 0], max: [{w}, {h}]}}}}\n\
         particles: {{spacing: {l0}, lattice: {lattice}}}\n\
         kernel: {{radius: 2.1, scheme: {scheme}}}\n\
         material: {{plane: {plane}, E: 200000, nu: 0.3, thickness: 1.0}}\n\
         boundary:\n{supports}  - {{name: top, edge: top, traction: [0.0, {sigma}]}}\n"
    )
}

/// The tension patch of [`tension_yaml`] (`nx` = 10, σ = 100 MPa) solved with `scheme` at
/// its default radius for every layout, lattice and plane mode: (case, largest relative
/// displacement error over the body's particles, largest stress error
/// max(|(σ_xx, σ_yy − σ)|, |σ_xy|) / σ), each printed on one line.
pub fn tension_patch_errors(scheme: &str) -> Vec<(String, f64, f64)> {
    let sigma = 100.0;
    let mut out = Vec::new();
    for layout in [TensionLayout::Symmetry, TensionLayout::Ghost] {
        for lattice in ["square", "hex"] {
            for (plane, name) in [(PlaneMode::Stress, "stress"), (PlaneMode::Strain, "strain")] {
                let m = model(&fast_solver(tension_yaml(layout, scheme, lattice, name, 10, sigma).replace("radius: 2.1, ", "")));
                let exact = |x: Vec2| uniaxial(plane, 200000.0, 0.3, sigma, x);
                let s = m.system(Some(&exact));
                let sol = s.solve();
                let err = m.max_rel_error(&sol.u, exact);
                let fields = s.sys.fields(sol.u.clone(), None);
                let serr = m
                    .body()
                    .iter()
                    .map(|&p| {
                        let t = fields.stress[p];
                        norm([t[0], t[1] - sigma]).max(t[2].abs())
                    })
                    .fold(0.0, f64::max)
                    / sigma;
                let case = format!("{layout:?} {lattice} {name}");
                println!("{scheme} tension {case}: U {err:.1e}, stress {serr:.1e}");
                out.push((case, err, serr));
            }
        }
    }
    out
}

/// A block `nx` × `ny` l0 (l0 = 1 mm) clamped on the left (ghost layers), free elsewhere,
/// optionally with a centred hole of radius `hole` l0 and jittered interior particles;
/// E = 200 GPa, ν = 0.3, plane stress.
#[allow(clippy::too_many_arguments)]
pub fn block_yaml(scheme: &str, lattice: &str, nx: usize, ny: usize, hole: f64, jitter: f64, seed: u64, radius: f64) -> String {
    let l0 = 0.001;
    let (w, h) = (nx as f64 * l0, ny as f64 * l0);
    let holes = if hole > 0.0 {
        format!(", holes: [{{circle: {{center: [{}, {}], radius: {}}}}}]", 0.5 * w, 0.5 * h, hole * l0)
    } else {
        String::new()
    };
    format!(
        "version: 1\n\
         geometry: {{rectangle: {{min: [0, 0], max: [{w}, {h}]}}{holes}}}\n\
         particles: {{spacing: {l0}, lattice: {lattice}, jitter: {jitter}, seed: {seed}, boundary_layers: 0}}\n\
         kernel: {{radius: {radius}, scheme: {scheme}}}\n\
         material: {{plane: stress, E: 200000, nu: 0.3}}\n\
         boundary:\n  - {{name: clamp, edge: left, clamp: true}}\n"
    )
}

/// Cantilever L = 0.8 m, D = 0.1 m (L/D = 8) with `nh` particles across the depth, clamped
/// at x = 0 (ghost layers), parabolic end shear of resultant `load` (MN, along −y when
/// positive) at x = L; E = 200 GPa, ν = 0.3, plane stress, thickness 1 m.
pub fn cantilever_yaml(scheme: &str, nh: usize, load: f64) -> String {
    let l0 = 0.1 / nh as f64;
    format!(
        "version: 1\n\
         geometry: {{rectangle: {{min: [0, -0.05], max: [0.8, 0.05]}}}}\n\
         particles: {{spacing: {l0}, lattice: square}}\n\
         kernel: {{radius: 2.1, scheme: {scheme}}}\n\
         material: {{plane: stress, E: 200000, nu: 0.3, thickness: 1.0}}\n\
         boundary:\n  - {{name: clamp, edge: left, clamp: true}}\n  - {{name: tip, edge: right, traction: {{parabolic: {{resultant: [0.0, {}]}}}}}}\n",
        -load
    )
}

/// In debug builds, `yaml` with a `solver` section selecting BiCGSTAB + ILU(0) to a relative
/// residual of 1e-13: unoptimised, faer's sparse LU is about ten times slower. The true
/// residual is then checked against the default `residual_tolerance` (1e-8), since
/// BiCGSTAB's recursive residual drifts from the true one (3e-10 measured on the nh = 20
/// cantilever). Release builds keep the default direct solver.
/// ILU(0), not the default AMG: AMG-BiCGSTAB does not converge on the `lsmps` matrix of
/// jittered particles (the jitter-0.2 cantilever of `issue7_lsmps_cantilever_converges_at_second_order`,
/// radius 2.1: relative residual 1.9 after 20 000 iterations).
pub fn fast_solver(yaml: String) -> String {
    if cfg!(debug_assertions) {
        yaml + "solver: {linear: iterative, preconditioner: ilu0, iterative_tolerance: 1.0e-13}\n"
    } else {
        yaml
    }
}
