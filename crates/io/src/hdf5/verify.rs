//! `mpscreep verify`: every dataset read through (checksums), units and filters, and the layout
//! of the file's stage.

use std::path::Path;

use ::hdf5::filters::Filter;
use ::hdf5::Dataset;

use super::creep::creep_layout;
use super::helpers::*;
use super::{
    read_neighbors, read_particles, read_preload, STAGE_CHECKPOINT, STAGE_CREEP, STAGE_FRAME, STAGE_GENERATE, STAGE_HISTORY,
    STAGE_NEIGHBORS, STAGE_PRELOAD,
};
use crate::error::Result;

/// Largest block `verify_file` reads at once (bytes).
pub(super) const VERIFY_BLOCK_BYTES: usize = 64 << 20;

/// Reads a dataset completely (in blocks, so that libhdf5 checks the Fletcher32 checksum of
/// every chunk): the digest's reader, its result dropped.
pub(super) fn read_through(ds: &Dataset) -> ::hdf5::Result<()> {
    super::digest::read_values(ds)
}

/// Verifies every dataset of a file: reads it fully so that libhdf5 checks the Fletcher32
/// checksum of every chunk, checks it has a `unit` attribute and the checksum filter, checks
/// the content digest when the file has one (naming every dataset and attribute that differs;
/// a file without one is not a problem here: [`super::digest_status`] tells), then checks the
/// layout of the file's stage (datasets, shapes, types). Returns the problems found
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
    // The content digest (when the file has one): the objects that differ.
    let mut digest_ok = true;
    if data_ok {
        match super::digest::status_of(path, &file) {
            Ok(super::digest::DigestStatus::Mismatch(objects)) => {
                digest_ok = false;
                problems.extend(objects.into_iter().map(|o| format!("content digest: {o}")));
            }
            Ok(_) => {}
            Err(e) => {
                digest_ok = false;
                problems.push(e.to_string());
            }
        }
    }
    drop(file);
    // The layout of the stage; after a data or digest failure the typed readers would only
    // repeat it.
    if data_ok && digest_ok {
        let layout = match meta.stage.as_str() {
            STAGE_GENERATE => read_particles(path).map(|_| ()),
            STAGE_NEIGHBORS => read_neighbors(path).map(|_| ()),
            STAGE_PRELOAD => read_preload(path).map(|_| ()),
            STAGE_CREEP => H5In::open(path, STAGE_CREEP, false).and_then(|(r, _)| creep_layout(&r).map(|_| ())),
            STAGE_FRAME => super::read_frame(path).map(|_| ()),
            STAGE_CHECKPOINT => super::read_checkpoint(path).map(|_| ()),
            STAGE_HISTORY => super::read_history_chunk(path).map(|_| ()),
            super::STAGE_SCENE => Ok(()),
            other => Err(input(path, format!("unknown stage `{other}`"))),
        };
        if let Err(e) = layout {
            problems.push(e.to_string());
        }
    }
    Ok(problems)
}
