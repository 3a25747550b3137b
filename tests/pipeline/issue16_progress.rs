//! Issue 16, items 4 and 6: one progress display per run, and `--quiet` silences progress,
//! never a warning. Through the real binary, whose stdout and stderr are pipes here (not a
//! terminal): stage lines on stdout, plain progress lines of the march on stderr, no escape
//! codes; warnings always on stderr. (The ETA estimator: tests/unit/progress.rs.)

use super::{corpus_dir, mpscreep, Outcome, TempDir};

/// The lines of `text` that start with `prefix`.
fn lines_starting<'a>(text: &'a str, prefix: &str) -> Vec<&'a str> {
    text.lines().filter(|l| l.starts_with(prefix)).collect()
}

fn assert_no_escape_codes(o: &Outcome) {
    for (name, text) in [("stdout", &o.stdout), ("stderr", &o.stderr)] {
        assert!(!text.contains('\x1b') && !text.contains('\r'), "{name} has terminal control codes:\n{}", o.describe());
    }
}

#[test]
fn issue16_non_terminal_run_prints_stage_lines_and_no_escape_codes() {
    let work = TempDir::new("issue16-plain");
    let out = work.join("run");
    let run = |flags: &[&str]| {
        let mut args = vec!["run", "base_valid.yaml", "--out", out.to_str().unwrap(), "--threads", "1"];
        args.extend(flags);
        mpscreep(&args, &corpus_dir())
    };
    let o = run(&[]);
    assert_eq!(o.code, Some(0), "{}", o.describe());
    assert_no_escape_codes(&o);
    // One line per finished stage, in order, with what it did and its time.
    let lines: Vec<&str> = o.stdout.lines().collect();
    let expected = ["generate: ran (", "neighbors: ran (", "preload: ran (", "creep: ran (", "results: results.vtkhdf (", "results in "];
    assert_eq!(lines.len(), expected.len(), "{}", o.describe());
    for (line, start) in lines.iter().zip(expected) {
        assert!(line.starts_with(start), "expected a line starting with {start:?}:\n{}", o.describe());
    }
    for line in &lines[..4] {
        assert!(line.contains(" s: "), "no time in {line:?}:\n{}", o.describe());
    }
    // The march's progress on stderr as plain lines (at every output time, here 0, 1 and 10 h:
    // the march is far shorter than the 30 s between timed lines), nothing else.
    assert!(!o.stderr.is_empty(), "no progress lines:\n{}", o.describe());
    for line in o.stderr.lines() {
        assert!(line.starts_with("creep: t = ") && line.contains(" / 10 h, ") && line.contains(" rejected, ETA "), "{}", o.describe());
    }
    assert!(o.stderr.contains("creep: t = 1.000 / 10 h, "), "{}", o.describe());
    assert!(o.stderr.contains("creep: t = 10.00 / 10 h, "), "{}", o.describe());

    // A rerun skips every stage and says so; there is no march to report.
    let o = run(&[]);
    assert_eq!(o.code, Some(0), "{}", o.describe());
    assert_no_escape_codes(&o);
    for stage in ["generate", "neighbors", "preload", "creep"] {
        assert_eq!(lines_starting(&o.stdout, &format!("{stage}: skipped, ")).len(), 1, "{stage}:\n{}", o.describe());
    }
    assert!(o.stderr.is_empty(), "{}", o.describe());

    // -v: the log records and the progress lines share stderr, line by line.
    let o = run(&["--force", "-v", "--set", "time.first_step=2"]);
    assert_eq!(o.code, Some(0), "{}", o.describe());
    assert_no_escape_codes(&o);
    assert!(o.stderr.contains("info: creep: step of "), "{}", o.describe());
    assert!(o.stderr.contains("creep: t = 10.00 / 10 h, "), "{}", o.describe());
    for line in o.stderr.lines() {
        assert!(line.starts_with("info: ") || line.starts_with("creep: t = "), "a broken line {line:?}:\n{}", o.describe());
    }

    // --quiet: nothing at all (this scene has no warning).
    let o = run(&["--force", "--quiet"]);
    assert_eq!(o.code, Some(0), "{}", o.describe());
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{}", o.describe());
}

#[test]
fn issue16_quiet_never_hides_a_warning() {
    // A jittered scene with the collocation scheme `consistent` (base_valid.yaml's) gets the
    // accuracy warning of src/report.rs: with and without --quiet, on stderr, before anything
    // else; never on stdout.
    let work = TempDir::new("issue16-quiet-warning");
    let warning = "warning: particles.jitter = 0.05 with kernel.scheme `consistent`: ";
    for quiet in [false, true] {
        let out = work.join(format!("run-{quiet}"));
        let mut args = vec!["run", "base_valid.yaml", "--out", out.to_str().unwrap(), "--threads", "1", "--set", "particles.jitter=0.05"];
        if quiet {
            args.push("--quiet");
        }
        let o = mpscreep(&args, &corpus_dir());
        assert_eq!(o.code, Some(0), "{}", o.describe());
        assert_no_escape_codes(&o);
        assert!(o.stderr.starts_with(warning), "quiet {quiet}: the warning is not on stderr:\n{}", o.describe());
        assert_eq!(lines_starting(&o.stderr, "warning: ").len(), 1, "quiet {quiet}:\n{}", o.describe());
        assert!(!o.stdout.contains("warning:"), "quiet {quiet}: a warning on stdout:\n{}", o.describe());
        if quiet {
            assert!(o.stdout.is_empty(), "--quiet printed stage lines:\n{}", o.describe());
            assert_eq!(o.stderr.lines().count(), 1, "--quiet printed progress:\n{}", o.describe());
        } else {
            assert!(o.stdout.contains("creep: ran"), "{}", o.describe());
        }
    }
}
