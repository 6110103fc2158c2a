//! Running the `plumelab` binary from the end-to-end tests.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

/// Runs `plumelab ARGS` to completion.
pub fn plumelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args(args)
        .output()
        .expect("plumelab runs")
}

/// Runs `plumelab ARGS`, which must succeed and print JSON on stdout.
pub fn ok_json(args: &[&str]) -> Value {
    let out = plumelab(args);
    assert!(
        out.status.success(),
        "plumelab {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{args:?}: not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Runs `plumelab ARGS`, which must fail as a command that could not do
/// its work (exit code 2); returns what it said on stderr.
pub fn fails(args: &[&str]) -> String {
    let out = plumelab(args);
    assert_eq!(out.status.code(), Some(2), "plumelab {args:?}");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
