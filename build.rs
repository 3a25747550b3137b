//! Records the git commit of the build (empty when unknown) for the provenance attributes of
//! every result file.
fn main() {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    let dirty = std::process::Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| !o.stdout.is_empty())
        .unwrap_or(false);
    let commit = if !commit.is_empty() && dirty { format!("{commit}-dirty") } else { commit };
    println!("cargo:rustc-env=MPSCREEP_GIT_COMMIT={commit}");
    // Rebuild when the commit changes: HEAD and the index of this checkout's git directory, and
    // the branch HEAD names (in a `git worktree` `.git` is a file and the refs live in the
    // common directory, so the fixed paths `.git/HEAD` would never match).
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
            .filter(|s| !s.is_empty())
    };
    match (git(&["rev-parse", "--git-dir"]), git(&["rev-parse", "--git-common-dir"])) {
        (Some(dir), Some(common)) => {
            let mut watch = vec![format!("{dir}/HEAD"), format!("{dir}/index"), format!("{common}/packed-refs")];
            if let Some(branch) = git(&["rev-parse", "--symbolic-full-name", "HEAD"]).filter(|b| b.starts_with("refs/")) {
                watch.push(format!("{common}/{branch}"));
            }
            // Only files that exist: cargo reruns the script on every build for a missing one.
            for path in watch.iter().filter(|p| std::path::Path::new(p).exists()) {
                println!("cargo:rerun-if-changed={path}");
            }
        }
        _ => {
            println!("cargo:rerun-if-changed=.git/HEAD");
            println!("cargo:rerun-if-changed=.git/index");
        }
    }
}
