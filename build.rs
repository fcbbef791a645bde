//! Build script: records the git commit covey is built from as `COVEY_GIT_COMMIT` (read by
//! `covey::scenario::provenance::GIT_COMMIT` for `run.json`), when built from a checkout with git
//! on the path; otherwise the variable is absent. It reruns only when `HEAD` or the branch it
//! points at moves, so an ordinary rebuild runs no git at all.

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
    // `.git` is a folder in a clone and a file in a worktree; absent in a packaged crate.
    if !Path::new(".git").exists() {
        return;
    }
    let Some(commit) = git(&["rev-parse", "HEAD"]) else {
        return;
    };
    println!("cargo:rustc-env=COVEY_GIT_COMMIT={commit}");
    let mut watch = vec!["HEAD".to_string()];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch.push(branch);
    }
    watch.push("packed-refs".into());
    for name in watch {
        if let Some(path) = git(&["rev-parse", "--git-path", &name]) {
            if Path::new(&path).exists() {
                println!("cargo:rerun-if-changed={path}");
            }
        }
    }
}
