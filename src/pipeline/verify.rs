//! `mpscreep verify DIR`: checks a run directory for archiving.
//!
//! For every stage file: its schema, every dataset's checksum (Fletcher32, read through), the
//! stage's input hash recomputed from the scene stored in the file, and the chain between
//! stages (each file's upstream hash, recomputed from its own scene, equals the inputs hash
//! of the file before it). Then completeness: the stages the scene needs are present and
//! `creep.h5` holds every output time.

use std::path::Path;

use super::{stage_hashes, Stage};
use crate::config::Scene;
use crate::error::{Error, Result};
use mpscreep_io::hdf5 as h5;

/// The report of a verification: lines and whether anything is wrong.
#[derive(Debug, Clone, Default)]
pub struct Verification {
    pub lines: Vec<String>,
    pub problems: usize,
}

impl Verification {
    fn ok(&mut self, s: String) {
        self.lines.push(format!("ok      {s}"));
    }
    fn bad(&mut self, s: String) {
        self.problems += 1;
        self.lines.push(format!("PROBLEM {s}"));
    }
}

/// Verifies a run directory.
pub fn verify(dir: &Path) -> Result<Verification> {
    if !dir.is_dir() {
        return Err(Error::Input(format!("{}: not a directory", dir.display())));
    }
    let present: Vec<Stage> = Stage::ALL.into_iter().filter(|s| dir.join(s.file()).exists()).collect();
    if present.is_empty() {
        return Err(Error::Input(format!(
            "{}: not a run directory (no particles.h5, neighbors.h5, preload.h5 or creep.h5)",
            dir.display()
        )));
    }
    let mut v = Verification::default();
    let mut hashes: Vec<Option<String>> = vec![None; 4];
    let mut scene_of_last: Option<Scene> = None;
    for stage in present {
        let path = dir.join(stage.file());
        let meta = match h5::read_meta(&path) {
            Ok(m) => m,
            Err(e) => {
                v.bad(format!("{}: {e}", stage.file()));
                continue;
            }
        };
        if meta.stage != stage.name() {
            v.bad(format!("{}: its stage attribute is `{}`, expected `{}`", stage.file(), meta.stage, stage.name()));
            continue;
        }
        match h5::verify_file(&path) {
            Ok(p) if p.is_empty() => v.ok(format!("{}: every dataset reads back and passes its checksum", stage.file())),
            Ok(p) => {
                for line in p {
                    v.bad(format!("{}: {line}", stage.file()));
                }
            }
            Err(e) => v.bad(format!("{}: {e}", stage.file())),
        }
        match Scene::from_yaml(&meta.scene, &path, &[]) {
            Err(e) => v.bad(format!("{}: its stored scene does not validate: {e}", stage.file())),
            Ok(scene) => {
                let h = stage_hashes(&scene);
                let k = stage as usize;
                if h[k] == meta.inputs_hash {
                    v.ok(format!(
                        "{}: inputs hash {} matches its stored scene",
                        stage.file(),
                        &meta.inputs_hash[..12.min(meta.inputs_hash.len())]
                    ));
                } else {
                    v.bad(format!("{}: inputs hash does not match its stored scene (file or scene altered)", stage.file()));
                }
                if k > 0 {
                    match &hashes[k - 1] {
                        Some(up) if *up == h[k - 1] => v.ok(format!("{}: chained to {}", stage.file(), Stage::ALL[k - 1].file())),
                        Some(_) => v.bad(format!(
                            "{}: made from another {} than the one in this directory",
                            stage.file(),
                            Stage::ALL[k - 1].file()
                        )),
                        None => v.bad(format!("{}: {} is missing or unreadable", stage.file(), Stage::ALL[k - 1].file())),
                    }
                }
                hashes[k] = Some(meta.inputs_hash.clone());
                scene_of_last = Some(scene);
            }
        }
        v.lines.push(format!(
            "        {}: code {} (git {}), host {}, written {}",
            stage.file(),
            meta.code_version,
            if meta.git_commit.is_empty() { "unknown" } else { &meta.git_commit },
            meta.host,
            meta.created
        ));
    }
    // Completeness.
    if let Some(scene) = scene_of_last {
        let needed = if scene.material.creep.is_some() { 4 } else { 3 };
        for s in &Stage::ALL[..needed] {
            if hashes[*s as usize].is_none() && !dir.join(s.file()).exists() {
                let more = if *s == Stage::Creep && !super::creep::checkpoints(dir).is_empty() {
                    " (the run is incomplete: continue it with `mpscreep resume`)"
                } else {
                    ""
                };
                v.bad(format!("{} is missing{more}", s.file()));
            }
        }
        let creep = dir.join(Stage::Creep.file());
        let mut creep_times = None;
        if creep.exists() {
            match h5::read_creep_times(&creep) {
                Ok((times, history)) => {
                    creep_times = Some(times.clone());
                    let want = scene.output.times.len() + 1;
                    if times.len() == want && times.windows(2).all(|w| w[0] < w[1]) {
                        v.ok(format!("creep.h5: {} output times, {} history rows", times.len(), history.len()));
                    } else {
                        v.bad(format!("creep.h5: {} output times, expected {want} (0 and output.times)", times.len()));
                    }
                }
                Err(e) => v.bad(format!("creep.h5: {e}")),
            }
        }
        verify_results(dir, &scene, &hashes, creep_times.as_deref(), &mut v);
    }
    Ok(v)
}

/// `results.vtkhdf`: present, made from this directory's last stage file, every dataset
/// readable, one step per time of that file.
fn verify_results(dir: &Path, scene: &Scene, hashes: &[Option<String>], creep_times: Option<&[f64]>, v: &mut Verification) {
    let last = if scene.material.creep.is_some() { Stage::Creep } else { Stage::Preload };
    let Some(hash) = &hashes[last as usize] else { return };
    let path = dir.join(super::RESULTS_FILE);
    let file = super::RESULTS_FILE;
    if !path.exists() {
        v.bad(format!("{file} is missing (`mpscreep run` writes it)"));
        return;
    }
    match h5::read_meta(&path) {
        Ok(m) if m.inputs_hash == *hash => v.ok(format!("{file}: made from this directory's {}", last.file())),
        Ok(_) => v.bad(format!("{file}: made from another {} than the one in this directory", last.file())),
        Err(e) => {
            v.bad(format!("{file}: {e}"));
            return;
        }
    }
    // The times of creep.h5 (read by the completeness check; unreadable: reported there).
    let times = match (last, creep_times) {
        (Stage::Creep, Some(t)) => t.to_vec(),
        (Stage::Creep, None) => return,
        _ => vec![0.0],
    };
    match mpscreep_io::vtkhdf::verify(&path, &times) {
        Ok(p) if p.is_empty() => v.ok(format!("{file}: every dataset reads back and passes its checksum, {} steps", times.len())),
        Ok(p) => p.into_iter().for_each(|line| v.bad(format!("{file}: {line}"))),
        Err(e) => v.bad(format!("{file}: {e}")),
    }
}
