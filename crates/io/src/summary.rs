//! `mpscreep inspect --json`: what a file holds, as typed values (the application prints them
//! as JSON; the layout is the stable schema `docs/schema/inspect.schema.json`, documented in
//! docs/cli.md). The same content as the text of [`crate::hdf5::inspect`], with values in
//! their own types instead of text.

use std::collections::BTreeMap;
use std::path::Path;

use ::hdf5::types::{TypeDescriptor, VarLenAscii, VarLenUnicode};
use ::hdf5::{Attribute, Group, Location};
use serde::Serialize;

use crate::error::{Error, Result};

/// The `schema` field of `inspect --json`.
pub const INSPECT_SCHEMA: &str = "mpscreep-inspect/1";

/// A file's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileSummary {
    /// [`INSPECT_SCHEMA`].
    pub schema: &'static str,
    /// The file as given.
    pub file: String,
    /// The root attributes (`schema`, `stage`, `inputs_hash`, `code_version`, `git_commit`,
    /// `host`, `created`, `scene`, and any others), by name.
    pub attributes: BTreeMap<String, AttrValue>,
    /// Every group below the root, depth first.
    pub groups: Vec<GroupSummary>,
    /// Every dataset, depth first.
    pub datasets: Vec<DatasetSummary>,
}

/// A group: its path and attributes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupSummary {
    pub name: String,
    pub attributes: BTreeMap<String, AttrValue>,
}

/// A dataset: path, element type, shape, unit, storage and its other attributes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DatasetSummary {
    pub name: String,
    /// HDF5's type, as `inspect` prints it (`float64`, `uint8`, `varlen unicode`, ...).
    pub dtype: String,
    pub shape: Vec<usize>,
    /// The `unit` attribute (`null` when the dataset has none).
    pub unit: Option<String>,
    /// The chunk shape (`null` for contiguous storage).
    pub chunks: Option<Vec<usize>>,
    /// The filter pipeline in order (`shuffle`, `deflate(4)`, ...).
    pub filters: Vec<String>,
    /// The attributes other than `unit`.
    pub attributes: BTreeMap<String, AttrValue>,
}

/// An attribute's value: a string or number for a scalar, a list for an array.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum AttrValue {
    Text(String),
    Texts(Vec<String>),
    Unsigned(u64),
    Unsigneds(Vec<u64>),
    Integer(i64),
    Integers(Vec<i64>),
    Float(f64),
    Floats(Vec<f64>),
    /// A type this summary does not read: `{"unsupported": "<HDF5 type>"}`.
    Unsupported {
        unsupported: String,
    },
}

/// The summary of `path`, refusing a file that is not ours like [`crate::hdf5::inspect`].
pub fn summary(path: &Path) -> Result<FileSummary> {
    // Checks the signature and the schema (and names the file in the error).
    crate::hdf5::read_meta(path)?;
    let fail = |e: ::hdf5::Error| Error::io(path, format!("cannot read the file's structure: {e}"));
    let file = ::hdf5::File::open(path).map_err(fail)?;
    let mut groups = Vec::new();
    let mut datasets = Vec::new();
    walk(&file, &mut groups, &mut datasets).map_err(fail)?;
    Ok(FileSummary {
        schema: INSPECT_SCHEMA,
        file: path.display().to_string(),
        attributes: attributes(&file, &[]).map_err(fail)?,
        groups,
        datasets,
    })
}

/// The groups and datasets below `g`, depth first, in name order.
fn walk(g: &Group, groups: &mut Vec<GroupSummary>, datasets: &mut Vec<DatasetSummary>) -> ::hdf5::Result<()> {
    for ds in g.datasets()? {
        let unit = match ds.attr("unit") {
            Ok(a) => match value(&a) {
                AttrValue::Text(s) => Some(s),
                _ => None,
            },
            Err(_) => None,
        };
        datasets.push(DatasetSummary {
            name: ds.name(),
            dtype: ds.dtype().and_then(|t| t.to_descriptor()).map(|d| d.to_string()).unwrap_or_else(|_| "?".into()),
            shape: ds.shape(),
            unit,
            chunks: ds.chunk(),
            filters: ds.filters().iter().map(|f| format!("{f:?}").to_lowercase()).collect(),
            attributes: attributes(&ds, &["unit"])?,
        });
    }
    for sub in g.groups()? {
        groups.push(GroupSummary { name: sub.name(), attributes: attributes(&sub, &[])? });
        walk(&sub, groups, datasets)?;
    }
    Ok(())
}

/// The attributes of an object, but `skip`.
fn attributes(loc: &Location, skip: &[&str]) -> ::hdf5::Result<BTreeMap<String, AttrValue>> {
    let mut out = BTreeMap::new();
    for name in loc.attr_names()? {
        if !skip.contains(&name.as_str()) {
            let v = value(&loc.attr(&name)?);
            out.insert(name, v);
        }
    }
    Ok(out)
}

/// An attribute's value in its own type.
fn value(attr: &Attribute) -> AttrValue {
    let unsupported = |what: String| AttrValue::Unsupported { unsupported: what };
    let desc = match attr.dtype().and_then(|t| t.to_descriptor()) {
        Ok(d) => d,
        Err(e) => return unsupported(e.to_string()),
    };
    let scalar = attr.is_scalar();
    // A scalar as one value, an array as a list.
    fn pick<T>(scalar: bool, v: Vec<T>, one: fn(T) -> AttrValue, many: fn(Vec<T>) -> AttrValue) -> AttrValue {
        if scalar && v.len() == 1 {
            one(v.into_iter().next().expect("one value"))
        } else {
            many(v)
        }
    }
    // Bytes, not `as_str`: a damaged file can hold invalid UTF-8 (issue 15, the fuzzer).
    let text = |v: Vec<&[u8]>| v.into_iter().map(|b| String::from_utf8_lossy(b).into_owned()).collect::<Vec<_>>();
    let read = match &desc {
        TypeDescriptor::VarLenUnicode => attr
            .read_raw::<VarLenUnicode>()
            .map(|v| pick(scalar, text(v.iter().map(|s| s.as_bytes()).collect()), AttrValue::Text, AttrValue::Texts)),
        TypeDescriptor::VarLenAscii => attr
            .read_raw::<VarLenAscii>()
            .map(|v| pick(scalar, text(v.iter().map(|s| s.as_bytes()).collect()), AttrValue::Text, AttrValue::Texts)),
        TypeDescriptor::Float(_) => attr.read_raw::<f64>().map(|v| pick(scalar, v, AttrValue::Float, AttrValue::Floats)),
        TypeDescriptor::Unsigned(_) => attr.read_raw::<u64>().map(|v| pick(scalar, v, AttrValue::Unsigned, AttrValue::Unsigneds)),
        TypeDescriptor::Integer(_) => attr.read_raw::<i64>().map(|v| pick(scalar, v, AttrValue::Integer, AttrValue::Integers)),
        d => return unsupported(d.to_string()),
    };
    read.unwrap_or_else(|e| unsupported(format!("{desc} (unreadable: {e})")))
}
