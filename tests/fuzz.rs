//! Fuzzing of the scene parser and validator and of the HDF5 readers (issue 15, item 6), on the
//! stable toolchain: a seeded structural mutator (no cargo-fuzz, no libFuzzer).
//!
//! - [`scene`]: the scenes of `configs/`, `tests/bad_input/` and `tests/fuzz/corpus/scene/`,
//!   mutated as YAML trees (keys deleted, duplicated, renamed; types swapped; extreme numbers
//!   0, −0, 1e308, NaN, ±inf; huge lists, deep nesting, long and unicode strings) and as text
//!   (bytes flipped, lines duplicated, cut short), then loaded, validated and, when the scene is
//!   small, estimated as `mpscreep check` does. Asserted: no panic, every error names the file
//!   and a key.
//! - [`readers`]: the stage files, frames, restart checkpoints, history chunks and
//!   results.vtkhdf of a tiny creep run (written at the start of the test), mutated (bits flipped,
//!   bytes zeroed, cut short, attributes rewritten through libhdf5) and read by every reader of
//!   `mpscreep-io` and by `verify` of the run directory. Asserted: no panic (an abort or a
//!   segfault of libhdf5 ends the test binary, which fails the test too); the case that was
//!   running is saved first to `target/fuzz/` so that it survives a crash.
//!
//! Bounded by default (a fixed seed, a few hundred cases each, seconds in release); for a long
//! run set `MPSCREEP_FUZZ_CASES` (cases per target) and `MPSCREEP_FUZZ_SEED`
//! (docs/testing.md). A failing input is written to `target/fuzz/`; minimised, it belongs in
//! `tests/fuzz/corpus/` with a regression test named after its issue.

#[path = "fuzz/readers.rs"]
mod readers;
#[path = "fuzz/scene.rs"]
mod scene;

use std::path::{Path, PathBuf};

/// The core's SplitMix64 (the generator of the jittered particle sets), with the draws the
/// mutators need: the cases of a seed are the same on every machine.
pub struct Rng(mpscreep_core::generate::SplitMix64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(mpscreep_core::generate::SplitMix64::new(seed))
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub fn chance(&mut self, p: f64) -> bool {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Cases per target: `MPSCREEP_FUZZ_CASES`, else `default`.
pub fn cases(default: usize) -> usize {
    std::env::var("MPSCREEP_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// The seed: `MPSCREEP_FUZZ_SEED`, else a fixed one (the bounded run of `scripts/test`).
pub fn seed(fixed: u64) -> u64 {
    std::env::var("MPSCREEP_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(fixed)
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Where failing (and running) inputs are saved: `target/fuzz/`.
pub fn out_dir() -> PathBuf {
    let d = root().join("target").join("fuzz");
    std::fs::create_dir_all(&d).expect("create target/fuzz");
    d
}

/// The files of `dir` whose names end with `ext`, sorted.
pub fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| r.flatten().map(|e| e.path()).filter(|p| p.is_file() && p.to_string_lossy().ends_with(ext)).collect())
        .unwrap_or_default();
    v.sort();
    v
}

/// The message of a caught panic.
pub fn panic_text(e: &(dyn std::any::Any + Send)) -> String {
    e.downcast_ref::<String>().cloned().or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default()
}

/// A watchdog: aborts the process with `what` when a case runs longer than `limit` (a hang is
/// a failure, not a test that never ends). Call [`Watchdog::arm`] before each case.
pub struct Watchdog {
    state: std::sync::Arc<std::sync::Mutex<(std::time::Instant, String, bool)>>,
}

impl Watchdog {
    pub fn new(limit: std::time::Duration) -> Watchdog {
        let state = std::sync::Arc::new(std::sync::Mutex::new((std::time::Instant::now(), String::new(), true)));
        let s = state.clone();
        std::thread::spawn(move || loop {
            std::thread::sleep(std::time::Duration::from_millis(200));
            let g = s.lock().unwrap_or_else(|e| e.into_inner());
            if !g.2 {
                return;
            }
            if g.0.elapsed() > limit {
                eprintln!("fuzz: a case ran longer than {limit:?} (a hang): {}", g.1);
                std::process::exit(101);
            }
        });
        Watchdog { state }
    }
    pub fn arm(&self, what: String) {
        let mut g = self.state.lock().unwrap_or_else(|e| e.into_inner());
        *g = (std::time::Instant::now(), what, true);
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.state.lock().unwrap_or_else(|e| e.into_inner()).2 = false;
    }
}
