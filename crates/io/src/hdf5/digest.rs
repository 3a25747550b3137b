//! Content digests (issue 15): every file of the schema written through
//! [`atomic_write`](super::atomic_write) records, as its last write, a SHA-256 digest of all its
//! datasets and attributes, independent of the HDF5 layout (chunking, filters, object order in
//! the file). Every reader checks it; a mismatch is an [`Error::Untrusted`] naming the objects
//! that differ. The canonical input (documented in docs/file-format.md, "Content digests"):
//!
//! ```text
//! input   = "mpscreep-digest/1\n" record*          (records in canonical order)
//! order   = depth first from "/": a group's record, its attributes by name, then its members
//!           by name (a dataset's record followed by its attributes; a group recursively)
//! group   = "G" str(path)
//! dataset = "D" str(path) value
//! attr    = "A" str(owner path) str(name) value    (root: all but content_sha256, content_digests)
//! value   = str(type) u64(ndim) u64(dim)* u64(count) element*
//! type    = "f64" | "f32" | "u8" | "u16" | "u32" | "u64" | "i8" | "i16" | "i32" | "i64" | "str"
//! element = the number, little-endian | str(the UTF-8 text)
//! str(s)  = u64(byte length of s) s;  u64 = 8 bytes little-endian
//! ```
//!
//! The root attribute `content_sha256` is the SHA-256 (lower-case hex) of `input`;
//! `content_digests` lists, per record, `<name> <sha256 of the record>` (name `/g/ds` for a
//! dataset or group, `/g@attr` for an attribute, `/@attr` for a root attribute), so that a
//! mismatch names what differs.

use std::path::Path;

use ::hdf5::types::{FloatSize, IntSize, TypeDescriptor, VarLenAscii, VarLenUnicode};
use ::hdf5::{Container, File, Group, H5Type, Location, LocationType};
use sha2::{Digest, Sha256};

use super::helpers::{attr_str_opt, h5err, open_h5, put_str, put_strs};
use super::verify::VERIFY_BLOCK_BYTES;
use crate::error::{Error, Result};

/// Root attribute: SHA-256 (hex) of the canonical input.
pub const CONTENT_DIGEST: &str = "content_sha256";

/// Root attribute: one `<name> <sha256>` line per record of the canonical input.
pub const CONTENT_DIGESTS: &str = "content_digests";

/// First bytes of the canonical input (its version).
pub const DIGEST_VERSION: &str = "mpscreep-digest/1\n";

use crate::text::hex;
pub use crate::text::sha256_hex;

/// One record of the canonical input: its name and SHA-256 (raw bytes; the record's bytes go
/// into the file's hasher as well).
struct Records {
    whole: Sha256,
    list: Vec<(String, [u8; 32])>,
}

/// A record being built: its bytes go into its own hasher and into the file's.
struct Record<'a> {
    name: String,
    own: Sha256,
    whole: &'a mut Sha256,
}

impl Record<'_> {
    fn update(&mut self, bytes: &[u8]) {
        self.own.update(bytes);
        self.whole.update(bytes);
    }
    fn len(&mut self, n: usize) {
        self.update(&(n as u64).to_le_bytes());
    }
    fn text(&mut self, s: &str) {
        self.len(s.len());
        self.update(s.as_bytes());
    }
    fn head(&mut self, tag: &str, shape: &[usize]) {
        self.text(tag);
        self.len(shape.len());
        for d in shape {
            self.len(*d);
        }
        self.len(shape.iter().product());
    }
}

impl Records {
    fn new() -> Records {
        let mut whole = Sha256::new();
        whole.update(DIGEST_VERSION.as_bytes());
        Records { whole, list: Vec::new() }
    }
    fn record(&mut self, name: String, fill: impl FnOnce(&mut Record) -> ::hdf5::Result<()>) -> ::hdf5::Result<()> {
        let mut r = Record { name, own: Sha256::new(), whole: &mut self.whole };
        fill(&mut r).map_err(|e| h5err(format!("{}: {e}", r.name)))?;
        let Record { name, own, .. } = r;
        self.list.push((name, own.finalize().into()));
        Ok(())
    }
}

/// Numbers as their little-endian bytes.
trait LeBytes: H5Type + Copy {
    const TAG: &'static str;
    fn put(v: &[Self], r: &mut Record);
}

macro_rules! le_bytes {
    ($($t:ty => $tag:literal),*) => {$(
        impl LeBytes for $t {
            const TAG: &'static str = $tag;
            fn put(v: &[Self], r: &mut Record) {
                let mut buf = Vec::with_capacity(v.len() * std::mem::size_of::<$t>());
                for x in v {
                    buf.extend_from_slice(&x.to_le_bytes());
                }
                r.update(&buf);
            }
        }
    )*};
}
le_bytes!(f64 => "f64", f32 => "f32", u8 => "u8", u16 => "u16", u32 => "u32", u64 => "u64",
          i8 => "i8", i16 => "i16", i32 => "i32", i64 => "i64");

/// Visits the values of a dataset of element type `T` in row-major order, in blocks of at most
/// [`VERIFY_BLOCK_BYTES`] (so that neither `verify` nor the digest holds a large dataset whole).
pub(super) fn for_each_block<T: H5Type>(ds: &Container, mut f: impl FnMut(&[T])) -> ::hdf5::Result<()> {
    let shape = ds.shape();
    let total: usize = shape.iter().product();
    let bytes = total * std::mem::size_of::<T>();
    // Attributes are small: always read whole (they support no selections).
    if shape.is_empty() || bytes <= VERIFY_BLOCK_BYTES || shape.len() > 3 {
        f(&ds.read_raw::<T>()?);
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
                    let v = ds.read_slice_1d::<T, _>(a..b)?;
                    f(v.as_slice().ok_or_else(|| h5err("non-contiguous block"))?);
                } else {
                    let v = ds.read_slice_2d::<T, _>((a..b, ..))?;
                    f(v.as_slice().ok_or_else(|| h5err("non-contiguous block"))?);
                }
            }
        }
        _ => {
            for k in 0..n {
                let v = ds.read_slice_2d::<T, _>((k, .., ..))?;
                let s = v.as_slice().ok_or_else(|| h5err("non-contiguous block"))?;
                f(s);
            }
        }
    }
    Ok(())
}

/// Dispatches on the stored element type of a dataset or attribute: `num` for numbers,
/// `text` for strings.
fn value(c: &Container, r: &mut Record) -> ::hdf5::Result<()> {
    use FloatSize as F;
    use IntSize::{U1, U2, U4, U8};
    use TypeDescriptor as TD;
    fn num<T: LeBytes>(c: &Container, r: &mut Record) -> ::hdf5::Result<()> {
        r.head(T::TAG, &c.shape());
        for_each_block::<T>(c, |v| T::put(v, r))
    }
    match c.dtype()?.to_descriptor()? {
        TD::Float(F::U8) => num::<f64>(c, r),
        TD::Float(F::U4) => num::<f32>(c, r),
        TD::Unsigned(U1) => num::<u8>(c, r),
        TD::Unsigned(U2) => num::<u16>(c, r),
        TD::Unsigned(U4) => num::<u32>(c, r),
        TD::Unsigned(U8) => num::<u64>(c, r),
        TD::Integer(U1) => num::<i8>(c, r),
        TD::Integer(U2) => num::<i16>(c, r),
        TD::Integer(U4) => num::<i32>(c, r),
        TD::Integer(U8) => num::<i64>(c, r),
        TD::VarLenUnicode => {
            r.head("str", &c.shape());
            for s in c.read_raw::<VarLenUnicode>()? {
                r.text(&String::from_utf8_lossy(s.as_bytes()));
            }
            Ok(())
        }
        TD::VarLenAscii => {
            r.head("str", &c.shape());
            for s in c.read_raw::<VarLenAscii>()? {
                r.text(&String::from_utf8_lossy(s.as_bytes()));
            }
            Ok(())
        }
        d => Err(h5err(format!("{}: type {d} cannot be digested", r.name))),
    }
}

/// Reads every value of a dataset (the digest's reader, its result dropped): `verify`'s
/// read-through of the Fletcher32 checksums.
pub(super) fn read_values(c: &Container) -> ::hdf5::Result<()> {
    let mut sink = Sha256::new();
    let mut r = Record { name: c.name(), own: Sha256::new(), whole: &mut sink };
    value(c, &mut r)
}

fn attributes(loc: &Location, path: &str, root: bool, rs: &mut Records) -> ::hdf5::Result<()> {
    for name in loc.attr_names()? {
        if root && (name == CONTENT_DIGEST || name == CONTENT_DIGESTS) {
            continue;
        }
        let attr = loc.attr(&name)?;
        let shown = if path == "/" { format!("/@{name}") } else { format!("{path}@{name}") };
        rs.record(shown, |r| {
            r.update(b"A");
            r.text(path);
            r.text(&name);
            value(&attr, r)
        })?;
    }
    Ok(())
}

fn group(g: &Group, path: &str, rs: &mut Records) -> ::hdf5::Result<()> {
    rs.record(path.to_string(), |r| {
        r.update(b"G");
        r.text(path);
        Ok(())
    })?;
    attributes(g, path, path == "/", rs)?;
    let mut names = g.member_names()?;
    names.sort();
    for name in names {
        let full = if path == "/" { format!("/{name}") } else { format!("{path}/{name}") };
        match g.loc_type_by_name(&name)? {
            LocationType::Group => group(&g.group(&name)?, &full, rs)?,
            LocationType::Dataset => {
                let ds = g.dataset(&name)?;
                rs.record(full.clone(), |r| {
                    r.update(b"D");
                    r.text(&full);
                    value(&ds, r)
                })?;
                attributes(&ds, &full, false, rs)?;
            }
            other => return Err(h5err(format!("{full}: a {other:?} is not part of the schema"))),
        }
    }
    Ok(())
}

/// The digest of a file as it is now: (content_sha256, content_digests lines).
fn compute(file: &File) -> ::hdf5::Result<(String, Vec<String>)> {
    let mut rs = Records::new();
    group(file, "/", &mut rs)?;
    let lines = rs.list.iter().map(|(n, d)| format!("{n} {}", hex(d))).collect();
    Ok((hex(&rs.whole.finalize()), lines))
}

/// Writes the digest attributes of an open file (replacing older ones). Called last, after
/// everything else of the file is written.
pub(super) fn seal(file: &File) -> ::hdf5::Result<()> {
    for name in [CONTENT_DIGEST, CONTENT_DIGESTS] {
        if file.attr_names()?.iter().any(|a| a == name) {
            file.delete_attr(name)?;
        }
    }
    let (whole, lines) = compute(file)?;
    put_strs(file, CONTENT_DIGESTS, &lines)?;
    put_str(file, CONTENT_DIGEST, &whole)
}

/// Removes the digest attributes (a file reopened for appending is unsealed until sealed again).
pub(super) fn unseal(file: &File) -> ::hdf5::Result<()> {
    for name in [CONTENT_DIGEST, CONTENT_DIGESTS] {
        if file.attr_names()?.iter().any(|a| a == name) {
            file.delete_attr(name)?;
        }
    }
    Ok(())
}

/// The state of a file's digest.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DigestStatus {
    /// The digest matches; the number of records (datasets, attributes, groups) it covers.
    Verified(usize),
    /// The file has no digest (written by a version of mpscreep before digests, or never sealed).
    Absent,
    /// The digest does not match: the objects that differ, were added or are missing (a
    /// `content_digests` list that does not match its own digest names itself).
    Mismatch(Vec<String>),
}

/// Checks the digest of an open file.
pub(super) fn status_of(path: &Path, file: &File) -> Result<DigestStatus> {
    let Some(stored) = attr_str_opt(path, file, "/", CONTENT_DIGEST)? else { return Ok(DigestStatus::Absent) };
    let (whole, lines) = compute(file).map_err(|e| Error::io(path, format!("cannot compute the content digest: {e}")))?;
    let listed: Vec<String> = if file.attr_names().map(|a| a.iter().any(|n| n == CONTENT_DIGESTS)).unwrap_or(false) {
        super::helpers::attr_strs(path, file, "/", CONTENT_DIGESTS).unwrap_or_default()
    } else {
        Vec::new()
    };
    if whole == stored && listed == lines {
        return Ok(DigestStatus::Verified(lines.len()));
    }
    let split = |l: &String| l.rsplit_once(' ').map(|(n, d)| (n.to_string(), d.to_string())).unwrap_or((l.clone(), String::new()));
    let now: std::collections::BTreeMap<String, String> = lines.iter().map(split).collect();
    let then: std::collections::BTreeMap<String, String> = listed.iter().map(split).collect();
    let mut differ = Vec::new();
    for (name, d) in &now {
        match then.get(name) {
            Some(e) if e == d => {}
            Some(_) => differ.push(describe(name, "differs from its recorded digest")),
            None => differ.push(describe(name, "is not covered by the recorded digests (added)")),
        }
    }
    for name in then.keys().filter(|n| !now.contains_key(*n)) {
        differ.push(describe(name, "is recorded but missing"));
    }
    if differ.is_empty() {
        // Every object matches its own line: the recorded digest itself was altered.
        differ.push(if whole != stored {
            format!("attribute `{CONTENT_DIGEST}` of / differs from the digest of the content")
        } else {
            format!("attribute `{CONTENT_DIGESTS}` of / differs from the digests of the content")
        });
    } else if listed.is_empty() {
        differ = vec![format!("the content differs from its digest `{CONTENT_DIGEST}` (and the list `{CONTENT_DIGESTS}` is missing)")];
    }
    Ok(DigestStatus::Mismatch(differ))
}

fn describe(name: &str, what: &str) -> String {
    match name.rsplit_once('@') {
        Some((owner, attr)) => format!("attribute `{attr}` of {} {what}", if owner.is_empty() { "/" } else { owner }),
        None => format!("{name} {what}"),
    }
}

/// Checks the digest of a file: [`DigestStatus`]. Fails like the readers on a file that is not
/// HDF5 or cannot be opened, and with [`Error::Io`] when a dataset cannot be read (a Fletcher32
/// checksum mismatch).
pub fn digest_status(path: &Path) -> Result<DigestStatus> {
    let file = open_h5(path, false)?;
    status_of(path, &file)
}

/// The error of a file whose digest does not match (`Mismatch`) or that has none (`Absent`).
pub(super) fn untrusted(path: &Path, status: DigestStatus) -> Result<usize> {
    match status {
        DigestStatus::Verified(n) => Ok(n),
        DigestStatus::Absent => Err(Error::Untrusted {
            path: path.to_path_buf(),
            objects: Vec::new(),
            message: format!(
                "no content digest (root attribute `{CONTENT_DIGEST}`): written by an older version of mpscreep, or not completely written"
            ),
        }),
        DigestStatus::Mismatch(objects) => Err(Error::Untrusted {
            path: path.to_path_buf(),
            message: format!("content does not match its digest: {}", objects.join("; ")),
            objects,
        }),
    }
}

/// Requires a matching digest: the number of records covered, or [`Error::Untrusted`] (no
/// digest, or a mismatch naming the objects). What the pipeline calls before it trusts a file.
pub fn check_digest(path: &Path) -> Result<usize> {
    untrusted(path, digest_status(path)?)
}

/// Checks the digest of an open file when it has one (the readers: a mismatch is
/// [`Error::Untrusted`]; a file without a digest is read, see [`check_digest`]).
pub(super) fn check_if_present(path: &Path, file: &File) -> Result<()> {
    match status_of(path, file)? {
        DigestStatus::Absent => Ok(()),
        s => untrusted(path, s).map(|_| ()),
    }
}

/// The digests of text files a file records (root attributes; `None` when absent).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TextDigests {
    /// `scene_yaml_sha256`: the SHA-256 of the scene.yaml text of the file's scene (every file;
    /// of `DIR/scene.yaml` for a stage file, of `restart/scene.yaml` for a checkpoint).
    pub scene_yaml: Option<String>,
    /// `history_csv_sha256` and `history_csv_rows` (creep.h5, checkpoints): the SHA-256 of the
    /// history.csv text (header and the first `rows` rows).
    pub history_csv: Option<(String, usize)>,
}

/// The text digests a file records (no content check: see [`check_digest`]).
pub fn recorded_text_digests(path: &Path) -> Result<TextDigests> {
    use super::helpers::{attr_num, HISTORY_CSV_DIGEST, HISTORY_CSV_ROWS, SCENE_YAML_DIGEST};
    let file = open_h5(path, false)?;
    let scene_yaml = attr_str_opt(path, &file, "/", SCENE_YAML_DIGEST)?;
    let history_csv = match attr_str_opt(path, &file, "/", HISTORY_CSV_DIGEST)? {
        Some(d) => Some((d, attr_num::<u64>(path, &file, "/", HISTORY_CSV_ROWS)? as usize)),
        None => None,
    };
    Ok(TextDigests { scene_yaml, history_csv })
}
