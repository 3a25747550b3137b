//! `creep.h5` (stage `creep`: the output series and the history of the march, appendable by
//! [`CreepWriter`]) and the output frames of a running march (`frames/frame-K.h5`).

use std::path::{Path, PathBuf};

use ::hdf5::{Dataset, File};

use super::helpers::*;
use super::{atomic_write, FileMeta, STAGE_CREEP, STAGE_FRAME};
use crate::error::{Error, Result};
use mpscreep_core::fields::{columns_for, fields_of, Column, ColumnData, CreepStrains, Field, Fields, COLUMNS};
use mpscreep_core::recovery::SurfaceStress;

/// Unit of a history series `/history/<name>`, derived from its name: `MPa` for a name that
/// contains `stress` or `sigma`, `m` for one that starts with `U` or contains `disp`, `h` for
/// one that contains `time`, `1` otherwise (strains, load factors).
pub fn history_unit(name: &str) -> &'static str {
    let lower = name.to_ascii_lowercase();
    if lower.contains("stress") || lower.contains("sigma") {
        "MPa"
    } else if name.starts_with('U') || lower.contains("disp") {
        "m"
    } else if lower.contains("time") {
        "h"
    } else {
        "1"
    }
}

/// What a `creep.h5` holds, found from its datasets (no data read).
pub(super) struct CreepLayout {
    n: usize,
    columns: Vec<(&'static Column, Dataset)>,
    time: Dataset,
    /// Outputs: the length of `/time` (written last; field datasets may be longer after a crash).
    k: usize,
    /// Length of each field dataset along K.
    k_rows: Vec<usize>,
    history_names: Vec<String>,
    history: Vec<Dataset>,
    history_time: Dataset,
    /// History rows: the length of `/history/time` (written last).
    m: usize,
    m_rows: Vec<usize>,
    /// The boundary stresses at the output times, when the file has them.
    surface: Option<SurfaceSeries>,
}

/// `/surface` of `creep.h5`: the foot points (static) and their stresses at every output time.
pub(super) struct SurfaceSeries {
    /// Points S.
    s: usize,
    stress: Dataset,
    stress_zz: Dataset,
    von_mises: Dataset,
    /// Length of each series along K (stress, stress_zz, von_mises).
    k_rows: [usize; 3],
}

impl SurfaceSeries {
    fn datasets(&self) -> [(&'static str, &Dataset); 3] {
        [("stress", &self.stress), ("stress_zz", &self.stress_zz), ("von_mises", &self.von_mises)]
    }
}

/// The per-output series of `/surface` (`[K, S, 3]`, `[K, S]`, `[K, S]`).
fn surface_series(r: &H5In, k: usize) -> Result<Option<SurfaceSeries>> {
    if !r.exists("surface") {
        return Ok(None);
    }
    let (_, s) = r.checked::<u32>("surface/particle", &[])?;
    let (stress, k0) = r.checked::<f64>("surface/stress", &[s, 3])?;
    let (stress_zz, k1) = r.checked::<f64>("surface/stress_zz", &[s])?;
    let (von_mises, k2) = r.checked::<f64>("surface/von_mises", &[s])?;
    for (name, kc) in [("stress", k0), ("stress_zz", k1), ("von_mises", k2)] {
        if kc < k {
            return Err(r.input(format!("/surface/{name} has {kc} outputs, /time has {k}")));
        }
    }
    Ok(Some(SurfaceSeries { s, stress, stress_zz, von_mises, k_rows: [k0, k1, k2] }))
}

pub(super) fn creep_layout(r: &H5In) -> Result<CreepLayout> {
    let (time, k) = r.checked::<f64>("time", &[])?;
    let fg = r.group("fields")?;
    let n = attr_num::<u64>(&r.path, &fg, "/fields", "n_particles")? as usize;
    let mut columns = Vec::new();
    let mut k_rows = Vec::new();
    for col in &COLUMNS {
        let name = format!("fields/{}", col.name);
        if !r.exists(&name) {
            continue;
        }
        let mut inner = vec![n];
        inner.extend_from_slice(col.tail());
        let (ds, kc) = r.checked::<f64>(&name, &inner)?;
        if kc < k {
            return Err(r.input(format!("/{name} has {kc} outputs, /time has {k}")));
        }
        columns.push((col, ds));
        k_rows.push(kc);
    }
    let hg = r.group("history")?;
    let history_names = attr_strs(&r.path, &hg, "/history", "names")?;
    let (history_time, m) = r.checked::<f64>("history/time", &[])?;
    let mut history = Vec::new();
    let mut m_rows = Vec::new();
    for h in &history_names {
        let name = format!("history/{h}");
        let (ds, mh) = r.checked::<f64>(&name, &[])?;
        if mh < m {
            return Err(r.input(format!("/{name} has {mh} rows, /history/time has {m}")));
        }
        history.push(ds);
        m_rows.push(mh);
    }
    let surface = surface_series(r, k)?;
    Ok(CreepLayout { n, columns, time, k, k_rows, history_names, history, history_time, m, m_rows, surface })
}

/// Time-series writer of `creep.h5` (appendable; reopened on resume). Each append writes the
/// field rows first and the time last, so `/time` (and `/history/time`) count the complete
/// rows; [`CreepWriter::open_append`] drops any row beyond them.
pub struct CreepWriter {
    path: PathBuf,
    file: File,
    n: usize,
    fields: Vec<Field>,
    columns: Vec<(&'static Column, Dataset)>,
    time: Dataset,
    history_names: Vec<String>,
    history: Vec<Dataset>,
    history_time: Dataset,
    surface: Option<SurfaceSeries>,
    k: usize,
    m: usize,
}

impl CreepWriter {
    /// Creates `creep.h5` (stage `creep`; atomically, replacing an older file) with empty,
    /// extendable series for `fields` (eps_c ↔ eps_c1, eps_c2, eps_c3; stress ↔ stress and
    /// stress_zz) and one history series per name, then opens it for appending. With boundary
    /// stresses (`surface` not empty: its points, normals and particles are kept, its values
    /// are not) it also holds `/surface`: `particle`, `point`, `normal`, `linear` as in
    /// `preload.h5`, and the series `stress` [K, S, 3], `stress_zz` [K, S], `von_mises` [K, S].
    pub fn create(
        path: &Path,
        meta: &FileMeta,
        n_particles: usize,
        fields: &[Field],
        history_names: &[String],
        surface: &SurfaceStress,
    ) -> Result<Self> {
        check_stage(path, meta, STAGE_CREEP)?;
        if n_particles == 0 {
            return Err(Error::io(path, "cannot create a creep time series of 0 particles"));
        }
        for (i, h) in history_names.iter().enumerate() {
            if h.is_empty() || h.contains('/') || h == "." || h == "time" || history_names[..i].contains(h) {
                return Err(Error::Input(format!(
                    "{}: history series name {h:?} is empty, contains `/`, is `time` or repeats another",
                    path.display()
                )));
            }
        }
        let cols = columns_for(fields, true);
        atomic_write(path, |f| {
            put_meta(f, meta, STAGE_CREEP)?;
            new_series(f, "time", &[], "h")?;
            let g = f.create_group("fields")?;
            put_u64(&g, "n_particles", n_particles as u64)?;
            for col in &cols {
                let mut inner = vec![n_particles];
                inner.extend_from_slice(col.tail());
                new_series(&g, col.name, &inner, col.unit)?;
            }
            let h = f.create_group("history")?;
            put_strs(&h, "names", history_names)?;
            new_series(&h, "time", &[], "h")?;
            for name in history_names {
                new_series(&h, name, &[], history_unit(name))?;
            }
            if !surface.is_empty() {
                let s = surface.len();
                let g = f.create_group("surface")?;
                put_ds(&g, "particle", &surface.particle, &[], "1")?;
                put_ds(&g, "point", surface.point.as_flattened(), &[2], "m")?;
                put_ds(&g, "normal", surface.normal.as_flattened(), &[2], "1")?;
                let linear: Vec<u8> = surface.linear.iter().map(|&b| b as u8).collect();
                put_ds(&g, "linear", &linear, &[], "1")?;
                new_series(&g, "stress", &[s, 3], "MPa")?;
                new_series(&g, "stress_zz", &[s], "MPa")?;
                new_series(&g, "von_mises", &[s], "MPa")?;
            }
            Ok(())
        })?;
        Self::open_append(path)
    }

    /// Reopens `creep.h5` for appending (resume): keeps the existing complete rows (those
    /// counted by `/time` and `/history/time`) and drops any partial row after them.
    /// The file is unsealed (its content digest removed) until [`CreepWriter::seal`].
    pub fn open_append(path: &Path) -> Result<Self> {
        let (r, _) = H5In::open(path, STAGE_CREEP, true)?;
        super::digest::unseal(&r.file).map_err(|e| Error::io(path, format!("cannot remove the content digest: {e}")))?;
        let l = creep_layout(&r)?;
        let cols: Vec<&Column> = l.columns.iter().map(|(c, _)| *c).collect();
        let mut w = CreepWriter {
            path: path.to_path_buf(),
            n: l.n,
            fields: fields_of(&cols),
            columns: l.columns,
            time: l.time,
            history_names: l.history_names,
            history: l.history,
            history_time: l.history_time,
            k: l.k,
            m: l.m,
            file: r.file,
            surface: None,
        };
        let surface_rows = l.surface.as_ref().map(|s| s.k_rows).unwrap_or([l.k; 3]);
        w.surface = l.surface;
        if l.k_rows.iter().chain(&surface_rows).any(|&kc| kc != l.k) || l.m_rows.iter().any(|&mh| mh != l.m) {
            w.truncate(l.k, l.m)?;
        }
        Ok(w)
    }

    fn err(&self, what: &str, e: impl std::fmt::Display) -> Error {
        Error::io(&self.path, format!("{what}: {e}"))
    }

    /// Truncates the time series to the first `k_outputs` output rows and `m_history`
    /// history rows (resume after a crash drops rows written after the last checkpoint).
    /// Fails when the file holds fewer rows than that.
    pub fn truncate(&mut self, k_outputs: usize, m_history: usize) -> Result<()> {
        if k_outputs > self.k || m_history > self.m {
            return Err(Error::io(
                &self.path,
                format!(
                    "cannot truncate to {k_outputs} outputs and {m_history} history rows: the file holds only {} and {}",
                    self.k, self.m
                ),
            ));
        }
        let resize = |ds: &Dataset, rows: usize| -> ::hdf5::Result<()> {
            let mut shape = ds.shape();
            if let Some(s) = shape.first_mut() {
                *s = rows;
            }
            ds.resize(shape)
        };
        for (col, ds) in &self.columns {
            resize(ds, k_outputs).map_err(|e| self.err(&format!("cannot truncate /fields/{}", col.name), e))?;
        }
        if let Some(sf) = &self.surface {
            for (name, ds) in sf.datasets() {
                resize(ds, k_outputs).map_err(|e| self.err(&format!("cannot truncate /surface/{name}"), e))?;
            }
        }
        resize(&self.time, k_outputs).map_err(|e| self.err("cannot truncate /time", e))?;
        for (name, ds) in self.history_names.iter().zip(&self.history) {
            resize(ds, m_history).map_err(|e| self.err(&format!("cannot truncate /history/{name}"), e))?;
        }
        resize(&self.history_time, m_history).map_err(|e| self.err("cannot truncate /history/time", e))?;
        self.k = k_outputs;
        self.m = m_history;
        self.flush()
    }

    /// Appends one output row: the time (h), every field of the file and, when the file holds
    /// boundary stresses, `surface` (the same points as at creation).
    pub fn append_output(&mut self, time_h: f64, f: &Fields, c: &CreepStrains, surface: &SurfaceStress) -> Result<()> {
        let cols: Vec<&Column> = self.columns.iter().map(|(c, _)| *c).collect();
        column_rows(&self.path, &cols, f, c, Some(self.n))?;
        let k = self.k;
        let expected = self.surface.as_ref().map_or(0, |s| s.s);
        if surface.len() != expected {
            return Err(Error::io(
                &self.path,
                format!("cannot append {} boundary stresses at t = {time_h} h: the file holds {expected} boundary points", surface.len()),
            ));
        }
        if let Some(sf) = &self.surface {
            let grow = |ds: &Dataset| {
                let mut shape = ds.shape();
                shape[0] = k + 1;
                ds.resize(shape)
            };
            let res = grow(&sf.stress)
                .and_then(|_| sf.stress.write_slice::<_, f64, _, _>(surface.stress.as_slice(), (k, .., ..)))
                .and_then(|_| grow(&sf.stress_zz))
                .and_then(|_| sf.stress_zz.write_slice(&surface.stress_zz, (k, ..)))
                .and_then(|_| grow(&sf.von_mises))
                .and_then(|_| sf.von_mises.write_slice(&surface.von_mises, (k, ..)));
            res.map_err(|e| self.err("cannot append to /surface", e))?;
        }
        for (col, ds) in &self.columns {
            let mut shape = ds.shape();
            shape[0] = k + 1;
            let res = ds.resize(shape).and_then(|_| match col.get(f, c) {
                ColumnData::Scalar(v) => ds.write_slice(v, (k, ..)),
                ColumnData::Vec2(v) => ds.write_slice::<_, f64, _, _>(v, (k, .., ..)),
                ColumnData::Sym2(v) => ds.write_slice::<_, f64, _, _>(v, (k, .., ..)),
            });
            res.map_err(|e| self.err(&format!("cannot append to /fields/{}", col.name), e))?;
        }
        append_1d(&self.time, k, time_h).map_err(|e| self.err("cannot append to /time", e))?;
        self.k += 1;
        Ok(())
    }

    /// Appends one history row: the time (h) and one value per history name.
    pub fn append_history(&mut self, time_h: f64, values: &[f64]) -> Result<()> {
        if values.len() != self.history_names.len() {
            return Err(Error::io(
                &self.path,
                format!("cannot append a history row of {} values: the file has {} series", values.len(), self.history_names.len()),
            ));
        }
        let m = self.m;
        for ((name, ds), v) in self.history_names.iter().zip(&self.history).zip(values) {
            append_1d(ds, m, *v).map_err(|e| self.err(&format!("cannot append to /history/{name}"), e))?;
        }
        append_1d(&self.history_time, m, time_h).map_err(|e| self.err("cannot append to /history/time", e))?;
        self.m += 1;
        Ok(())
    }

    /// Seals the file: records `history_csv` (the SHA-256 of history.csv and the rows it
    /// holds, root attributes `history_csv_sha256` and `history_csv_rows`) when given, then the
    /// content digest last, and closes the file. A file appended to and never sealed has no
    /// digest (the pipeline does not trust it).
    pub fn seal(mut self, history_csv: Option<(&str, usize)>) -> Result<()> {
        let res = (|| -> ::hdf5::Result<()> {
            if let Some((digest, rows)) = history_csv {
                put_str(&self.file, HISTORY_CSV_DIGEST, digest)?;
                put_u64(&self.file, HISTORY_CSV_ROWS, rows as u64)?;
            }
            super::digest::seal(&self.file)
        })();
        res.map_err(|e| self.err("cannot write the content digest", e))?;
        self.flush()
    }

    /// Flushes the file to the storage medium.
    pub fn flush(&mut self) -> Result<()> {
        self.file.flush().map_err(|e| self.err("cannot flush", e))
    }

    /// (outputs, history rows) held by the file.
    pub fn counts(&self) -> (usize, usize) {
        (self.k, self.m)
    }

    /// The fields of the file (as `output.fields` entries).
    pub fn fields(&self) -> &[Field] {
        &self.fields
    }

    /// The history series, in file order.
    pub fn history_names(&self) -> &[String] {
        &self.history_names
    }

    /// Number of particles of every output row.
    pub fn n_particles(&self) -> usize {
        self.n
    }
}

pub(super) fn append_1d(ds: &Dataset, at: usize, v: f64) -> ::hdf5::Result<()> {
    ds.resize([at + 1])?;
    ds.write_slice(&[v], at..at + 1)
}

/// A `creep.h5` open for reading: its digest checked once (on open), then any output read
/// without checking it again (`results.vtkhdf` reads every output).
pub struct CreepReader {
    r: H5In,
    l: CreepLayout,
}

impl CreepReader {
    /// Opens `creep.h5`, checks its stage, layout and content digest (when it has one).
    pub fn open(path: &Path) -> Result<Self> {
        let (r, _) = H5In::open(path, STAGE_CREEP, false)?;
        let l = creep_layout(&r)?;
        Ok(CreepReader { r, l })
    }

    /// [`CreepReader::open`] requiring the digest: a file without one is
    /// [`Error::Untrusted`](crate::Error::Untrusted) too.
    pub fn open_trusted(path: &Path) -> Result<Self> {
        let (r, _) = H5In::open_trusted(path, STAGE_CREEP)?;
        let l = creep_layout(&r)?;
        Ok(CreepReader { r, l })
    }

    /// The output times `/time` and the history times `/history/time` (h).
    pub fn times(&self) -> Result<(Vec<f64>, Vec<f64>)> {
        let t = self.r.read_all(&self.l.time, "time")?;
        let h = self.r.read_all(&self.l.history_time, "history/time")?;
        Ok((t, h))
    }

    fn output(&self, k: usize) -> Result<()> {
        if k >= self.l.k {
            return Err(self.r.input(format!("output {k} does not exist: the file holds {} outputs", self.l.k)));
        }
        Ok(())
    }

    /// Output `k`: its time (h), fields and creep strains (empty Vecs for the fields the file
    /// does not hold).
    pub fn frame(&self, k: usize) -> Result<(f64, Fields, CreepStrains)> {
        let (r, l) = (&self.r, &self.l);
        self.output(k)?;
        let t = l.time.read_slice_1d::<f64, _>(k..k + 1).map_err(|e| r.read_err("time", e))?;
        let time = t.iter().copied().next().unwrap_or(f64::NAN);
        let mut f = Fields::default();
        let mut c = CreepStrains::default();
        for (col, ds) in &l.columns {
            let v: Vec<f64> = if col.tail().is_empty() {
                ds.read_slice_1d::<f64, _>((k, ..)).map(|a| a.iter().copied().collect())
            } else {
                ds.read_slice_2d::<f64, _>((k, .., ..)).map(|a| a.iter().copied().collect())
            }
            .map_err(|e| r.read_err(&format!("fields/{}", col.name), e))?;
            col.set(&mut f, &mut c, v);
        }
        Ok((time, f, c))
    }

    /// The boundary stresses of output `k` (empty when the file has none).
    pub fn surface(&self, k: usize) -> Result<SurfaceStress> {
        let r = &self.r;
        self.output(k)?;
        let Some(sf) = &self.l.surface else { return Ok(SurfaceStress::default()) };
        let points = SurfacePoints::read(r)?;
        r.rows_match(&[("surface/particle", points.len()), ("surface/stress", sf.s)])?;
        let stress: Vec<f64> = sf
            .stress
            .read_slice_2d::<f64, _>((k, .., ..))
            .map(|a| a.iter().copied().collect())
            .map_err(|e| r.read_err("surface/stress", e))?;
        let stress_zz: Vec<f64> =
            sf.stress_zz.read_slice_1d::<f64, _>((k, ..)).map(|a| a.to_vec()).map_err(|e| r.read_err("surface/stress_zz", e))?;
        let von_mises: Vec<f64> =
            sf.von_mises.read_slice_1d::<f64, _>((k, ..)).map(|a| a.to_vec()).map_err(|e| r.read_err("surface/von_mises", e))?;
        Ok(points.with_values(&stress, stress_zz, von_mises))
    }

    /// The history: the series names, the times (h) and one series per name (`values[j][i]`
    /// is series `j` at time `i`).
    #[allow(clippy::type_complexity)] // the signature the pipeline uses
    pub fn history(&self) -> Result<(Vec<String>, Vec<f64>, Vec<Vec<f64>>)> {
        let (r, l) = (&self.r, &self.l);
        let time = r.read_all(&l.history_time, "history/time")?;
        let mut values = Vec::with_capacity(l.history.len());
        for (name, ds) in l.history_names.iter().zip(&l.history) {
            let mut v: Vec<f64> = r.read_all(ds, &format!("history/{name}"))?;
            v.truncate(l.m);
            values.push(v);
        }
        Ok((l.history_names.clone(), time, values))
    }
}

/// The output times `/time` and the history times `/history/time` of `creep.h5` (h).
pub fn read_creep_times(path: &Path) -> Result<(Vec<f64>, Vec<f64>)> {
    CreepReader::open(path)?.times()
}

/// Output `k` of `creep.h5`: its time (h), fields and creep strains (empty Vecs for the
/// fields the file does not hold). Checks the digest of the whole file: use a [`CreepReader`]
/// to read several outputs.
pub fn read_creep_frame(path: &Path, k: usize) -> Result<(f64, Fields, CreepStrains)> {
    CreepReader::open(path)?.frame(k)
}

/// The boundary stresses of output `k` of `creep.h5` (empty when the file has none).
pub fn read_creep_surface(path: &Path, k: usize) -> Result<SurfaceStress> {
    CreepReader::open(path)?.surface(k)
}

/// The history of `creep.h5`: the series names, the times (h) and one series per name
/// (`values[j][i]` is series `j` at time `i`).
#[allow(clippy::type_complexity)] // the signature the pipeline uses
pub fn read_history(path: &Path) -> Result<(Vec<String>, Vec<f64>, Vec<Vec<f64>>)> {
    CreepReader::open(path)?.history()
}

/// Writes one output frame (time and fields of every particle; atomic). The frames of a
/// running march live in `frames/`; `creep.h5` is assembled from them when the march ends.
/// The boundary stresses (`surface`, when not empty) go to `/surface` as in `preload.h5`.
pub fn write_frame(
    path: &Path,
    meta: &FileMeta,
    time_h: f64,
    f: &Fields,
    c: &CreepStrains,
    surface: &SurfaceStress,
    fields: &[Field],
) -> Result<()> {
    check_stage(path, meta, STAGE_FRAME)?;
    let cols = columns_for(fields, true);
    column_rows(path, &cols, f, c, None)?;
    atomic_write(path, |file| {
        put_meta(file, meta, STAGE_FRAME)?;
        put_f64(file, "time", time_h)?;
        let g = file.create_group("fields")?;
        // The particle count, also when no field is written (`output.fields: []`).
        put_u64(&g, "n_particles", f.u.len() as u64)?;
        for col in &cols {
            put_ds(&g, col.name, col.get(f, c).flat(), col.tail(), col.unit)?;
        }
        put_surface(file, surface)?;
        Ok(())
    })
}

/// The boundary stresses of an output frame (`/surface`; empty when it has none).
pub fn read_frame_surface(path: &Path) -> Result<SurfaceStress> {
    let (r, _) = H5In::open(path, STAGE_FRAME, false)?;
    read_surface_group(&r)
}

/// The number of particles of an output frame (`/fields` attribute `n_particles`; frames
/// written before it have the rows of `/fields/U`).
pub fn frame_particles(path: &Path) -> Result<usize> {
    let (r, _) = H5In::open(path, STAGE_FRAME, false)?;
    let g = r.group("fields")?;
    if g.attr("n_particles").is_ok() {
        return Ok(attr_num::<u64>(path, &g, "/fields", "n_particles")? as usize);
    }
    Ok(r.read::<f64>("fields/U", &[2])?.0)
}

/// An output frame read whole by [`read_trusted_frame`].
#[derive(Debug, Clone, Default)]
pub struct Frame {
    /// Output time (h).
    pub time: f64,
    /// `/fields` attribute `n_particles`.
    pub n_particles: usize,
    pub fields: Fields,
    pub creep: CreepStrains,
    pub surface: SurfaceStress,
}

/// Reads an output frame whole, its content digest required (one pass over the file): what
/// the pipeline assembles into creep.h5.
pub fn read_trusted_frame(path: &Path) -> Result<Frame> {
    let (r, _) = H5In::open_trusted(path, STAGE_FRAME)?;
    let (time, fields, creep) = frame_fields(&r)?;
    let g = r.group("fields")?;
    let n_particles = attr_num::<u64>(path, &g, "/fields", "n_particles")? as usize;
    Ok(Frame { time, n_particles, fields, creep, surface: read_surface_group(&r)? })
}

/// Reads an output frame: its time and fields (empty Vecs for those not written).
pub fn read_frame(path: &Path) -> Result<(FileMeta, f64, Fields, CreepStrains)> {
    let (r, meta) = H5In::open(path, STAGE_FRAME, false)?;
    let (time, f, c) = frame_fields(&r)?;
    Ok((meta, time, f, c))
}

fn frame_fields(r: &H5In) -> Result<(f64, Fields, CreepStrains)> {
    let path = &r.path;
    let time: f64 = attr_num(path, &r.file, "/", "time")?;
    r.group("fields")?;
    let mut f = Fields::default();
    let mut c = CreepStrains::default();
    let mut rows = Vec::new();
    for col in &COLUMNS {
        let name = format!("fields/{}", col.name);
        if r.exists(&name) {
            let (n, v) = r.read::<f64>(&name, col.tail())?;
            col.set(&mut f, &mut c, v);
            rows.push((name, n));
        }
    }
    r.rows_match(&rows)?;
    Ok((time, f, c))
}
