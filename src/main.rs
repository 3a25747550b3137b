//! `mpscreep`: the command line. Parses arguments, loads and validates the scene, runs the
//! pipeline and maps errors to exit codes (0 success, 1 the run failed, 2 bad input or usage).

mod cli;

use std::io::IsTerminal;
use std::process::ExitCode;

use clap::Parser;

use cli::{Cli, Command, StageArg};
use mpscreep::config::load_scene;
use mpscreep::pipeline::{self, Options, Stage};

fn stage(s: StageArg) -> Stage {
    match s {
        StageArg::Generate => Stage::Generate,
        StageArg::Neighbors => Stage::Neighbors,
        StageArg::Preload => Stage::Preload,
        StageArg::Creep => Stage::Creep,
    }
}

fn threads(n: Option<usize>) -> anyhow::Result<usize> {
    match n {
        Some(0) => Err(mpscreep::Error::Input("--threads must be at least 1".into()).into()),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)),
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run { scene, out, until, force, threads: t, quiet, mut set } => {
            if let Some(dir) = out {
                set.push(format!("output.dir={}", serde_yaml::to_string(&dir.display().to_string())?.trim()));
            }
            let scene = load_scene(&scene, &set)?;
            let opts = Options {
                force,
                until: until.map(stage),
                threads: threads(t)?,
                progress: !quiet && std::io::stderr().is_terminal(),
            };
            let mut log = |line: &str| {
                if !quiet {
                    println!("{line}");
                }
            };
            pipeline::run(&scene, &opts, &mut log)?;
            if !quiet {
                println!("results in {}", scene.output.dir.display());
            }
            Ok(())
        }
        Command::Check { scene, set } => {
            let scene = load_scene(&scene, &set)?;
            print!("{}", mpscreep::report::check(&scene)?);
            Ok(())
        }
        Command::Inspect { file } => {
            print!("{}", mpscreep::io::hdf5::inspect(&file)?);
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let code = match e.downcast_ref::<mpscreep::Error>() {
                Some(err) => err.exit_code(),
                None => match e.downcast_ref::<mpscreep::error::SceneError>() {
                    Some(_) => 2,
                    None => 1,
                },
            };
            eprintln!("error: {e}");
            ExitCode::from(code as u8)
        }
    }
}
