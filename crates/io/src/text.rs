//! The two text files of a run directory whose digests the HDF5 files record (issue 15):
//! `scene.yaml` (and `restart/scene.yaml`), the resolved scene, and `history.csv`, the march's
//! history. Their exact text is made here, so that a writer can record the SHA-256 of what is
//! written and `verify` can recompute it.

use sha2::{Digest, Sha256};

/// Lower-case hex SHA-256 of bytes (the digests of history.csv and scene.yaml).
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// Lower-case hex of bytes.
pub(crate) fn hex(d: &[u8]) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// The first line of every `scene.yaml` that mpscreep writes.
pub const SCENE_HEADER: &str = "# The resolved scene of this run (all defaults filled in), written by mpscreep.";

/// The text of a `scene.yaml` holding the resolved scene `yaml`.
pub fn scene_file_text(yaml: &str) -> String {
    format!("{SCENE_HEADER}\n{yaml}")
}

/// The SHA-256 (hex) of the `scene.yaml` text of the resolved scene `yaml`: the root attribute
/// `scene_yaml_sha256` of every file (`scene` is that file's resolved scene).
pub fn scene_file_sha256(yaml: &str) -> String {
    sha256_hex(scene_file_text(yaml).as_bytes())
}

/// The header line of `history.csv` (with its newline).
pub fn history_csv_header<S: AsRef<str>>(names: &[S]) -> String {
    let mut s = String::from("time_h");
    for n in names {
        s.push(',');
        s.push_str(n.as_ref());
    }
    s.push('\n');
    s
}

/// One row of `history.csv` (with its newline): every value as `{:.17e}`.
pub fn history_csv_row(time_h: f64, values: &[f64]) -> String {
    use std::fmt::Write as _;
    let mut s = format!("{time_h:.17e}");
    for x in values {
        let _ = write!(s, ",{x:.17e}");
    }
    s.push('\n');
    s
}

/// The whole text of `history.csv`.
pub fn history_csv_text<S: AsRef<str>>(names: &[S], rows: &[(f64, Vec<f64>)]) -> String {
    let mut s = history_csv_header(names);
    for (t, v) in rows {
        s.push_str(&history_csv_row(*t, v));
    }
    s
}

/// The SHA-256 of a growing `history.csv` text, row by row: the digest of the prefix so far at
/// any moment (a checkpoint records the digest of the history.csv its rows make), without
/// hashing the earlier rows again.
#[derive(Clone)]
pub struct HistoryCsvDigest {
    hasher: Sha256,
    rows: usize,
}

impl HistoryCsvDigest {
    /// The digest of the header alone.
    pub fn new<S: AsRef<str>>(names: &[S]) -> Self {
        let mut hasher = Sha256::new();
        hasher.update(history_csv_header(names).as_bytes());
        HistoryCsvDigest { hasher, rows: 0 }
    }

    /// Appends a row.
    pub fn push(&mut self, time_h: f64, values: &[f64]) {
        self.hasher.update(history_csv_row(time_h, values).as_bytes());
        self.rows += 1;
    }

    /// Rows so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The SHA-256 (hex) of the header and the rows so far.
    pub fn hex(&self) -> String {
        hex(&self.hasher.clone().finalize())
    }
}
