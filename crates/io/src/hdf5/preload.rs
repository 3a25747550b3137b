//! `preload.h5` (stage `preload`): the elastic fields, the solver statistics and the boundary stresses.

use std::path::Path;

use super::helpers::*;
use super::{atomic_write, FileMeta, STAGE_PRELOAD};
use crate::error::Result;
use mpscreep_core::fields::{columns_for, CreepStrains, Field, Fields, SolverStats, COLUMNS};
use mpscreep_core::recovery::SurfaceStress;

/// Writes `preload.h5` (stage `preload`). `fields` lists the fields to write (U, R, D, strain,
/// stress (with stress_zz), von_mises; eps_c is ignored).
pub fn write_preload(
    path: &Path,
    meta: &FileMeta,
    f: &Fields,
    stats: &SolverStats,
    load_factor: f64,
    fields: &[Field],
    surface: &SurfaceStress,
) -> Result<()> {
    check_stage(path, meta, STAGE_PRELOAD)?;
    let cols = columns_for(fields, false);
    let none = CreepStrains::default();
    column_rows(path, &cols, f, &none, None)?;
    atomic_write(path, |file| {
        put_meta(file, meta, STAGE_PRELOAD)?;
        put_f64(file, "load_factor", load_factor)?;
        let g = file.create_group("fields")?;
        for col in &cols {
            put_ds(&g, col.name, col.get(f, &none).flat(), col.tail(), col.unit)?;
        }
        let s = file.create_group("solver")?;
        put_str(&s, "method", &stats.method)?;
        put_u64(&s, "dofs", stats.dofs as u64)?;
        put_u64(&s, "nnz", stats.nnz as u64)?;
        put_f64(&s, "assemble_seconds", stats.assemble_seconds)?;
        put_f64(&s, "factor_seconds", stats.factor_seconds)?;
        put_f64(&s, "solve_seconds", stats.solve_seconds)?;
        put_u64(&s, "iterations", stats.iterations)?;
        put_f64(&s, "residual", stats.residual)?;
        put_surface(file, surface)?;
        Ok(())
    })
}

/// Reads the boundary stresses of `preload.h5` (`/surface`; empty when it has none).
pub fn read_surface(path: &Path) -> Result<SurfaceStress> {
    let (r, _) = H5In::open(path, STAGE_PRELOAD, false)?;
    read_surface_group(&r)
}

/// Reads `preload.h5`: the fields (empty Vecs for those not written), the solver statistics
/// and the load factor.
pub fn read_preload(path: &Path) -> Result<(FileMeta, Fields, SolverStats, f64)> {
    let (r, meta) = H5In::open(path, STAGE_PRELOAD, false)?;
    let load_factor: f64 = attr_num(path, &r.file, "/", "load_factor")?;
    r.group("fields")?;
    let mut f = Fields::default();
    let mut unused = CreepStrains::default();
    let mut rows = Vec::new();
    for col in COLUMNS.iter().filter(|c| !c.creep) {
        let name = format!("fields/{}", col.name);
        if r.exists(&name) {
            let (n, v) = r.read::<f64>(&name, col.tail())?;
            col.set(&mut f, &mut unused, v);
            rows.push((name, n));
        }
    }
    r.rows_match(&rows)?;
    let s = r.group("solver")?;
    let o = "/solver";
    let stats = SolverStats {
        method: attr_str(path, &s, o, "method")?,
        dofs: attr_num::<u64>(path, &s, o, "dofs")? as usize,
        nnz: attr_num::<u64>(path, &s, o, "nnz")? as usize,
        assemble_seconds: attr_num(path, &s, o, "assemble_seconds")?,
        factor_seconds: attr_num(path, &s, o, "factor_seconds")?,
        solve_seconds: attr_num(path, &s, o, "solve_seconds")?,
        iterations: attr_num(path, &s, o, "iterations")?,
        residual: attr_num(path, &s, o, "residual")?,
    };
    Ok((meta, f, stats, load_factor))
}
