//! `neighbors.h5` (stage `neighbors`): the neighbour table (CSR) and its scheme.

use std::path::Path;

use super::helpers::*;
use super::{atomic_write, FileMeta, STAGE_NEIGHBORS};
use crate::error::{Error, Result};
use mpscreep_core::kernel::SchemeKind;
use mpscreep_core::neighbors::NeighborTable;

/// Writes `neighbors.h5` (stage `neighbors`).
pub fn write_neighbors(path: &Path, meta: &FileMeta, t: &NeighborTable) -> Result<()> {
    check_stage(path, meta, STAGE_NEIGHBORS)?;
    if t.offsets.last().copied() != Some(t.index.len() as u64) {
        return Err(Error::io(
            path,
            format!("cannot write neighbours: offsets end at {:?}, index has {} entries", t.offsets.last(), t.index.len()),
        ));
    }
    atomic_write(path, |f| {
        put_meta(f, meta, STAGE_NEIGHBORS)?;
        let g = f.create_group("neighbors")?;
        put_f64(&g, "re", t.re)?;
        put_f64(&g, "n0", t.n0)?;
        put_f64(&g, "lambda0", t.lambda0)?;
        put_str(&g, "scheme", t.scheme.name())?;
        put_ds(&g, "offsets", &t.offsets, &[], "1")?;
        put_ds(&g, "index", &t.index, &[], "1")?;
        if !t.minv.is_empty() {
            put_ds(&g, "minv", t.minv.as_flattened().as_flattened(), &[2, 2], "1")?;
        }
        Ok(())
    })
}

/// Reads `neighbors.h5`; `minv` is empty when the file has no `/neighbors/minv`.
pub fn read_neighbors(path: &Path) -> Result<(FileMeta, NeighborTable)> {
    let (r, meta) = H5In::open(path, STAGE_NEIGHBORS, false)?;
    let g = r.group("neighbors")?;
    let re: f64 = attr_num(path, &g, "/neighbors", "re")?;
    let n0: f64 = attr_num(path, &g, "/neighbors", "n0")?;
    let lambda0: f64 = attr_num(path, &g, "/neighbors", "lambda0")?;
    let scheme_name = attr_str(path, &g, "/neighbors", "scheme")?;
    let scheme = SchemeKind::from_name(&scheme_name).ok_or_else(|| {
        r.input(format!("/neighbors attribute `scheme` is {scheme_name:?}, expected paper, consistent, variational or lsmps"))
    })?;
    let (_, offsets) = r.read::<u64>("neighbors/offsets", &[])?;
    let (nnz, index) = r.read::<u32>("neighbors/index", &[])?;
    if offsets.first() != Some(&0) || offsets.last() != Some(&(nnz as u64)) || offsets.windows(2).any(|w| w[0] > w[1]) {
        return Err(r.input(format!(
            "/neighbors/offsets is not a CSR offset array of /neighbors/index ({nnz} entries): it must start at 0, never decrease and end at {nnz}"
        )));
    }
    let minv = if r.exists("neighbors/minv") { to_mat2(&r.read::<f64>("neighbors/minv", &[2, 2])?.1) } else { Vec::new() };
    Ok((meta, NeighborTable { offsets, index, re, n0, lambda0, scheme, minv }))
}
