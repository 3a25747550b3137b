//! The pipeline driver: runs the stages in order, hashes their inputs, skips unchanged stages,
//! reads and writes their checkpoints, reports progress. The only module (with `main`) that
//! touches the file system.
//!
//! Stage input hashes (SHA-256 of the canonical YAML of the scene keys a stage reads, chained
//! with the hash of the stage before):
//!
//! | stage | reads |
//! |---|---|
//! | generate | geometry, particles, kernel.radius, material.thickness, boundary (names, edges, kinds) |
//! | neighbors | generate's hash, kernel |
//! | preload | neighbors' hash, material (elastic), boundary, the first load factor, solver, output.fields |
//! | creep | preload's hash, material, loading, time, solver, output (fields, times, history) |

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::config::Scene;
use crate::error::{Error, Result};
use crate::io::hdf5::{self as h5, FileMeta};
use crate::neighbors::NeighborTable;
use crate::particles::ParticleSet;
use crate::stages::{generate, neighbors, preload};

/// A stage of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    Generate,
    Neighbors,
    Preload,
    Creep,
}

impl Stage {
    pub const ALL: [Stage; 4] = [Stage::Generate, Stage::Neighbors, Stage::Preload, Stage::Creep];
    pub fn name(self) -> &'static str {
        match self {
            Stage::Generate => "generate",
            Stage::Neighbors => "neighbors",
            Stage::Preload => "preload",
            Stage::Creep => "creep",
        }
    }
    /// The checkpoint file of the stage.
    pub fn file(self) -> &'static str {
        match self {
            Stage::Generate => "particles.h5",
            Stage::Neighbors => "neighbors.h5",
            Stage::Preload => "preload.h5",
            Stage::Creep => "creep.h5",
        }
    }
    pub fn from_name(s: &str) -> Option<Stage> {
        Stage::ALL.into_iter().find(|t| t.name() == s)
    }
}

/// Options of a run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Rerun every stage.
    pub force: bool,
    /// Stop after this stage.
    pub until: Option<Stage>,
    /// Worker threads (≥ 1).
    pub threads: usize,
    /// Show progress bars (only on a terminal, never with `--quiet`).
    pub progress: bool,
}

/// What happened to a stage.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    Ran { seconds: f64 },
    Skipped,
}

/// One line of the run's report.
#[derive(Debug, Clone, PartialEq)]
pub struct StageReport {
    pub stage: Stage,
    pub action: Action,
    /// One line: why it ran or was skipped, and what it produced.
    pub summary: String,
}

fn sha256_hex(bytes: &[u8]) -> String {
    let mut h = Sha256::new();
    h.update(bytes);
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

fn hash_of(parts: &impl Serialize, upstream: &str) -> String {
    let text = crate::config::to_yaml_text(parts);
    sha256_hex(format!("{upstream}\n{text}").as_bytes())
}

#[derive(Serialize)]
struct GenerateInputs<'a> {
    schema: &'static str,
    geometry: &'a crate::geometry::Shape,
    particles: &'a crate::config::ParticleSpec,
    kernel_radius: f64,
    thickness: f64,
    boundary: Vec<serde_yaml::Value>,
}

#[derive(Serialize)]
struct PreloadInputs<'a> {
    plane: crate::config::PlaneMode,
    #[serde(rename = "E")]
    e: f64,
    nu: f64,
    boundary: &'a [crate::config::BoundaryCondition],
    load_factor: f64,
    solver: &'a crate::config::SolverSpec,
    fields: &'a [crate::config::Field],
}

#[derive(Serialize)]
struct CreepInputs<'a> {
    material: &'a crate::config::Material,
    loading: &'a [crate::config::Segment],
    time: &'a Option<crate::config::TimeSpec>,
    fields: &'a [crate::config::Field],
    times: &'a [f64],
    history: &'a crate::config::output::History,
}

/// The input hash of every stage of a scene, chained.
pub fn stage_hashes(scene: &Scene) -> [String; 4] {
    let boundary = scene
        .boundary
        .iter()
        .map(|b| {
            let mut v = serde_yaml::to_value(b).expect("boundary serialises");
            if let Some(m) = v.as_mapping_mut() {
                for key in ["traction", "displacement"] {
                    let k = serde_yaml::Value::String(key.into());
                    if m.contains_key(&k) {
                        m.insert(k, serde_yaml::Value::Bool(true));
                    }
                }
            }
            v
        })
        .collect();
    let g = hash_of(
        &GenerateInputs {
            schema: h5::SCHEMA,
            geometry: &scene.geometry,
            particles: &scene.particles,
            kernel_radius: scene.kernel.radius,
            thickness: scene.material.thickness,
            boundary,
        },
        "",
    );
    let n = hash_of(&scene.kernel, &g);
    let p = hash_of(
        &PreloadInputs {
            plane: scene.material.plane,
            e: scene.material.e,
            nu: scene.material.nu,
            boundary: &scene.boundary,
            load_factor: preload::preload_factor(scene),
            solver: &scene.solver,
            fields: &scene.output.fields,
        },
        &n,
    );
    let c = hash_of(
        &CreepInputs {
            material: &scene.material,
            loading: &scene.loading,
            time: &scene.time,
            fields: &scene.output.fields,
            times: &scene.output.times,
            history: &scene.output.history,
        },
        &p,
    );
    [g, n, p, c]
}

/// The host name (empty when unknown).
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_default()
}

/// The current UTC time as RFC 3339.
pub fn now_rfc3339() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0) as i64;
    let (days, rem) = (secs.div_euclid(86400), secs.rem_euclid(86400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, (rem % 3600) / 60, rem % 60)
}

/// Provenance of a file written now.
pub fn file_meta(stage: Stage, inputs_hash: &str, scene_yaml: &str) -> FileMeta {
    FileMeta {
        stage: stage.name().into(),
        inputs_hash: inputs_hash.into(),
        code_version: env!("CARGO_PKG_VERSION").into(),
        git_commit: env!("MPSCREEP_GIT_COMMIT").into(),
        host: host_name(),
        scene: scene_yaml.into(),
        created: now_rfc3339(),
    }
}

/// A spinner on a terminal, nothing otherwise.
fn spinner(show: bool, msg: &str) -> Option<indicatif::ProgressBar> {
    if !show {
        return None;
    }
    let pb = indicatif::ProgressBar::new_spinner();
    pb.set_style(indicatif::ProgressStyle::with_template("{spinner} {msg} [{elapsed}]").expect("valid template"));
    pb.set_message(msg.to_string());
    pb.enable_steady_tick(std::time::Duration::from_millis(120));
    Some(pb)
}

/// faer's parallelism for a thread count.
pub fn faer_par(threads: usize) -> faer::Par {
    match std::num::NonZeroUsize::new(threads) {
        Some(n) if threads > 1 => faer::Par::Rayon(n),
        _ => faer::Par::Seq,
    }
}

/// Why a stage must run, or `None` when its checkpoint is current.
fn rerun_reason(path: &Path, hash: &str, force: bool, upstream_ran: Option<Stage>) -> Option<String> {
    if force {
        return Some("--force".into());
    }
    if let Some(up) = upstream_ran {
        return Some(format!("{} ran before it", up.name()));
    }
    if !path.exists() {
        return Some(format!("no {}", path.file_name().and_then(|s| s.to_str()).unwrap_or("file")));
    }
    match h5::read_meta(path) {
        Err(e) => Some(format!("the existing file is unusable ({e})")),
        Ok(meta) if meta.inputs_hash != hash => Some("its inputs changed".into()),
        Ok(_) => None,
    }
}

/// Runs the pipeline of a scene into its output directory. `log` receives one line per stage.
pub fn run(scene: &Scene, opts: &Options, log: &mut (dyn FnMut(&str) + Send)) -> Result<Vec<StageReport>> {
    let dir = scene.output.dir.clone();
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, format!("cannot create the run directory: {e}")))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()
        .map_err(|e| Error::Input(format!("cannot start {} worker threads: {e}", opts.threads)))?;
    pool.install(|| run_in_pool(scene, &dir, opts, log))
}

fn run_in_pool(scene: &Scene, dir: &Path, opts: &Options, log: &mut (dyn FnMut(&str) + Send)) -> Result<Vec<StageReport>> {
    let hashes = stage_hashes(scene);
    let yaml = scene.to_yaml();
    let par = faer_par(opts.threads);
    let path = |s: Stage| -> PathBuf { dir.join(s.file()) };
    let last = opts.until.unwrap_or(if scene.material.creep.is_some() { Stage::Creep } else { Stage::Preload });
    let mut reports = Vec::new();
    let mut ran: Option<Stage> = None;
    let mut particles: Option<ParticleSet> = None;
    let mut table: Option<NeighborTable> = None;
    let mut scene_written = false;

    for stage in Stage::ALL {
        if stage > last {
            break;
        }
        let k = stage as usize;
        let file = path(stage);
        let Some(reason) = rerun_reason(&file, &hashes[k], opts.force, ran) else {
            let line = format!("{}: skipped, {} is up to date (inputs {})", stage.name(), stage.file(), &hashes[k][..12]);
            log(&line);
            reports.push(StageReport { stage, action: Action::Skipped, summary: line });
            continue;
        };
        let t0 = Instant::now();
        let pb = spinner(opts.progress, &format!("{}: running ({reason})", stage.name()));
        let meta = file_meta(stage, &hashes[k], &yaml);
        // Upstream data: in memory when it ran, else read from its checkpoint.
        if stage >= Stage::Neighbors && particles.is_none() {
            particles = Some(h5::read_particles(&path(Stage::Generate))?.1);
        }
        if stage >= Stage::Preload && table.is_none() {
            table = Some(h5::read_neighbors(&path(Stage::Neighbors))?.1);
        }
        let summary = match stage {
            Stage::Generate => {
                let p = generate::generate(scene)?;
                h5::write_particles(&file, &meta, &p)?;
                let (free, fixed, mirror) = p.counts();
                let s = format!("{} particles ({free} body, {fixed} fixed, {mirror} mirror), spacing {} m, {:?} lattice", p.len(), p.spacing, p.lattice)
                    .to_lowercase();
                particles = Some(p);
                s
            }
            Stage::Neighbors => {
                let p = particles.as_ref().expect("loaded above");
                let t = neighbors::build(p, &scene.kernel)?;
                h5::write_neighbors(&file, &meta, &t)?;
                let s = format!(
                    "{} pairs ({:.1} per particle), r_e = {:.4e} m, n0 = {:.6}, lambda0 = {:.6e} m^2",
                    t.nnz(),
                    t.nnz() as f64 / p.len().max(1) as f64,
                    t.re,
                    t.n0,
                    t.lambda0
                );
                table = Some(t);
                s
            }
            Stage::Preload => {
                let p = particles.as_ref().expect("loaded above");
                let t = table.as_ref().expect("loaded above");
                let out = preload::preload(scene, p, t, par)?;
                h5::write_preload(&file, &meta, &out.fields, &out.stats, out.load_factor, &scene.output.fields)?;
                let vm = out.fields.von_mises.iter().zip(&p.kind).filter(|(_, k)| **k == crate::particles::Kind::Free).map(|(v, _)| *v).fold(0.0, f64::max);
                let umax = out.fields.u.iter().map(|u| crate::math::norm(*u)).fold(0.0, f64::max);
                let res: Vec<String> = out.resultants.iter().map(|(n, r)| format!("{n} [{:.6e}, {:.6e}] MN", r[0], r[1])).collect();
                format!(
                    "{} DOFs, {} ({} non-zeros): assemble {:.2} s, factor {:.2} s, solve {:.3} s, residual {:.1e}; \
                     max |U| {:.4e} m, max von Mises {:.4} MPa{}{}",
                    out.stats.dofs,
                    out.stats.method,
                    out.stats.nnz,
                    out.stats.assemble_seconds,
                    out.stats.factor_seconds,
                    out.stats.solve_seconds,
                    out.stats.residual,
                    umax,
                    vm,
                    if res.is_empty() { "" } else { "; load resultants " },
                    res.join(", ")
                )
            }
            Stage::Creep => {
                let p = particles.as_ref().expect("loaded above");
                let t = table.as_ref().expect("loaded above");
                run_creep(scene, dir, &meta, p, t, par, opts.progress)?
            }
        };
        if let Some(pb) = pb {
            pb.finish_and_clear();
        }
        if !scene_written {
            write_scene_file(dir, &yaml)?;
            scene_written = true;
        }
        let seconds = t0.elapsed().as_secs_f64();
        let line = format!("{}: ran ({reason}) in {seconds:.2} s: {summary}", stage.name());
        log(&line);
        reports.push(StageReport { stage, action: Action::Ran { seconds }, summary: line });
        ran = Some(stage);
    }
    Ok(reports)
}

/// Writes creep.h5 (through a partial file renamed at the end, so that a failed run never
/// replaces an earlier good result), history.csv and the progress bar.
struct CreepFiles {
    writer: h5::CreepWriter,
    rows: Vec<(f64, Vec<f64>)>,
    bar: Option<indicatif::ProgressBar>,
}

impl crate::stages::creep::Observer for CreepFiles {
    fn output(&mut self, time: f64, fields: &crate::fields::Fields, creep: &crate::fields::CreepStrains) -> Result<()> {
        self.writer.append_output(time, fields, creep)
    }
    fn history(&mut self, time: f64, values: &[f64]) -> Result<()> {
        self.rows.push((time, values.to_vec()));
        self.writer.append_history(time, values)
    }
    fn checkpoint(&mut self, _state: &crate::stages::creep::MarchState, _reason: crate::stages::creep::CheckpointReason) -> Result<()> {
        self.writer.flush()
    }
    fn progress(&mut self, time: f64, end: f64, state: &crate::stages::creep::MarchState) {
        if let Some(pb) = &self.bar {
            pb.set_position((time / end.max(1e-300) * 1e6) as u64);
            pb.set_message(format!("t = {time:.4} / {end} h, {} steps, {} rejected", state.accepted, state.rejected));
        }
    }
}

/// Writes history rows as CSV.
pub fn write_history_csv(path: &Path, names: &[&str], rows: &[(f64, Vec<f64>)]) -> Result<()> {
    use std::fmt::Write as _;
    let mut s = String::from("time_h");
    for n in names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for (t, v) in rows {
        let _ = write!(s, "{t:.17e}");
        for x in v {
            let _ = write!(s, ",{x:.17e}");
        }
        s.push('\n');
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, s).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

fn run_creep(scene: &Scene, dir: &Path, meta: &FileMeta, p: &ParticleSet, t: &NeighborTable, par: faer::Par, progress: bool) -> Result<String> {
    use crate::stages::creep::{March, HISTORY_NAMES};
    let t0 = Instant::now();
    let march = March::new(scene, p, t, par)?;
    let partial = dir.join("creep.partial.h5");
    let names: Vec<String> = HISTORY_NAMES.iter().map(|s| s.to_string()).collect();
    let writer = h5::CreepWriter::create(&partial, meta, p.len(), &scene.output.fields, &names)?;
    let bar = progress.then(|| {
        let pb = indicatif::ProgressBar::new(1_000_000);
        pb.set_style(
            indicatif::ProgressStyle::with_template("creep [{bar:40}] {msg} (ETA {eta})").expect("valid template").progress_chars("=> "),
        );
        pb
    });
    let mut files = CreepFiles { writer, rows: Vec::new(), bar };
    let state = march.initial_state()?;
    let summary = march.run(state, &mut files)?;
    files.writer.flush()?;
    if let Some(pb) = &files.bar {
        pb.finish_and_clear();
    }
    drop(files.writer);
    let target = dir.join(Stage::Creep.file());
    std::fs::rename(&partial, &target).map_err(|e| Error::io(&target, e))?;
    write_history_csv(&dir.join("history.csv"), &HISTORY_NAMES, &files.rows)?;
    Ok(format!(
        "{} accepted steps, {} rejected, {} solves, {:.6} h simulated (steps {:.3e} to {:.3e} h), max creep ratio {:.3}, {} output times, {:.2} s wall",
        summary.accepted,
        summary.rejected,
        summary.solves,
        summary.hours,
        summary.min_step,
        summary.max_step,
        summary.max_creep_ratio,
        summary.outputs,
        t0.elapsed().as_secs_f64()
    ))
}

/// Writes the resolved scene (`scene.yaml`) into the run directory, atomically.
pub fn write_scene_file(dir: &Path, yaml: &str) -> Result<()> {
    let target = dir.join("scene.yaml");
    let tmp = dir.join(format!(".scene.yaml.tmp-{}", std::process::id()));
    let text = format!("# The resolved scene of this run (all defaults filled in), written by mpscreep.\n{yaml}");
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, &target).map_err(|e| Error::io(&target, e))?;
    Ok(())
}
