//! Per-particle result fields shared by the preload and creep stages.

use serde::Serialize;

use crate::material::elastic::equivalent_strain;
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

/// A per-particle output field: an entry of the scene's `output.fields`. Each asks for one or
/// more [`COLUMNS`] (stress: `stress` and `stress_zz`; eps_c: the three creep units).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Field {
    /// Displacement (m).
    U,
    /// Rotation ∂v/∂x − ∂u/∂y.
    R,
    /// Divergence ∂u/∂x + ∂v/∂y.
    D,
    /// Total strain (xx, yy, xy tensor components).
    Strain,
    /// Stress (xx, yy, xy; MPa).
    Stress,
    /// Von Mises stress (MPa), including σ_zz in plane strain.
    VonMises,
    /// The three creep unit strains `eps_c1`, `eps_c2`, `eps_c3` (creep stage).
    EpsC,
}

impl Field {
    /// Every field, in the order of `output.fields` (the sorted order).
    pub const ALL: [Field; 7] = [Field::U, Field::R, Field::D, Field::Strain, Field::Stress, Field::VonMises, Field::EpsC];
    /// The name in `output.fields` (and in the resolved scene).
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
    /// The field named `name` in `output.fields`.
    pub fn from_name(name: &str) -> Option<Field> {
        Field::ALL.into_iter().find(|f| f.name() == name)
    }
}

impl Serialize for Field {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_unit_variant("Field", *self as u32, self.name())
    }
}

// ---------------------------------------------------------------------------------------------
// The per-particle output columns: one table read by the HDF5 writers and readers (`/fields/*`
// of preload.h5, the frames and creep.h5), the VTKHDF writer (`/VTKHDF/PointData/*`), the
// scene's `output.fields` and the sweep's `field_max`. A new output field is one entry here.
// ---------------------------------------------------------------------------------------------

/// Reads a column of scalars out of the fields and creep strains of a step.
pub type GetScalar = for<'a> fn(&'a Fields, &'a CreepStrains) -> &'a Vec<f64>;
/// Reads a column of vectors.
pub type GetVec2 = for<'a> fn(&'a Fields, &'a CreepStrains) -> &'a Vec<Vec2>;
/// Reads a column of in-plane symmetric tensors `[xx, yy, xy]`.
pub type GetSym2 = for<'a> fn(&'a Fields, &'a CreepStrains) -> &'a Vec<Sym2>;
/// The place of a column of scalars, to store it.
pub type SetScalar = for<'a> fn(&'a mut Fields, &'a mut CreepStrains) -> &'a mut Vec<f64>;
/// The place of a column of vectors.
pub type SetVec2 = for<'a> fn(&'a mut Fields, &'a mut CreepStrains) -> &'a mut Vec<Vec2>;
/// The place of a column of tensors.
pub type SetSym2 = for<'a> fn(&'a mut Fields, &'a mut CreepStrains) -> &'a mut Vec<Sym2>;

/// Where a column lives in [`Fields`] / [`CreepStrains`], and its shape per particle.
#[derive(Clone, Copy)]
pub enum Access {
    /// One value per particle (trailing shape `[]`).
    Scalar(GetScalar, SetScalar),
    /// `[x, y]` per particle (trailing shape `[2]`).
    Vec2(GetVec2, SetVec2),
    /// `[xx, yy, xy]` per particle (trailing shape `[3]`).
    Sym2(GetSym2, SetSym2),
}

/// A column's data in memory.
#[derive(Clone, Copy)]
pub enum ColumnData<'a> {
    Scalar(&'a [f64]),
    Vec2(&'a [Vec2]),
    Sym2(&'a [Sym2]),
}

impl ColumnData<'_> {
    /// Number of particles (0 when the step does not hold the column).
    pub fn rows(&self) -> usize {
        match self {
            ColumnData::Scalar(v) => v.len(),
            ColumnData::Vec2(v) => v.len(),
            ColumnData::Sym2(v) => v.len(),
        }
    }
    /// The values, row-major.
    pub fn flat(&self) -> &[f64] {
        match self {
            ColumnData::Scalar(v) => v,
            ColumnData::Vec2(v) => v.as_flattened(),
            ColumnData::Sym2(v) => v.as_flattened(),
        }
    }
}

/// One array of `results.vtkhdf` (`/VTKHDF/PointData/<name>`, [K·N_b, components]).
#[derive(Clone, Copy)]
pub struct VtkArray {
    pub name: &'static str,
    pub components: usize,
    /// Appends the `components` values of particle `p`.
    pub push: fn(&Fields, &CreepStrains, usize, &mut Vec<f64>),
}

/// One per-particle output column.
#[derive(Clone, Copy)]
pub struct Column {
    /// Dataset name under `/fields` (and the sweep's `field_max` name).
    pub name: &'static str,
    /// The `output.fields` entry that asks for it.
    pub field: Field,
    /// The `unit` attribute.
    pub unit: &'static str,
    /// A creep column: written by the creep stage only (never to preload.h5).
    pub creep: bool,
    /// Where it lives in memory; gives the trailing shape.
    pub access: Access,
    /// The arrays of `results.vtkhdf` made from it (written when a step holds the column),
    /// with their VTK component layout.
    pub vtk: &'static [VtkArray],
    /// Components the sweep's `field_max` may ask for (empty: a scalar) and the one it takes
    /// when none is given (`None`: one must be given).
    pub components: &'static [&'static str],
    pub default_component: Option<&'static str>,
}

impl Column {
    /// Trailing dimensions after the particle axis.
    pub fn tail(&self) -> &'static [usize] {
        match self.access {
            Access::Scalar(..) => &[],
            Access::Vec2(..) => &[2],
            Access::Sym2(..) => &[3],
        }
    }
    /// The column's data in a step.
    pub fn get<'a>(&self, f: &'a Fields, c: &'a CreepStrains) -> ColumnData<'a> {
        match self.access {
            Access::Scalar(get, _) => ColumnData::Scalar(get(f, c)),
            Access::Vec2(get, _) => ColumnData::Vec2(get(f, c)),
            Access::Sym2(get, _) => ColumnData::Sym2(get(f, c)),
        }
    }
    /// Stores a flat row-major buffer of `rows × tail` values.
    pub fn set(&self, f: &mut Fields, c: &mut CreepStrains, v: Vec<f64>) {
        match self.access {
            Access::Scalar(_, set) => *set(f, c) = v,
            Access::Vec2(_, set) => *set(f, c) = v.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
            Access::Sym2(_, set) => *set(f, c) = v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        }
    }
}

/// Components of a tensor column in the sweep's `field_max`.
const TENSOR: &[&str] = &["xx", "yy", "xy"];

/// A creep unit as a VTK symmetric tensor (xx, yy, zz, xy, yz, xz) with zz = −(xx + yy).
fn push_creep_tensor(e: Sym2, out: &mut Vec<f64>) {
    out.extend_from_slice(&[e[0], e[1], -(e[0] + e[1]), e[2], 0.0, 0.0]);
}

/// Every column, in the order the files list them.
pub static COLUMNS: [Column; 10] = [
    Column {
        name: "U",
        field: Field::U,
        unit: "m",
        creep: false,
        access: Access::Vec2(|f, _| &f.u, |f, _| &mut f.u),
        // u, v, 0 (use *Warp By Vector*).
        vtk: &[VtkArray { name: "U", components: 3, push: |f, _, p, out| out.extend_from_slice(&[f.u[p][0], f.u[p][1], 0.0]) }],
        components: &["x", "y", "norm"],
        default_component: Some("norm"),
    },
    Column {
        name: "R",
        field: Field::R,
        unit: "1",
        creep: false,
        access: Access::Scalar(|f, _| &f.r, |f, _| &mut f.r),
        vtk: &[VtkArray { name: "R", components: 1, push: |f, _, p, out| out.push(f.r[p]) }],
        components: &[],
        default_component: None,
    },
    Column {
        name: "D",
        field: Field::D,
        unit: "1",
        creep: false,
        access: Access::Scalar(|f, _| &f.d, |f, _| &mut f.d),
        vtk: &[VtkArray { name: "D", components: 1, push: |f, _, p, out| out.push(f.d[p]) }],
        components: &[],
        default_component: None,
    },
    Column {
        name: "strain",
        field: Field::Strain,
        unit: "1",
        creep: false,
        access: Access::Sym2(|f, _| &f.strain, |f, _| &mut f.strain),
        // xx, yy, xy.
        vtk: &[VtkArray { name: "strain", components: 3, push: |f, _, p, out| out.extend_from_slice(&f.strain[p]) }],
        components: TENSOR,
        default_component: None,
    },
    Column {
        name: "stress",
        field: Field::Stress,
        unit: "MPa",
        creep: false,
        access: Access::Sym2(|f, _| &f.stress, |f, _| &mut f.stress),
        // A VTK symmetric tensor xx, yy, zz, xy, yz, xz with zz from `stress_zz` (0 without).
        vtk: &[VtkArray {
            name: "stress",
            components: 6,
            push: |f, _, p, out| {
                let (s, zz) = (f.stress[p], f.stress_zz.get(p).copied().unwrap_or(0.0));
                out.extend_from_slice(&[s[0], s[1], zz, s[2], 0.0, 0.0]);
            },
        }],
        components: TENSOR,
        default_component: None,
    },
    Column {
        name: "stress_zz",
        field: Field::Stress,
        unit: "MPa",
        creep: false,
        access: Access::Scalar(|f, _| &f.stress_zz, |f, _| &mut f.stress_zz),
        // Part of the VTK `stress` tensor.
        vtk: &[],
        components: &[],
        default_component: None,
    },
    Column {
        name: "von_mises",
        field: Field::VonMises,
        unit: "MPa",
        creep: false,
        access: Access::Scalar(|f, _| &f.von_mises, |f, _| &mut f.von_mises),
        vtk: &[VtkArray { name: "von_mises", components: 1, push: |f, _, p, out| out.push(f.von_mises[p]) }],
        components: &[],
        default_component: None,
    },
    Column {
        name: "eps_c1",
        field: Field::EpsC,
        unit: "1",
        creep: true,
        access: Access::Sym2(|_, c| &c.eps_c1, |_, c| &mut c.eps_c1),
        vtk: &[VtkArray { name: "eps_c1", components: 6, push: |_, c, p, out| push_creep_tensor(c.eps_c1[p], out) }],
        components: TENSOR,
        default_component: None,
    },
    Column {
        name: "eps_c2",
        field: Field::EpsC,
        unit: "1",
        creep: true,
        access: Access::Sym2(|_, c| &c.eps_c2, |_, c| &mut c.eps_c2),
        vtk: &[VtkArray { name: "eps_c2", components: 6, push: |_, c, p, out| push_creep_tensor(c.eps_c2[p], out) }],
        components: TENSOR,
        default_component: None,
    },
    Column {
        name: "eps_c3",
        field: Field::EpsC,
        unit: "1",
        creep: true,
        access: Access::Sym2(|_, c| &c.eps_c3, |_, c| &mut c.eps_c3),
        // The last creep unit also gives the equivalent creep strain √(2/3 ε_c:ε_c) of the
        // total creep strain (all three units).
        vtk: &[
            VtkArray { name: "eps_c3", components: 6, push: |_, c, p, out| push_creep_tensor(c.eps_c3[p], out) },
            VtkArray { name: "eps_c_eq", components: 1, push: |_, c, p, out| out.push(equivalent_strain(c.total(p))) },
        ],
        components: TENSOR,
        default_component: None,
    },
];

/// The column named `name` (a dataset of `/fields`).
pub fn column(name: &str) -> Option<&'static Column> {
    COLUMNS.iter().find(|c| c.name == name)
}

/// The columns asked for by `fields`, in file order (`creep`: whether the creep columns exist
/// in this file).
pub fn columns_for(fields: &[Field], creep: bool) -> Vec<&'static Column> {
    COLUMNS.iter().filter(|c| fields.contains(&c.field) && (creep || !c.creep)).collect()
}

/// The `output.fields` list that a set of columns answers (sorted, no duplicates).
pub fn fields_of(columns: &[&Column]) -> Vec<Field> {
    let mut f: Vec<Field> = columns.iter().map(|c| c.field).collect();
    f.sort();
    f.dedup();
    f
}
