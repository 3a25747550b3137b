//! Restart checkpoints (`restart/checkpoint-S.h5`: the complete march state) and chunks of the
//! march's history (`restart/history-A-B.h5`).

use std::path::Path;

use super::helpers::*;
use super::{atomic_write, FileMeta, STAGE_CHECKPOINT, STAGE_HISTORY, STAGE_SCENE};
use crate::error::{Error, Result};

/// Writes a restart checkpoint (atomic): the complete march state and every history row so
/// far, so that a resumed run is bit-identical to one never interrupted. `history_csv` is the
/// SHA-256 of the history.csv text of rows 0..`st.history_rows` (root attributes
/// `history_csv_sha256`, `history_csv_rows`).
pub fn write_checkpoint(
    path: &Path,
    meta: &FileMeta,
    st: &mpscreep_core::march::MarchState,
    history_names: &[String],
    first_row: usize,
    history: &[(f64, Vec<f64>)],
    history_csv: &str,
) -> Result<()> {
    check_stage(path, meta, STAGE_CHECKPOINT)?;
    let width = history_names.len();
    if let Some((t, v)) = history.iter().find(|(_, v)| v.len() != width) {
        return Err(Error::io(path, format!("history row at t = {t} h has {} values, expected {width}", v.len())));
    }
    let units: Vec<f64> = st.units.iter().flat_map(|u| u.e.iter().flatten().copied()).collect();
    let eq: Vec<f64> = st.units.iter().map(|u| u.eq).collect();
    let rows = flat_rows(history);
    atomic_write(path, |file| {
        put_meta(file, meta, STAGE_CHECKPOINT)?;
        put_str(file, HISTORY_CSV_DIGEST, history_csv)?;
        put_u64(file, HISTORY_CSV_ROWS, st.history_rows as u64)?;
        let g = file.create_group("state")?;
        put_f64(&g, "time", st.time)?;
        put_f64(&g, "step", st.step)?;
        put_u64(&g, "after_rejection", st.after_rejection as u64)?;
        put_f64(&g, "last_error", st.last_error)?;
        put_u64(&g, "phase", st.phase as u64)?;
        put_u64(&g, "phase_started", st.phase_started as u64)?;
        put_f64(&g, "load_factor", st.load_factor)?;
        put_f64(&g, "held", st.held)?;
        put_f64(&g, "dirichlet_factor", st.dirichlet_factor)?;
        put_u64(&g, "accepted", st.accepted)?;
        put_u64(&g, "rejected", st.rejected)?;
        put_u64(&g, "outputs", st.outputs as u64)?;
        put_u64(&g, "history_rows", st.history_rows as u64)?;
        put_u64(&g, "next_output", st.next_output as u64)?;
        put_f64(&g, "max_creep_ratio", st.max_creep_ratio)?;
        put_ds(&g, "units", &units, &[3, 3], "1")?;
        put_ds(&g, "eq", &eq, &[], "1")?;
        put_ds(&g, "x", &st.x, &[], "m")?;
        let h = file.create_group("history")?;
        put_strs(&h, "names", history_names)?;
        put_u64(&h, "first_row", first_row as u64)?;
        put_ds(&h, "rows", &rows, &[width + 1], "1")?;
        Ok(())
    })
}

/// History rows: (time h, values).
pub type HistoryRows = Vec<(f64, Vec<f64>)>;

pub(super) fn flat_rows(history: &[(f64, Vec<f64>)]) -> Vec<f64> {
    history.iter().flat_map(|(t, v)| std::iter::once(*t).chain(v.iter().copied())).collect()
}

pub(super) fn unflat_rows(rows: &[f64], width: usize) -> HistoryRows {
    rows.chunks_exact(width + 1).map(|row| (row[0], row[1..].to_vec())).collect()
}

/// Writes a chunk of the march's history, rows `first_row ..` (`restart/history-A-B.h5`).
pub fn write_history_chunk(
    path: &Path,
    meta: &FileMeta,
    history_names: &[String],
    first_row: usize,
    history: &[(f64, Vec<f64>)],
) -> Result<()> {
    check_stage(path, meta, STAGE_HISTORY)?;
    let width = history_names.len();
    if let Some((t, v)) = history.iter().find(|(_, v)| v.len() != width) {
        return Err(Error::io(path, format!("history row at t = {t} h has {} values, expected {width}", v.len())));
    }
    let rows = flat_rows(history);
    atomic_write(path, |file| {
        put_meta(file, meta, STAGE_HISTORY)?;
        let h = file.create_group("history")?;
        put_strs(&h, "names", history_names)?;
        put_u64(&h, "first_row", first_row as u64)?;
        put_ds(&h, "rows", &rows, &[width + 1], "1")?;
        Ok(())
    })
}

/// Reads a history chunk: its history names, first row and rows.
pub fn read_history_chunk(path: &Path) -> Result<(Vec<String>, usize, HistoryRows)> {
    let (r, _) = H5In::open(path, STAGE_HISTORY, false)?;
    let h = r.group("history")?;
    let names = attr_strs(path, &h, "/history", "names")?;
    let first = attr_num::<u64>(path, &h, "/history", "first_row")? as usize;
    let (_, rows) = r.read::<f64>("history/rows", &[names.len() + 1])?;
    let rows = unflat_rows(&rows, names.len());
    Ok((names, first, rows))
}

/// A restart checkpoint as read: the march state, the history names, and the history rows
/// from `first_row` on (the earlier ones are in history chunks; 0 for checkpoints written
/// before chunks, which hold every row).
pub struct Checkpoint {
    pub meta: FileMeta,
    pub state: mpscreep_core::march::MarchState,
    pub names: Vec<String>,
    pub first_row: usize,
    pub rows: HistoryRows,
}

/// Reads a restart checkpoint.
pub fn read_checkpoint(path: &Path) -> Result<Checkpoint> {
    use mpscreep_core::integrate::UnitState;
    let (r, meta) = H5In::open(path, STAGE_CHECKPOINT, false)?;
    let g = r.group("state")?;
    let o = "/state";
    let num = |name: &str| -> Result<f64> { attr_num::<f64>(path, &g, o, name) };
    let int = |name: &str| -> Result<u64> { attr_num::<u64>(path, &g, o, name) };
    let (n, units) = r.read::<f64>("state/units", &[3, 3])?;
    let (ne, eq) = r.read::<f64>("state/eq", &[])?;
    let (_, x) = r.read::<f64>("state/x", &[])?;
    r.rows_match(&[("state/units".to_string(), n), ("state/eq".to_string(), ne)])?;
    let units = (0..n)
        .map(|i| {
            let b = &units[9 * i..9 * i + 9];
            UnitState { e: [[b[0], b[1], b[2]], [b[3], b[4], b[5]], [b[6], b[7], b[8]]], eq: eq[i] }
        })
        .collect();
    let h = r.group("history")?;
    let names = attr_strs(path, &h, "/history", "names")?;
    let first_row = if h.attr("first_row").is_ok() { attr_num::<u64>(path, &h, "/history", "first_row")? as usize } else { 0 };
    let (_, rows) = r.read::<f64>("history/rows", &[names.len() + 1])?;
    let history = unflat_rows(&rows, names.len());
    let st = mpscreep_core::march::MarchState {
        time: num("time")?,
        step: num("step")?,
        after_rejection: int("after_rejection")? != 0,
        last_error: num("last_error")?,
        phase: int("phase")? as usize,
        phase_started: int("phase_started")? != 0,
        load_factor: num("load_factor")?,
        held: num("held")?,
        dirichlet_factor: num("dirichlet_factor")?,
        units,
        x,
        accepted: int("accepted")?,
        rejected: int("rejected")?,
        outputs: int("outputs")? as usize,
        history_rows: int("history_rows")? as usize,
        next_output: int("next_output")? as usize,
        max_creep_ratio: num("max_creep_ratio")?,
    };
    if first_row + history.len() != st.history_rows {
        return Err(r.input(format!(
            "/history/rows holds rows {first_row}..{} but /state says {} history rows",
            first_row + history.len(),
            st.history_rows
        )));
    }
    Ok(Checkpoint { meta, state: st, names, first_row, rows: history })
}

/// Writes `restart/scene.h5` (stage `run-scene`): the root attributes only, `scene` the scene
/// of the run in progress and `scene_yaml_sha256` the digest of its restart/scene.yaml.
pub fn write_scene_record(path: &Path, meta: &FileMeta) -> Result<()> {
    check_stage(path, meta, STAGE_SCENE)?;
    atomic_write(path, |file| put_meta(file, meta, STAGE_SCENE))
}
