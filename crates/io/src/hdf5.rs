//! The HDF5 schema `mpscreep/1`, in one place: every file, dataset, attribute, shape, unit and
//! filter the pipeline reads or writes (documented for users in `docs/file-format.md`).
//!
//! - Every file carries the root attributes of [`FileMeta`] plus `schema` = [`SCHEMA`]; every
//!   reader checks `schema` and `stage` first and says clearly what it found.
//! - Every dataset is chunked (≤ 1 MiB per chunk), shuffled, deflated and protected by the
//!   Fletcher32 checksum filter, and carries a `unit` attribute. Axis 0 of every dataset is
//!   extendable.
//! - Strings (attributes) are variable-length UTF-8, which h5py reads as `str`.
//! - The static files (`particles.h5`, `neighbors.h5`, `preload.h5`) and the first version of
//!   `creep.h5` are written through [`atomic_write`]: a temporary file, flushed, fsynced and
//!   renamed, so a crash never leaves a half file under the final name. `creep.h5` is then
//!   appended in place by [`CreepWriter`].
//!
//! Bad files never panic: a missing file or a file that is not ours (no HDF5 signature, no or
//! another `schema`, another `stage`, a missing dataset, a wrong shape or type) is an
//! [`Error::Input`]; a file that has the HDF5 signature but cannot be read (truncated, corrupt,
//! checksum mismatch) or cannot be written is an [`Error::Io`]. libhdf5's own error stacks are
//! never printed: hdf5-metno switches libhdf5's automatic error printing off when the library is
//! initialised and before the first call of every thread (`hdf5::silence_errors(true)` in its
//! `sync`), so users see only these messages.

use std::fs;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use ::hdf5::file::FileCloseDegree;
use ::hdf5::filters::Filter;
use ::hdf5::types::{IntSize, TypeDescriptor, VarLenAscii, VarLenUnicode};
use ::hdf5::{Attribute, Dataset, Extent, File, Group, H5Type, Location};

use crate::error::{Error, Result};
use mpscreep_core::fields::{columns_for, fields_of, Column, ColumnData, CreepStrains, Field, Fields, SolverStats, COLUMNS};
use mpscreep_core::kernel::{Lattice, SchemeKind};
use mpscreep_core::math::{Mat2, Vec2};
use mpscreep_core::neighbors::NeighborTable;
use mpscreep_core::particles::{Kind, ParticleSet};
use mpscreep_core::recovery::SurfaceStress;

/// The schema this build writes and the only one it reads.
pub const SCHEMA: &str = "mpscreep/1";

/// Value of the root attribute `stage` of `particles.h5`.
pub const STAGE_GENERATE: &str = "generate";
/// Value of the root attribute `stage` of `neighbors.h5`.
pub const STAGE_NEIGHBORS: &str = "neighbors";
/// Value of the root attribute `stage` of `preload.h5`.
pub const STAGE_PRELOAD: &str = "preload";
/// Value of the root attribute `stage` of `creep.h5`.
pub const STAGE_CREEP: &str = "creep";
/// Stage attribute of an output frame of a running creep march (`frames/frame-K.h5`).
pub const STAGE_FRAME: &str = "creep-frame";
/// Stage attribute of `results.vtkhdf` (VTK's schema under `/VTKHDF`, see [`crate::io::vtkhdf`]).
pub const STAGE_RESULTS: &str = "results";
/// Stage attribute of a restart checkpoint (`restart/checkpoint-S.h5`).
pub const STAGE_CHECKPOINT: &str = "creep-checkpoint";
/// Stage attribute of a chunk of the march's history (`restart/history-A-B.h5`, rows A..B).
pub const STAGE_HISTORY: &str = "creep-history";

/// Target size of one chunk (bytes).
const CHUNK_BYTES: usize = 1 << 20;
/// Rows per chunk of the 1-D time axes `/time` and `/history/*`.
const TIME_CHUNK: usize = 1024;
/// Deflate (gzip) level of every dataset.
const DEFLATE_LEVEL: u8 = 4;
/// Largest block `verify_file` reads at once (bytes).
const VERIFY_BLOCK_BYTES: usize = 64 << 20;
/// The 8-byte signature that starts an HDF5 superblock (at offset 0, 512, 1024, 2048, …).
const HDF5_SIGNATURE: [u8; 8] = [0x89, b'H', b'D', b'F', b'\r', b'\n', 0x1a, b'\n'];

/// Root attributes of every file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FileMeta {
    /// `generate`, `neighbors`, `preload` or `creep`. The writers fill it in when empty and
    /// refuse a stage other than their own.
    pub stage: String,
    /// Hash of the stage's inputs (the part of the scene it reads plus the hash of the
    /// checkpoint it read).
    pub inputs_hash: String,
    pub code_version: String,
    /// `""` when unknown.
    pub git_commit: String,
    pub host: String,
    /// The resolved scene as YAML text (all defaults filled in).
    pub scene: String,
    /// RFC 3339 UTC time of writing.
    pub created: String,
}

// ---------------------------------------------------------------------------------------------
// The per-particle result columns of preload.h5 and creep.h5: [`COLUMNS`] of the core
// ---------------------------------------------------------------------------------------------

fn to_vec2(v: &[f64]) -> Vec<Vec2> {
    v.chunks_exact(2).map(|c| [c[0], c[1]]).collect()
}
fn to_mat2(v: &[f64]) -> Vec<Mat2> {
    v.chunks_exact(4).map(|c| [[c[0], c[1]], [c[2], c[3]]]).collect()
}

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

// ---------------------------------------------------------------------------------------------
// Writing helpers (inside an `atomic_write` closure: hdf5 errors only)
// ---------------------------------------------------------------------------------------------

fn h5err(msg: impl std::fmt::Display) -> ::hdf5::Error {
    ::hdf5::Error::Internal(msg.to_string())
}

fn vlu(name: &str, value: &str) -> ::hdf5::Result<VarLenUnicode> {
    VarLenUnicode::from_str(value).map_err(|e| h5err(format!("attribute `{name}`: {e}")))
}

fn put_str(loc: &Location, name: &str, value: &str) -> ::hdf5::Result<()> {
    let v = vlu(name, value)?;
    loc.new_attr::<VarLenUnicode>().shape(()).create(name)?.write_scalar(&v)
}

fn put_strs(loc: &Location, name: &str, values: &[String]) -> ::hdf5::Result<()> {
    let v = values.iter().map(|s| vlu(name, s)).collect::<::hdf5::Result<Vec<_>>>()?;
    let attr = loc.new_attr::<VarLenUnicode>().shape([v.len()]).create(name)?;
    if !v.is_empty() {
        attr.write_raw(&v)?;
    }
    Ok(())
}

fn put_f64(loc: &Location, name: &str, value: f64) -> ::hdf5::Result<()> {
    loc.new_attr::<f64>().shape(()).create(name)?.write_scalar(&value)
}

fn put_u64(loc: &Location, name: &str, value: u64) -> ::hdf5::Result<()> {
    loc.new_attr::<u64>().shape(()).create(name)?.write_scalar(&value)
}

pub(crate) fn put_meta(file: &File, meta: &FileMeta, stage: &str) -> ::hdf5::Result<()> {
    put_str(file, "schema", SCHEMA)?;
    put_str(file, "stage", stage)?;
    put_str(file, "inputs_hash", &meta.inputs_hash)?;
    put_str(file, "code_version", &meta.code_version)?;
    put_str(file, "git_commit", &meta.git_commit)?;
    put_str(file, "host", &meta.host)?;
    put_str(file, "created", &meta.created)?;
    put_str(file, "scene", &meta.scene)
}

/// Rows of `row_bytes` bytes per chunk: at most [`CHUNK_BYTES`] per chunk, the `rows` split
/// into chunks of equal size (no mostly empty edge chunk), at least 1.
fn chunk_rows(row_bytes: usize, rows: usize) -> usize {
    let max_rows = (CHUNK_BYTES / row_bytes.max(1)).max(1);
    let chunks = rows.div_ceil(max_rows).max(1);
    rows.div_ceil(chunks).max(1)
}

/// A static dataset `[n, tail…]` filled with `data` (row-major), chunked, shuffled, deflated,
/// checksummed, with a `unit` attribute. Axis 0 is extendable (so that n = 0 works).
fn put_ds<T: H5Type>(g: &Group, name: &str, data: &[T], tail: &[usize], unit: &str) -> ::hdf5::Result<Dataset> {
    let per_row: usize = tail.iter().product();
    let n = data.len() / per_row.max(1);
    if n * per_row != data.len() {
        return Err(h5err(format!("{name}: {} values do not fill rows of {per_row}", data.len())));
    }
    let mut shape = vec![Extent::new(n, None)];
    shape.extend(tail.iter().map(|&d| Extent::fixed(d)));
    let mut chunk = vec![chunk_rows(per_row * std::mem::size_of::<T>(), n)];
    chunk.extend_from_slice(tail);
    let ds = g.new_dataset::<T>().chunk(chunk).shape(shape).shuffle().deflate(DEFLATE_LEVEL).fletcher32().create(name)?;
    if n > 0 {
        ds.write_raw(data)?;
    }
    put_str(&ds, "unit", unit)?;
    Ok(ds)
}

/// An empty time series `[0, inner…]`, extendable along axis 0, one output per chunk along
/// axis 0 and ≤ [`CHUNK_BYTES`] per chunk (all particles in one chunk up to 43 690 particles
/// for 3 components, 65 536 for 2, 131 072 for 1; more particles are split evenly).
fn new_series(g: &Group, name: &str, inner: &[usize], unit: &str) -> ::hdf5::Result<Dataset> {
    let mut shape = vec![Extent::new(0, None)];
    shape.extend(inner.iter().map(|&d| Extent::fixed(d)));
    let chunk = match inner {
        [] => vec![TIME_CHUNK],
        [n, tail @ ..] => {
            let per_row: usize = tail.iter().product::<usize>() * std::mem::size_of::<f64>();
            let mut c = vec![1, chunk_rows(per_row, *n)];
            c.extend_from_slice(tail);
            c
        }
    };
    let ds = g.new_dataset::<f64>().chunk(chunk).shape(shape).shuffle().deflate(DEFLATE_LEVEL).fletcher32().create(name)?;
    put_str(&ds, "unit", unit)?;
    Ok(ds)
}

// ---------------------------------------------------------------------------------------------
// Atomic write
// ---------------------------------------------------------------------------------------------

/// Removes the temporary file unless disarmed (also on a panic of the writer closure).
struct TmpGuard {
    path: PathBuf,
    armed: bool,
}

impl Drop for TmpGuard {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(&self.path);
        }
    }
}

fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(format!(".tmp-{}", std::process::id()));
    path.with_file_name(name)
}

fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Atomic write helper used by every writer of this module: writes to `<path>.tmp-<pid>`,
/// flushes and closes it, fsyncs it, renames it over `path` and fsyncs the directory. A failed
/// or interrupted write never leaves a half file at `path` and never damages an earlier good
/// file there; the temporary file is removed on failure.
pub fn atomic_write(path: &Path, write: impl FnOnce(&::hdf5::File) -> ::hdf5::Result<()>) -> Result<()> {
    let tmp = tmp_path(path);
    let mut guard = TmpGuard { path: tmp.clone(), armed: true };
    let fail = |what: &str, e: &dyn std::fmt::Display| Error::io(path, format!("{what}: {e}"));
    {
        // Strong close degree: closing the file closes every object the closure may still
        // hold, so that the file is complete on disk before it is fsynced and renamed.
        let file = File::with_options()
            .with_fapl(|p| p.fclose_degree(FileCloseDegree::Strong))
            .create(&tmp)
            .map_err(|e| fail(&format!("cannot create {}", tmp.display()), &e))?;
        write(&file).map_err(|e| fail("cannot write HDF5 file", &e))?;
        file.flush().map_err(|e| fail("cannot flush HDF5 file", &e))?;
        file.close().map_err(|e| fail("cannot close HDF5 file", &e))?;
    }
    fs::File::open(&tmp).and_then(|f| f.sync_all()).map_err(|e| fail(&format!("cannot fsync {}", tmp.display()), &e))?;
    fs::rename(&tmp, path).map_err(|e| fail(&format!("cannot rename {} over it", tmp.display()), &e))?;
    guard.armed = false;
    // The rename is done; a failed directory fsync only weakens durability after power loss.
    fs::File::open(parent_dir(path)).and_then(|d| d.sync_all()).map_err(|e| fail("cannot fsync the directory", &e))?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Reading helpers
// ---------------------------------------------------------------------------------------------

fn input(path: &Path, msg: impl std::fmt::Display) -> Error {
    Error::Input(format!("{}: {msg}", path.display()))
}

/// Checks that `path` exists and starts with the HDF5 signature (at 0, 512, 1024, …).
fn check_signature(path: &Path) -> Result<()> {
    let mut f = match fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(input(path, "no such file")),
        Err(e) => return Err(Error::io(path, format!("cannot open: {e}"))),
    };
    let md = f.metadata().map_err(|e| Error::io(path, format!("cannot stat: {e}")))?;
    if md.is_dir() {
        return Err(input(path, "is a directory, expected an HDF5 file"));
    }
    let len = md.len();
    let mut off = 0u64;
    let mut buf = [0u8; 8];
    while off + 8 <= len {
        f.seek(SeekFrom::Start(off)).and_then(|_| f.read_exact(&mut buf)).map_err(|e| Error::io(path, format!("cannot read: {e}")))?;
        if buf == HDF5_SIGNATURE {
            return Ok(());
        }
        off = if off == 0 { 512 } else { off * 2 };
    }
    Err(input(path, format!("not an HDF5 file (no HDF5 signature); expected a file of schema {SCHEMA}")))
}

/// Opens an existing HDF5 file (read-only, or read/write for appending).
fn open_h5(path: &Path, rw: bool) -> Result<File> {
    check_signature(path)?;
    let r = if rw { File::open_rw(path) } else { File::open(path) };
    r.map_err(|e| Error::io(path, format!("not a readable HDF5 file (truncated or corrupt?): {e}")))
}

/// A string attribute (variable-length UTF-8 or ASCII); `None` when absent.
fn attr_str_opt(path: &Path, loc: &Location, obj: &str, name: &str) -> Result<Option<String>> {
    if !loc.attr_names().map_err(|e| Error::io(path, format!("cannot list attributes of {obj}: {e}")))?.iter().any(|a| a == name) {
        return Ok(None);
    }
    let attr = loc.attr(name).map_err(|e| Error::io(path, format!("cannot open attribute `{name}` of {obj}: {e}")))?;
    match attr_string(&attr) {
        Some(s) => Ok(Some(s)),
        None => Err(input(path, format!("attribute `{name}` of {obj} is not a string"))),
    }
}

fn attr_str(path: &Path, loc: &Location, obj: &str, name: &str) -> Result<String> {
    attr_str_opt(path, loc, obj, name)?.ok_or_else(|| input(path, format!("missing attribute `{name}` on {obj}")))
}

fn attr_string(attr: &Attribute) -> Option<String> {
    if !attr.is_scalar() {
        return None;
    }
    match attr.dtype().and_then(|t| t.to_descriptor()).ok()? {
        TypeDescriptor::VarLenUnicode => attr.read_scalar::<VarLenUnicode>().ok().map(|s| s.as_str().to_owned()),
        TypeDescriptor::VarLenAscii => attr.read_scalar::<VarLenAscii>().ok().map(|s| s.as_str().to_owned()),
        _ => None,
    }
}

fn attr_strs(path: &Path, loc: &Location, obj: &str, name: &str) -> Result<Vec<String>> {
    let attr = loc.attr(name).map_err(|_| input(path, format!("missing attribute `{name}` on {obj}")))?;
    let bad = || input(path, format!("attribute `{name}` of {obj} is not a list of strings"));
    if attr.ndim() != 1 {
        return Err(bad());
    }
    let desc = attr.dtype().and_then(|t| t.to_descriptor()).map_err(|_| bad())?;
    let read = |e: ::hdf5::Error| Error::io(path, format!("cannot read attribute `{name}` of {obj}: {e}"));
    match desc {
        _ if attr.size() == 0 => Ok(Vec::new()),
        TypeDescriptor::VarLenUnicode => {
            Ok(attr.read_raw::<VarLenUnicode>().map_err(read)?.iter().map(|s| s.as_str().to_owned()).collect())
        }
        TypeDescriptor::VarLenAscii => Ok(attr.read_raw::<VarLenAscii>().map_err(read)?.iter().map(|s| s.as_str().to_owned()).collect()),
        _ => Err(bad()),
    }
}

/// A numeric scalar attribute.
fn attr_num<T: H5Type>(path: &Path, loc: &Location, obj: &str, name: &str) -> Result<T> {
    let attr = loc.attr(name).map_err(|_| input(path, format!("missing attribute `{name}` on {obj}")))?;
    let numeric = matches!(
        attr.dtype().and_then(|t| t.to_descriptor()),
        Ok(TypeDescriptor::Float(_) | TypeDescriptor::Unsigned(_) | TypeDescriptor::Integer(_))
    );
    if !numeric || !attr.is_scalar() {
        return Err(input(path, format!("attribute `{name}` of {obj} is not a number")));
    }
    attr.read_scalar::<T>().map_err(|e| input(path, format!("attribute `{name}` of {obj}: {e}")))
}

fn meta_of(path: &Path, file: &File) -> Result<FileMeta> {
    let schema = attr_str_opt(path, file, "/", "schema")?
        .ok_or_else(|| input(path, format!("not an mpscreep file (no root attribute `schema`; expected {SCHEMA})")))?;
    if schema != SCHEMA {
        return Err(input(path, format!("schema {schema} is not supported; this build reads {SCHEMA}")));
    }
    let opt = |name: &str| -> Result<String> { Ok(attr_str_opt(path, file, "/", name)?.unwrap_or_default()) };
    Ok(FileMeta {
        stage: attr_str(path, file, "/", "stage")?,
        inputs_hash: attr_str(path, file, "/", "inputs_hash")?,
        code_version: attr_str(path, file, "/", "code_version")?,
        git_commit: opt("git_commit")?,
        host: opt("host")?,
        scene: attr_str(path, file, "/", "scene")?,
        created: opt("created")?,
    })
}

fn what_file(stage: &str) -> &'static str {
    match stage {
        STAGE_GENERATE => "particles.h5",
        STAGE_NEIGHBORS => "neighbors.h5",
        STAGE_PRELOAD => "preload.h5",
        STAGE_CREEP => "creep.h5",
        STAGE_FRAME => "an output frame (frames/frame-*.h5)",
        STAGE_CHECKPOINT => "a restart checkpoint (restart/checkpoint-*.h5)",
        STAGE_HISTORY => "a history chunk (restart/history-*.h5)",
        STAGE_RESULTS => "results.vtkhdf",
        _ => "an unknown file",
    }
}

/// An open file of ours, of a known stage.
struct H5In {
    path: PathBuf,
    file: File,
}

impl H5In {
    fn open(path: &Path, stage: &str, rw: bool) -> Result<(H5In, FileMeta)> {
        let file = open_h5(path, rw)?;
        let meta = meta_of(path, &file)?;
        if meta.stage != stage {
            return Err(input(
                path,
                format!("is a `{}` file ({}), expected a `{stage}` file ({})", meta.stage, what_file(&meta.stage), what_file(stage)),
            ));
        }
        Ok((H5In { path: path.to_path_buf(), file }, meta))
    }

    fn input(&self, msg: impl std::fmt::Display) -> Error {
        input(&self.path, msg)
    }

    fn exists(&self, name: &str) -> bool {
        // Check each level: H5Lexists fails on a missing intermediate group.
        let mut prefix = String::new();
        for part in name.trim_start_matches('/').split('/') {
            if !prefix.is_empty() {
                prefix.push('/');
            }
            prefix.push_str(part);
            if !self.file.link_exists(&prefix) {
                return false;
            }
        }
        true
    }

    fn group(&self, name: &str) -> Result<Group> {
        if !self.exists(name) {
            return Err(self.input(format!("missing group /{name}")));
        }
        self.file.group(name).map_err(|_| self.input(format!("/{name} is not a group")))
    }

    fn dataset(&self, name: &str) -> Result<Dataset> {
        if !self.exists(name) {
            return Err(self.input(format!("missing dataset /{name}")));
        }
        self.file.dataset(name).map_err(|_| self.input(format!("/{name} is not a dataset")))
    }

    /// Opens `name`, checks its element type is `T` and its shape is `[n, tail…]`; returns it
    /// with n.
    fn checked<T: H5Type>(&self, name: &str, tail: &[usize]) -> Result<(Dataset, usize)> {
        let ds = self.dataset(name)?;
        let want = T::type_descriptor();
        match ds.dtype().and_then(|t| t.to_descriptor()) {
            Ok(d) if d == want => {}
            Ok(d) => return Err(self.input(format!("/{name} has type {d}, expected {want}"))),
            Err(e) => return Err(self.input(format!("/{name} has an unsupported type ({e}), expected {want}"))),
        }
        let shape = ds.shape();
        if shape.len() != 1 + tail.len() || shape[1..] != *tail {
            return Err(self.input(format!("/{name} has shape {shape:?}, expected {}", shape_str("N", tail))));
        }
        let n = shape[0];
        Ok((ds, n))
    }

    /// Reads a whole dataset `[n, tail…]` of type `T`; returns n and the row-major data.
    fn read<T: H5Type>(&self, name: &str, tail: &[usize]) -> Result<(usize, Vec<T>)> {
        let (ds, n) = self.checked::<T>(name, tail)?;
        Ok((n, self.read_all(&ds, name)?))
    }

    fn read_all<T: H5Type>(&self, ds: &Dataset, name: &str) -> Result<Vec<T>> {
        ds.read_raw::<T>().map_err(|e| self.read_err(name, e))
    }

    fn read_err(&self, name: &str, e: ::hdf5::Error) -> Error {
        Error::io(&self.path, format!("cannot read /{name} (corrupt data or checksum mismatch): {e}"))
    }

    /// Checks that the datasets `(name, rows)` all have the same number of rows.
    fn rows_match<S: AsRef<str>>(&self, what: &[(S, usize)]) -> Result<()> {
        if let Some((first, n)) = what.first() {
            for (name, m) in &what[1..] {
                if m != n {
                    return Err(self.input(format!("/{} has {m} rows, /{} has {n}", name.as_ref(), first.as_ref())));
                }
            }
        }
        Ok(())
    }
}

fn shape_str(n: &str, tail: &[usize]) -> String {
    let mut s = format!("[{n}");
    for d in tail {
        s.push_str(&format!(", {d}"));
    }
    s.push(']');
    s
}

fn check_stage(path: &Path, meta: &FileMeta, stage: &str) -> Result<()> {
    if meta.stage.is_empty() || meta.stage == stage {
        Ok(())
    } else {
        Err(Error::io(path, format!("cannot write a `{}` file as {} (stage `{stage}`)", meta.stage, what_file(stage))))
    }
}

// ---------------------------------------------------------------------------------------------
// particles.h5
// ---------------------------------------------------------------------------------------------

fn lattice_name(l: Lattice) -> &'static str {
    match l {
        Lattice::Square => "square",
        Lattice::Hex => "hex",
    }
}

/// Writes `particles.h5` (stage `generate`).
pub fn write_particles(path: &Path, meta: &FileMeta, p: &ParticleSet) -> Result<()> {
    check_stage(path, meta, STAGE_GENERATE)?;
    let n = p.len();
    let lens = [
        ("volume", p.volume.len()),
        ("groups", p.groups.len()),
        ("kind", p.kind.len()),
        ("partner", p.partner.len()),
        ("reflection", p.reflection.len()),
        ("roller", p.roller.len()),
        ("normal", p.normal.len()),
    ];
    if let Some((name, m)) = lens.iter().find(|(_, m)| *m != n) {
        return Err(Error::io(path, format!("cannot write particles: {name} has {m} entries for {n} particles")));
    }
    if p.group_names.len() > 32 {
        return Err(Error::io(path, format!("cannot write particles: {} groups, at most 32 fit the u32 bitmask", p.group_names.len())));
    }
    let kind: Vec<u8> = p.kind.iter().map(|k| *k as u8).collect();
    atomic_write(path, |f| {
        put_meta(f, meta, STAGE_GENERATE)?;
        let g = f.create_group("particles")?;
        put_f64(&g, "spacing", p.spacing)?;
        put_str(&g, "lattice", lattice_name(p.lattice))?;
        put_ds(&g, "position", p.position.as_flattened(), &[2], "m")?;
        put_ds(&g, "volume", &p.volume, &[], "m^3")?;
        let groups = put_ds(&g, "groups", &p.groups, &[], "1")?;
        put_strs(&groups, "group_names", &p.group_names)?;
        put_ds(&g, "kind", &kind, &[], "1")?;
        put_ds(&g, "partner", &p.partner, &[], "1")?;
        put_ds(&g, "reflection", p.reflection.as_flattened().as_flattened(), &[2, 2], "1")?;
        put_ds(&g, "roller", p.roller.as_flattened(), &[2], "1")?;
        put_ds(&g, "normal", p.normal.as_flattened(), &[2], "1")?;
        Ok(())
    })
}

/// Reads `particles.h5`.
pub fn read_particles(path: &Path) -> Result<(FileMeta, ParticleSet)> {
    let (r, meta) = H5In::open(path, STAGE_GENERATE, false)?;
    let g = r.group("particles")?;
    let spacing: f64 = attr_num(path, &g, "/particles", "spacing")?;
    let lattice = match attr_str(path, &g, "/particles", "lattice")?.as_str() {
        "square" => Lattice::Square,
        "hex" => Lattice::Hex,
        other => return Err(r.input(format!("/particles attribute `lattice` is {other:?}, expected \"square\" or \"hex\""))),
    };
    let (n, position) = r.read::<f64>("particles/position", &[2])?;
    let (nv, volume) = r.read::<f64>("particles/volume", &[])?;
    let (gds, ng) = r.checked::<u32>("particles/groups", &[])?;
    let groups = r.read_all(&gds, "particles/groups")?;
    let group_names = attr_strs(path, &gds, "/particles/groups", "group_names")?;
    let (nk, kind) = r.read::<u8>("particles/kind", &[])?;
    let (np, partner) = r.read::<u32>("particles/partner", &[])?;
    let (nr, reflection) = r.read::<f64>("particles/reflection", &[2, 2])?;
    let (nro, roller) = r.read::<f64>("particles/roller", &[2])?;
    // `normal` came with boundary-conforming particles; files written before it have none.
    let (nno, normal) =
        if r.file.link_exists("particles/normal") { r.read::<f64>("particles/normal", &[2])? } else { (n, vec![0.0; 2 * n]) };
    r.rows_match(&[
        ("particles/normal", nno),
        ("particles/position", n),
        ("particles/volume", nv),
        ("particles/groups", ng),
        ("particles/kind", nk),
        ("particles/partner", np),
        ("particles/reflection", nr),
        ("particles/roller", nro),
    ])?;
    let kind = kind
        .iter()
        .enumerate()
        .map(|(i, &k)| Kind::from_u8(k).ok_or_else(|| r.input(format!("/particles/kind[{i}] = {k}, expected 0, 1 or 2"))))
        .collect::<Result<Vec<_>>>()?;
    if let Some((i, j)) = partner.iter().enumerate().find(|(_, &j)| j as usize >= n) {
        return Err(r.input(format!("/particles/partner[{i}] = {j} is not a particle index (N = {n})")));
    }
    let p = ParticleSet {
        position: to_vec2(&position),
        volume,
        groups,
        group_names,
        kind,
        partner,
        reflection: to_mat2(&reflection),
        roller: to_vec2(&roller),
        normal: to_vec2(&normal),
        spacing,
        lattice,
    };
    Ok((meta, p))
}

// ---------------------------------------------------------------------------------------------
// neighbors.h5
// ---------------------------------------------------------------------------------------------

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

// ---------------------------------------------------------------------------------------------
// preload.h5
// ---------------------------------------------------------------------------------------------

/// Checks that every column has `n` rows; returns n (0 without columns).
fn column_rows(path: &Path, cols: &[&Column], f: &Fields, c: &CreepStrains, n: Option<usize>) -> Result<usize> {
    let mut n = n;
    for col in cols {
        let rows = col.get(f, c).rows();
        match n {
            None => n = Some(rows),
            Some(m) if m != rows => {
                return Err(Error::io(path, format!("cannot write /fields/{}: {rows} rows, expected {m}", col.name)));
            }
            _ => {}
        }
    }
    Ok(n.unwrap_or(0))
}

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
        if !surface.is_empty() {
            let g = file.create_group("surface")?;
            put_ds(&g, "particle", &surface.particle, &[], "1")?;
            put_ds(&g, "point", surface.point.as_flattened(), &[2], "m")?;
            put_ds(&g, "normal", surface.normal.as_flattened(), &[2], "1")?;
            put_ds(&g, "stress", surface.stress.as_flattened(), &[3], "MPa")?;
            put_ds(&g, "stress_zz", &surface.stress_zz, &[], "MPa")?;
            put_ds(&g, "von_mises", &surface.von_mises, &[], "MPa")?;
            let linear: Vec<u8> = surface.linear.iter().map(|&b| b as u8).collect();
            put_ds(&g, "linear", &linear, &[], "1")?;
        }
        Ok(())
    })
}

/// Reads the boundary stresses of `preload.h5` (`/surface`; empty when it has none).
pub fn read_surface(path: &Path) -> Result<SurfaceStress> {
    let (r, _) = H5In::open(path, STAGE_PRELOAD, false)?;
    if !r.file.link_exists("surface") {
        return Ok(SurfaceStress::default());
    }
    let (n, particle) = r.read::<u32>("surface/particle", &[])?;
    let (np, point) = r.read::<f64>("surface/point", &[2])?;
    let (nn, normal) = r.read::<f64>("surface/normal", &[2])?;
    let (ns, stress) = r.read::<f64>("surface/stress", &[3])?;
    let (nz, stress_zz) = r.read::<f64>("surface/stress_zz", &[])?;
    let (nv, von_mises) = r.read::<f64>("surface/von_mises", &[])?;
    let (nl, linear) = r.read::<u8>("surface/linear", &[])?;
    r.rows_match(&[
        ("surface/particle", n),
        ("surface/point", np),
        ("surface/normal", nn),
        ("surface/stress", ns),
        ("surface/stress_zz", nz),
        ("surface/von_mises", nv),
        ("surface/linear", nl),
    ])?;
    Ok(SurfaceStress {
        particle,
        point: to_vec2(&point),
        normal: to_vec2(&normal),
        stress: stress.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        stress_zz,
        von_mises,
        linear: linear.iter().map(|&b| b != 0).collect(),
    })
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

// ---------------------------------------------------------------------------------------------
// creep.h5
// ---------------------------------------------------------------------------------------------

/// What a `creep.h5` holds, found from its datasets (no data read).
struct CreepLayout {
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
}

fn creep_layout(r: &H5In) -> Result<CreepLayout> {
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
    Ok(CreepLayout { n, columns, time, k, k_rows, history_names, history, history_time, m, m_rows })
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
    k: usize,
    m: usize,
}

impl CreepWriter {
    /// Creates `creep.h5` (stage `creep`; atomically, replacing an older file) with empty,
    /// extendable series for `fields` (eps_c ↔ eps_c1, eps_c2, eps_c3; stress ↔ stress and
    /// stress_zz) and one history series per name, then opens it for appending.
    pub fn create(path: &Path, meta: &FileMeta, n_particles: usize, fields: &[Field], history_names: &[String]) -> Result<Self> {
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
            Ok(())
        })?;
        Self::open_append(path)
    }

    /// Reopens `creep.h5` for appending (resume): keeps the existing complete rows (those
    /// counted by `/time` and `/history/time`) and drops any partial row after them.
    pub fn open_append(path: &Path) -> Result<Self> {
        let (r, _) = H5In::open(path, STAGE_CREEP, true)?;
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
        };
        if l.k_rows.iter().any(|&kc| kc != l.k) || l.m_rows.iter().any(|&mh| mh != l.m) {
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
        resize(&self.time, k_outputs).map_err(|e| self.err("cannot truncate /time", e))?;
        for (name, ds) in self.history_names.iter().zip(&self.history) {
            resize(ds, m_history).map_err(|e| self.err(&format!("cannot truncate /history/{name}"), e))?;
        }
        resize(&self.history_time, m_history).map_err(|e| self.err("cannot truncate /history/time", e))?;
        self.k = k_outputs;
        self.m = m_history;
        self.flush()
    }

    /// Appends one output row: the time (h) and every field of the file.
    pub fn append_output(&mut self, time_h: f64, f: &Fields, c: &CreepStrains) -> Result<()> {
        let cols: Vec<&Column> = self.columns.iter().map(|(c, _)| *c).collect();
        column_rows(&self.path, &cols, f, c, Some(self.n))?;
        let k = self.k;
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

fn append_1d(ds: &Dataset, at: usize, v: f64) -> ::hdf5::Result<()> {
    ds.resize([at + 1])?;
    ds.write_slice(&[v], at..at + 1)
}

/// The output times `/time` and the history times `/history/time` of `creep.h5` (h).
pub fn read_creep_times(path: &Path) -> Result<(Vec<f64>, Vec<f64>)> {
    let (r, _) = H5In::open(path, STAGE_CREEP, false)?;
    let l = creep_layout(&r)?;
    let t = r.read_all(&l.time, "time")?;
    let h = r.read_all(&l.history_time, "history/time")?;
    Ok((t, h))
}

/// Output `k` of `creep.h5`: its time (h), fields and creep strains (empty Vecs for the
/// fields the file does not hold).
pub fn read_creep_frame(path: &Path, k: usize) -> Result<(f64, Fields, CreepStrains)> {
    let (r, _) = H5In::open(path, STAGE_CREEP, false)?;
    let l = creep_layout(&r)?;
    if k >= l.k {
        return Err(r.input(format!("output {k} does not exist: the file holds {} outputs", l.k)));
    }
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

/// The history of `creep.h5`: the series names, the times (h) and one series per name
/// (`values[j][i]` is series `j` at time `i`).
#[allow(clippy::type_complexity)] // the signature the pipeline uses
pub fn read_history(path: &Path) -> Result<(Vec<String>, Vec<f64>, Vec<Vec<f64>>)> {
    let (r, _) = H5In::open(path, STAGE_CREEP, false)?;
    let l = creep_layout(&r)?;
    let m = l.m;
    let time = r.read_all(&l.history_time, "history/time")?;
    let mut values = Vec::with_capacity(l.history.len());
    for (name, ds) in l.history_names.iter().zip(&l.history) {
        let mut v: Vec<f64> = r.read_all(ds, &format!("history/{name}"))?;
        v.truncate(m);
        values.push(v);
    }
    Ok((l.history_names, time, values))
}

// ---------------------------------------------------------------------------------------------
// Meta, inspect, verify
// ---------------------------------------------------------------------------------------------

/// Reads only the root attributes, checking `schema`: a clear [`Error::Input`] naming the file,
/// the version found and the one accepted when it differs, or when the file is not HDF5 / not
/// ours; [`Error::Io`] when it has the HDF5 signature but cannot be read.
pub fn read_meta(path: &Path) -> Result<FileMeta> {
    let file = open_h5(path, false)?;
    meta_of(path, &file)
}

/// Every dataset of the file, depth first, groups in name order.
fn all_datasets(g: &Group, out: &mut Vec<Dataset>) -> ::hdf5::Result<()> {
    out.extend(g.datasets()?);
    for sub in g.groups()? {
        all_datasets(&sub, out)?;
    }
    Ok(())
}

fn all_groups(g: &Group, out: &mut Vec<Group>) -> ::hdf5::Result<()> {
    for sub in g.groups()? {
        out.push(sub.clone());
        all_groups(&sub, out)?;
    }
    Ok(())
}

fn filter_str(f: &Filter) -> String {
    match f {
        Filter::Deflate(l) => format!("deflate({l})"),
        Filter::Shuffle => "shuffle".into(),
        Filter::Fletcher32 => "fletcher32".into(),
        other => format!("{other:?}"),
    }
}

/// A short text of an attribute's value.
fn attr_value_str(attr: &Attribute) -> String {
    let desc = match attr.dtype().and_then(|t| t.to_descriptor()) {
        Ok(d) => d,
        Err(_) => return "(unsupported type)".into(),
    };
    if let Some(s) = attr_string(attr) {
        let lines = s.lines().count();
        return if lines > 1 || s.len() > 100 { format!("({lines} lines, {} bytes of text)", s.len()) } else { format!("{s:?}") };
    }
    let scalar = attr.is_scalar();
    let list = |v: Vec<String>| {
        if scalar {
            v.join("")
        } else {
            format!("[{}]", v.join(", "))
        }
    };
    let shown = match desc {
        TypeDescriptor::Float(_) => attr.read_raw::<f64>().map(|v| list(v.iter().map(|x| x.to_string()).collect())),
        TypeDescriptor::Unsigned(_) => attr.read_raw::<u64>().map(|v| list(v.iter().map(|x| x.to_string()).collect())),
        TypeDescriptor::Integer(_) => attr.read_raw::<i64>().map(|v| list(v.iter().map(|x| x.to_string()).collect())),
        TypeDescriptor::VarLenUnicode if attr.size() > 0 => {
            attr.read_raw::<VarLenUnicode>().map(|v| list(v.iter().map(|x| format!("{:?}", x.as_str())).collect()))
        }
        TypeDescriptor::VarLenAscii if attr.size() > 0 => {
            attr.read_raw::<VarLenAscii>().map(|v| list(v.iter().map(|x| format!("{:?}", x.as_str())).collect()))
        }
        _ if attr.size() == 0 => Ok("[]".into()),
        d => Ok(format!("({d} {:?})", attr.shape())),
    };
    shown.unwrap_or_else(|e| format!("(unreadable: {e})"))
}

/// Human-readable summary for `mpscreep inspect`: schema, stage, hashes, code version, every
/// group's attributes and every dataset with shape, dtype, chunks, filters and unit. A file of
/// another schema, or an HDF5 file that is not ours, is refused (`Error::Input`).
pub fn inspect(path: &Path) -> Result<String> {
    use std::fmt::Write;
    let file = open_h5(path, false)?;
    let fail = |e: ::hdf5::Error| Error::io(path, format!("cannot read the file's structure: {e}"));
    let mut s = String::new();
    let _ = writeln!(s, "{}", path.display());
    meta_of(path, &file)?;
    let root_names = file.attr_names().map_err(fail)?;
    let order = ["schema", "stage", "inputs_hash", "code_version", "git_commit", "host", "created", "scene"];
    let mut names: Vec<&str> = order.iter().copied().filter(|n| root_names.iter().any(|r| r == n)).collect();
    names.extend(root_names.iter().map(|n| n.as_str()).filter(|n| !order.contains(n)));
    let width = names.iter().map(|n| n.len()).max().unwrap_or(0);
    for name in names {
        let value = match file.attr(name) {
            Ok(a) => attr_value_str(&a),
            Err(e) => format!("(unreadable: {e})"),
        };
        let _ = writeln!(s, "  {name:width$}  {value}");
    }
    let mut groups = Vec::new();
    all_groups(&file, &mut groups).map_err(fail)?;
    for g in &groups {
        let attrs = g.attr_names().map_err(fail)?;
        let shown: Vec<String> = attrs
            .iter()
            .map(|a| match g.attr(a) {
                Ok(at) => format!("{a} = {}", attr_value_str(&at)),
                Err(e) => format!("{a} = (unreadable: {e})"),
            })
            .collect();
        let _ = writeln!(s, "group {}{}{}", g.name(), if shown.is_empty() { "" } else { ": " }, shown.join(", "));
    }
    let mut datasets = Vec::new();
    all_datasets(&file, &mut datasets).map_err(fail)?;
    let rows: Vec<[String; 6]> = datasets
        .iter()
        .map(|ds| {
            let dtype = ds.dtype().and_then(|t| t.to_descriptor()).map(|d| d.to_string()).unwrap_or_else(|_| "?".into());
            let unit = attr_str_opt(path, ds, "", "unit").ok().flatten().unwrap_or_else(|| "(no unit)".into());
            let chunks = ds.chunk().map(|c| format!("chunks {c:?}")).unwrap_or_else(|| "contiguous".into());
            let filters = ds.filters().iter().map(filter_str).collect::<Vec<_>>().join("+");
            let extra: Vec<String> = ds
                .attr_names()
                .unwrap_or_default()
                .iter()
                .filter(|a| a.as_str() != "unit")
                .map(|a| match ds.attr(a) {
                    Ok(at) => format!("{a} = {}", attr_value_str(&at)),
                    Err(_) => format!("{a} = ?"),
                })
                .collect();
            let filters = if extra.is_empty() { filters } else { format!("{filters}  {}", extra.join(", ")) };
            [ds.name(), dtype, format!("{:?}", ds.shape()), format!("unit {unit}"), chunks, filters]
        })
        .collect();
    let _ = writeln!(s, "datasets:");
    let w: Vec<usize> = (0..5).map(|i| rows.iter().map(|r| r[i].chars().count()).max().unwrap_or(0)).collect();
    for r in &rows {
        let _ = writeln!(
            s,
            "  {:w0$}  {:w1$}  {:w2$}  {:w3$}  {:w4$}  {}",
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            w0 = w[0],
            w1 = w[1],
            w2 = w[2],
            w3 = w[3],
            w4 = w[4]
        );
    }
    Ok(s)
}

/// Reads a dataset of element type `T` completely, in blocks of ≤ [`VERIFY_BLOCK_BYTES`].
fn read_through_as<T: H5Type>(ds: &Dataset) -> ::hdf5::Result<()> {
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

fn read_through(ds: &Dataset) -> ::hdf5::Result<()> {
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

// ---------------------------------------------------------------------------------------------
// Output frames and restart checkpoints of a running creep march
// ---------------------------------------------------------------------------------------------

/// Writes one output frame (time and fields of every particle; atomic). The frames of a
/// running march live in `frames/`; `creep.h5` is assembled from them when the march ends.
pub fn write_frame(path: &Path, meta: &FileMeta, time_h: f64, f: &Fields, c: &CreepStrains, fields: &[Field]) -> Result<()> {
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
        Ok(())
    })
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

/// Reads an output frame: its time and fields (empty Vecs for those not written).
pub fn read_frame(path: &Path) -> Result<(FileMeta, f64, Fields, CreepStrains)> {
    let (r, meta) = H5In::open(path, STAGE_FRAME, false)?;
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
    Ok((meta, time, f, c))
}

/// Writes a restart checkpoint (atomic): the complete march state and every history row so
/// far, so that a resumed run is bit-identical to one never interrupted.
pub fn write_checkpoint(
    path: &Path,
    meta: &FileMeta,
    st: &mpscreep_core::march::MarchState,
    history_names: &[String],
    first_row: usize,
    history: &[(f64, Vec<f64>)],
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

fn flat_rows(history: &[(f64, Vec<f64>)]) -> Vec<f64> {
    history.iter().flat_map(|(t, v)| std::iter::once(*t).chain(v.iter().copied())).collect()
}

fn unflat_rows(rows: &[f64], width: usize) -> HistoryRows {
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
