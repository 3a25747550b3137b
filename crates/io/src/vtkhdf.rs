//! `results.vtkhdf`: the results of a run as a temporal VTKHDF 2.0 `UnstructuredGrid`, which
//! `vtk.vtkHDFReader` (tested: VTK 9.3.1, 9.4.2, 9.7.2) and `pyvista.read` open without
//! conversion.
//!
//! Layout (VTK's schema under `/VTKHDF`; the file's root also carries mpscreep's provenance
//! attributes with `stage` = `results`):
//!
//! - the body particles (kind free) as `VTK_VERTEX` cells, one part, static geometry: `Points`
//!   [N_b, 3] (reference positions, z = 0), `Types`, `Connectivity`, `Offsets`, and
//!   `NumberOfPoints` = `NumberOfCells` = `NumberOfConnectivityIds` = [N_b];
//! - `Steps`: `NSteps` = K, `Values` [K] the times (h): the preload state at t = 0, then every
//!   output time of the creep march; geometry offsets all 0 (shared by every step);
//! - `PointData`, each array [K·N_b, c] with `Steps/PointDataOffsets/<name>` = k·N_b:
//!
//! | array | components | unit | from |
//! |---|---|---|---|
//! | `particle_id` | 1 (int64, static) | – | index of the particle in `particles.h5` / `creep.h5` |
//! | `normal` | 3 (static; only with `particles.boundary_layers`) | 1 | outward normal of a particle on the boundary, 0 elsewhere (use *Glyph*) |
//! | `U` | 3: u, v, 0 | m | displacement (use *Warp By Vector*) |
//! | `R`, `D` | 1 | 1 | rotation, divergence |
//! | `strain` | 3: xx, yy, xy | 1 | total in-plane strain (tensor components) |
//! | `stress` | 6: xx, yy, zz, xy, yz, xz | MPa | stress as a VTK symmetric tensor (yz = xz = 0) |
//! | `von_mises` | 1 | MPa | von Mises stress |
//! | `eps_c1`, `eps_c2`, `eps_c3` | 6, as `stress` | 1 | creep strain of the hardening units and the steady unit; zz = −(xx + yy) |
//! | `eps_c_eq` | 1 | 1 | equivalent creep strain $\sqrt{\tfrac23\,\varepsilon_c:\varepsilon_c}$ of the total creep strain |
//! | `surface_stress` | 6, as `stress` | MPa | stress recovered on the boundary itself, at the foot point of a surface particle (with two feet, a corner: the one of the larger von Mises stress); NaN at particles off the free and loaded boundary |
//! | `surface_von_mises` | 1 | MPa | its von Mises stress; NaN off the boundary |
//!
//! Arrays of fields the scene does not write (`output.fields`) are left out; the creep arrays
//! appear only for creep scenes, the surface arrays only for a body with free or loaded
//! boundaries (every step: the preload's `/surface`, then `creep.h5`'s `/surface` series). The arrays and their component layout are the `vtk` entries of
//! the output columns (`mpscreep_core::fields::COLUMNS`).

use std::path::Path;

use ::hdf5::Group;
use ndarray::ArrayView2;

use super::hdf5::{atomic_write_undigested, put_meta, FileMeta, STAGE_RESULTS};
use crate::error::{Error, Result};
use mpscreep_core::fields::{CreepStrains, Fields, COLUMNS};
use mpscreep_core::particles::{Kind, ParticleSet};
use mpscreep_core::recovery::SurfaceStress;

/// VTKHDF format version written (the `Version` attribute: two 64-bit integers, as VTK's
/// vtkHDFWriter writes it, `H5T_STD_I64LE` [2]).
pub const VERSION: [i64; 2] = [2, 0];
/// The data set type written (the `Type` attribute).
const TYPE: &str = "UnstructuredGrid";
/// VTK cell type of a vertex.
const VTK_VERTEX: u8 = 1;

/// One step: time (h), fields, creep strains (empty for an elastic scene) and the stresses on
/// the boundary (empty without free or loaded boundaries).
pub type Step = (f64, Fields, CreepStrains, SurfaceStress);

/// Writes `results.vtkhdf` (atomically) with `steps` steps; `step(k)` gives step k.
pub fn write_results(
    path: &Path,
    meta: &FileMeta,
    particles: &ParticleSet,
    steps: usize,
    step: &mut dyn FnMut(usize) -> Result<Step>,
) -> Result<()> {
    let body: Vec<usize> = (0..particles.len()).filter(|&p| particles.kind[p] == Kind::Free).collect();
    let nb = body.len();
    let mut slot = vec![usize::MAX; particles.len()];
    for (k, &p) in body.iter().enumerate() {
        slot[p] = k;
    }
    if nb == 0 || steps == 0 {
        return Err(Error::io(path, "no body particle or no step to write"));
    }
    let mut failure: Option<Error> = None;
    let written = atomic_write_undigested(path, |file| {
        put_meta(file, meta, STAGE_RESULTS)?;
        let g = file.create_group("VTKHDF")?;
        g.new_attr::<i64>().shape([2]).create("Version")?.write_raw(&VERSION)?;
        put_ascii::<{ TYPE.len() }>(&g, "Type", TYPE)?;
        put_i64(&g, "NumberOfPoints", &[nb as i64])?;
        put_i64(&g, "NumberOfCells", &[nb as i64])?;
        put_i64(&g, "NumberOfConnectivityIds", &[nb as i64])?;
        let points: Vec<f64> = body.iter().flat_map(|&p| [particles.position[p][0], particles.position[p][1], 0.0]).collect();
        put_f64(&g, "Points", &points, 3)?;
        g.new_dataset::<u8>().chunk([nb]).shape([nb]).fletcher32().create("Types")?.write_raw(&vec![VTK_VERTEX; nb])?;
        put_i64(&g, "Connectivity", &(0..nb as i64).collect::<Vec<_>>())?;
        put_i64(&g, "Offsets", &(0..=nb as i64).collect::<Vec<_>>())?;
        let pd = g.create_group("PointData")?;
        put_i64(&pd, "particle_id", &body.iter().map(|&p| p as i64).collect::<Vec<_>>())?;
        let conforming = body.iter().any(|&p| particles.normal[p] != [0.0, 0.0]);
        if conforming {
            let normal: Vec<f64> = body.iter().flat_map(|&p| [particles.normal[p][0], particles.normal[p][1], 0.0]).collect();
            put_f64(&pd, "normal", &normal, 3)?;
        }

        let s = g.create_group("Steps")?;
        s.new_attr::<i64>().shape(()).create("NSteps")?.write_scalar(&(steps as i64))?;
        let zeros = vec![0i64; steps];
        put_i64(&s, "PartOffsets", &zeros)?;
        put_i64(&s, "NumberOfParts", &vec![1i64; steps])?;
        put_i64(&s, "PointOffsets", &zeros)?;
        for name in ["CellOffsets", "ConnectivityIdOffsets"] {
            s.new_dataset::<i64>().chunk([steps, 1]).shape([steps, 1]).fletcher32().create(name)?.write_raw(&zeros)?;
        }
        let po = s.create_group("PointDataOffsets")?;
        put_i64(&po, "particle_id", &zeros)?;
        if conforming {
            put_i64(&po, "normal", &zeros)?;
        }

        let mut times = Vec::with_capacity(steps);
        let mut arrays: Vec<(&'static str, usize, ::hdf5::Dataset)> = Vec::new();
        for k in 0..steps {
            let (t, f, c, surface) = match step(k) {
                Ok(x) => x,
                Err(e) => {
                    let msg = e.to_string();
                    failure = Some(e);
                    return Err(::hdf5::Error::Internal(msg));
                }
            };
            times.push(t);
            let mut columns = columns(&f, &c, &body);
            columns.extend(surface_columns(&surface, &slot, nb));
            if k == 0 {
                for (name, comps, _) in &columns {
                    let ds = pd
                        .new_dataset::<f64>()
                        .chunk([nb.min(1 << 16), *comps])
                        .shape([steps * nb, *comps])
                        .shuffle()
                        .deflate(4)
                        .fletcher32()
                        .create(*name)?;
                    put_i64(&po, name, &(0..steps as i64).map(|i| i * nb as i64).collect::<Vec<_>>())?;
                    arrays.push((name, *comps, ds));
                }
            }
            if columns.len() != arrays.len() || columns.iter().zip(&arrays).any(|(a, b)| a.0 != b.0) {
                let e = Error::io(path, format!("step {k} (t = {t} h) holds other fields than step 0"));
                let msg = e.to_string();
                failure = Some(e);
                return Err(::hdf5::Error::Internal(msg));
            }
            for ((_, comps, data), (_, _, ds)) in columns.iter().zip(&arrays) {
                let view = ArrayView2::from_shape((nb, *comps), data).map_err(|e| ::hdf5::Error::Internal(e.to_string()))?;
                ds.write_slice(view, (k * nb..(k + 1) * nb, ..))?;
            }
        }
        s.new_dataset::<f64>().chunk([steps]).shape([steps]).fletcher32().create("Values")?.write_raw(&times)?;
        Ok(())
    });
    match (written, failure) {
        (_, Some(e)) => Err(e),
        (r, None) => r,
    }
}

/// The point arrays of one step (body particles), in a fixed order: name, components, values.
/// They are the `vtk` arrays of the core's [`COLUMNS`] that the step holds.
fn columns(f: &Fields, c: &CreepStrains, body: &[usize]) -> Vec<(&'static str, usize, Vec<f64>)> {
    let mut out = Vec::new();
    for col in COLUMNS.iter().filter(|col| col.get(f, c).rows() > 0) {
        for a in col.vtk {
            let mut v = Vec::with_capacity(body.len() * a.components);
            for &p in body {
                (a.push)(f, c, p, &mut v);
            }
            out.push((a.name, a.components, v));
        }
    }
    out
}

/// The surface arrays of one step (body particles): `surface_stress` (6 components) and
/// `surface_von_mises`, at the foot of each surface particle with the largest von Mises stress,
/// NaN elsewhere; none without boundary stresses.
fn surface_columns(s: &SurfaceStress, slot: &[usize], nb: usize) -> Vec<(&'static str, usize, Vec<f64>)> {
    if s.is_empty() {
        return Vec::new();
    }
    let mut vm = vec![f64::NAN; nb];
    let mut stress = vec![f64::NAN; 6 * nb];
    for k in 0..s.len() {
        let Some(&b) = slot.get(s.particle[k] as usize) else { continue };
        if b == usize::MAX || vm[b] >= s.von_mises[k] {
            continue;
        }
        vm[b] = s.von_mises[k];
        let t = s.stress[k];
        stress[6 * b..6 * b + 6].copy_from_slice(&[t[0], t[1], s.stress_zz[k], t[2], 0.0, 0.0]);
    }
    vec![("surface_stress", 6, stress), ("surface_von_mises", 1, vm)]
}

/// A scalar fixed-length ASCII string attribute of exactly `N` = `value.len()` bytes, without
/// padding or terminator (`H5T_STRING`, `STRSIZE` N, `H5T_STR_NULLPAD`, `H5T_CSET_ASCII`), as in
/// the VTKHDF specification's examples; VTK's vtkHDFWriter writes the same size. vtkHDFReader of
/// VTK 9.3.1 and 9.4.2 rejects a `Type` with padding bytes ("Unknown data set type:
/// UnstructuredGrid"; the 32-byte padded attribute written before); VTK 9.7.2 reads either.
fn put_ascii<const N: usize>(g: &Group, name: &str, value: &str) -> ::hdf5::Result<()> {
    if value.len() != N {
        return Err(::hdf5::Error::Internal(format!("attribute {name}: {value:?} is not {N} bytes long")));
    }
    let v: ::hdf5::types::FixedAscii<N> =
        ::hdf5::types::FixedAscii::from_ascii(value).map_err(|e| ::hdf5::Error::Internal(e.to_string()))?;
    g.new_attr::<::hdf5::types::FixedAscii<N>>().shape(()).create(name)?.write_scalar(&v)
}

// Every dataset is chunked and carries the Fletcher32 checksum, so that `mpscreep verify` (and
// libhdf5 in any reader) detects a damaged chunk.
fn put_i64(g: &Group, name: &str, data: &[i64]) -> ::hdf5::Result<()> {
    let n = data.len();
    g.new_dataset::<i64>().chunk([n.clamp(1, 1 << 17)]).shape([n]).fletcher32().create(name)?.write_raw(data)
}

fn put_f64(g: &Group, name: &str, data: &[f64], comps: usize) -> ::hdf5::Result<()> {
    let n = data.len() / comps;
    g.new_dataset::<f64>().chunk([n.clamp(1, 1 << 16), comps]).shape([n, comps]).fletcher32().create(name)?.write_raw(data)
}

/// Checks a `results.vtkhdf`: every dataset under `/VTKHDF` reads back (checksums), the step
/// count matches, and the times are `times`. Returns the problems found (empty when none).
pub fn verify(path: &Path, times: &[f64]) -> Result<Vec<String>> {
    crate::hdf5::helpers::check_global_heaps(path)?;
    let file = ::hdf5::File::open(path).map_err(|e| Error::io(path, format!("not a readable HDF5 file: {e}")))?;
    let mut problems = Vec::new();
    let Ok(root) = file.group("VTKHDF") else {
        return Ok(vec!["no /VTKHDF group".into()]);
    };
    let mut names = Vec::new();
    collect_datasets(&root, "/VTKHDF", &mut names);
    for name in &names {
        let read = file.dataset(name).and_then(|d| {
            let t = d.dtype()?;
            if t.is::<f64>() {
                d.read_raw::<f64>().map(|_| ())
            } else if t.is::<i64>() {
                d.read_raw::<i64>().map(|_| ())
            } else {
                d.read_raw::<u8>().map(|_| ())
            }
        });
        if let Err(e) = read {
            problems.push(format!("{name}: data unreadable (checksum mismatch or corrupt chunk): {e}"));
        }
    }
    match file.dataset("VTKHDF/Steps/Values").and_then(|d| d.read_raw::<f64>()) {
        Ok(v) if v == times => {}
        Ok(v) => problems.push(format!("{} steps at times {v:?}, expected {times:?}", v.len())),
        Err(e) => problems.push(format!("/VTKHDF/Steps/Values: {e}")),
    }
    Ok(problems)
}

fn collect_datasets(g: &Group, prefix: &str, out: &mut Vec<String>) {
    for name in g.member_names().unwrap_or_default() {
        let full = format!("{prefix}/{name}");
        match g.group(&name) {
            Ok(sub) => collect_datasets(&sub, &full, out),
            Err(_) => out.push(full),
        }
    }
}
