//! `mpscreep verify`: every dataset read through (checksums), units and filters, and the layout
//! of the file's stage.

use std::path::Path;

use ::hdf5::filters::Filter;
use ::hdf5::types::{IntSize, TypeDescriptor};
use ::hdf5::{Dataset, H5Type};

use super::creep::creep_layout;
use super::helpers::*;
use super::{read_neighbors, read_particles, read_preload, SCHEMA, STAGE_CREEP, STAGE_GENERATE, STAGE_NEIGHBORS, STAGE_PRELOAD};
use crate::error::Result;

/// Largest block `verify_file` reads at once (bytes).
pub(super) const VERIFY_BLOCK_BYTES: usize = 64 << 20;

/// Reads a dataset of element type `T` completely, in blocks of ≤ [`VERIFY_BLOCK_BYTES`].
pub(super) fn read_through_as<T: H5Type>(ds: &Dataset) -> ::hdf5::Result<()> {
    let shape = ds.shape();
    let total: usize = shape.iter().product();
    let bytes = total * std::mem::size_of::<T>();
    if shape.is_empty() || bytes <= VERIFY_BLOCK_BYTES || shape.len() > 3 {
        ds.read_raw::<T>()?;
        return Ok(());
    }
    let n = shape[0];
    let row_bytes = bytes / n.max(1);
    match shape.len() {
        1 | 2 => {
            let step = (VERIFY_BLOCK_BYTES / row_bytes.max(1)).max(1);
            for a in (0..n).step_by(step) {
                let b = (a + step).min(n);
                if shape.len() == 1 {
                    ds.read_slice_1d::<T, _>(a..b)?;
                } else {
                    ds.read_slice_2d::<T, _>((a..b, ..))?;
                }
            }
        }
        _ => {
            for k in 0..n {
                ds.read_slice_2d::<T, _>((k, .., ..))?;
            }
        }
    }
    Ok(())
}

pub(super) fn read_through(ds: &Dataset) -> ::hdf5::Result<()> {
    use IntSize::{U1, U2, U4, U8};
    use TypeDescriptor as TD;
    match ds.dtype()?.to_descriptor()? {
        TD::Float(::hdf5::types::FloatSize::U8) => read_through_as::<f64>(ds),
        TD::Float(_) => read_through_as::<f32>(ds),
        TD::Unsigned(U1) => read_through_as::<u8>(ds),
        TD::Unsigned(U2) => read_through_as::<u16>(ds),
        TD::Unsigned(U4) => read_through_as::<u32>(ds),
        TD::Unsigned(U8) => read_through_as::<u64>(ds),
        TD::Integer(U1) => read_through_as::<i8>(ds),
        TD::Integer(U2) => read_through_as::<i16>(ds),
        TD::Integer(U4) => read_through_as::<i32>(ds),
        TD::Integer(U8) => read_through_as::<i64>(ds),
        d => Err(h5err(format!("type {d} is not part of schema {SCHEMA}"))),
    }
}

/// Verifies every dataset of a file: reads it fully so that libhdf5 checks the Fletcher32
/// checksum of every chunk, checks it has a `unit` attribute and the checksum filter, then
/// checks the layout of the file's stage (datasets, shapes, types). Returns the problems found
/// (empty = ok). Fails, like the readers, on a file that is not HDF5, cannot be opened, or is
/// not of schema `mpscreep/1`.
pub fn verify_file(path: &Path) -> Result<Vec<String>> {
    let file = open_h5(path, false)?;
    let meta = meta_of(path, &file)?;
    let mut problems = Vec::new();
    let mut datasets = Vec::new();
    if let Err(e) = all_datasets(&file, &mut datasets) {
        problems.push(format!("cannot list the datasets: {e}"));
    }
    let mut data_ok = true;
    for ds in &datasets {
        let name = ds.name();
        match attr_str_opt(path, ds, &name, "unit") {
            Ok(Some(_)) => {}
            Ok(None) => problems.push(format!("{name}: no `unit` attribute")),
            Err(e) => problems.push(e.to_string()),
        }
        if !ds.filters().contains(&Filter::Fletcher32) {
            problems.push(format!("{name}: no Fletcher32 checksum filter (corruption cannot be detected)"));
        }
        if let Err(e) = read_through(ds) {
            data_ok = false;
            problems.push(format!("{name}: data unreadable (checksum mismatch or corrupt chunk): {e}"));
        }
    }
    drop(datasets);
    drop(file);
    // The layout of the stage; after a data failure the typed readers would only repeat it.
    if data_ok {
        let layout = match meta.stage.as_str() {
            STAGE_GENERATE => read_particles(path).map(|_| ()),
            STAGE_NEIGHBORS => read_neighbors(path).map(|_| ()),
            STAGE_PRELOAD => read_preload(path).map(|_| ()),
            STAGE_CREEP => H5In::open(path, STAGE_CREEP, false).and_then(|(r, _)| creep_layout(&r).map(|_| ())),
            other => Err(input(path, format!("unknown stage `{other}`"))),
        };
        if let Err(e) = layout {
            problems.push(e.to_string());
        }
    }
    Ok(problems)
}
