#![allow(dead_code)]
//! Shared by the binary's test files: run `onde` and collect what it said.

use std::path::Path;
use std::process::{Command, Output};

/// `onde args` in `dir` with `env` added (and no `ONDE_LEVELS` from the
/// caller's environment).
pub fn run_in(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_onde"));
    cmd.args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", "/tmp")
        .env_remove("ONDE_LEVELS");
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("runs")
}

pub fn onde(args: &[&str]) -> (i32, String, String) {
    let out = run_in(&std::env::temp_dir(), args, &[]);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A headless run of a small pool: enough to write stats.
pub fn small_run<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "--headless",
        "--level",
        "pool",
        "--particles",
        "1000",
        "--frames",
        "2",
    ];
    args.extend_from_slice(extra);
    args
}
