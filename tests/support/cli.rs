//! Running the `terrane` command and scratch directories, shared by the
//! command's test files (`#[path = "support/cli.rs"] mod cli;`).
#![allow(dead_code)] // each test file uses a part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `terrane args…` in the current directory.
pub fn terrane(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_terrane"))
        .args(args)
        .output()
        .expect("the terrane binary runs")
}

/// `terrane args…` in `cwd`.
pub fn terrane_in(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_terrane"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the terrane binary runs")
}

/// A fresh (removed, not created) path under the system temp directory,
/// unique to this test process: `terrane-<suite>-<name>-<pid>`.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("terrane-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Every file directly in `dir` with its bytes, sorted by name (to
/// compare two output directories byte for byte).
pub fn dir_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("the output directory exists")
        .map(|e| {
            let e = e.expect("a directory entry");
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).expect("a readable file"),
            )
        })
        .collect();
    v.sort();
    v
}
