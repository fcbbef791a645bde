//! Build script: records the git commit covey is compiled at as `COVEY_GIT_COMMIT` (read by
//! `covey::scenario::provenance::GIT_COMMIT` for `run.json`), when built from a checkout with git
//! on the path; otherwise the variable is absent. It reruns only when a file the build reads
//! changes (the sources, the scenarios, shaders and assets it embeds, `Cargo.*`), not when a
//! commit moves `HEAD`: a commit that changes none of them recompiles nothing (issue 29), and
//! `git_commit` names the commit the binary was compiled at.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
        .filter(|s| !s.is_empty())
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    for read in [
        "src",
        "scenarios",
        "shaders",
        "assets",
        "Cargo.toml",
        "Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={read}");
    }
    // `.git` is a folder in a clone and a file in a worktree; absent in a packaged crate.
    if !Path::new(".git").exists() {
        return;
    }
    let Some(commit) = git(&["rev-parse", "HEAD"]) else {
        return;
    };
    println!("cargo:rustc-env=COVEY_GIT_COMMIT={commit}");
}
