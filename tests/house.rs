//! The house's walls, checked: which crate may depend on which.

/// The crates `cargo tree` lists for `package` over the edge kinds `edges`
/// (names only, each once).
fn dependencies(package: &str, edges: &str) -> Vec<String> {
    let out = std::process::Command::new(env!("CARGO"))
        .args([
            "tree",
            "-p",
            package,
            "-e",
            edges,
            "--prefix",
            "none",
            "--offline",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The run-log format stands below the simulator: nothing of `sim` in the
/// dependency tree of `datasets`, normal, build or dev.
#[test]
fn datasets_does_not_depend_on_sim() {
    let tree = dependencies("datasets", "normal,build,dev");
    assert!(tree.iter().any(|n| n == "nmea"), "{tree:?}");
    assert!(!tree.iter().any(|n| n == "sim"), "{tree:?}");
}

/// The simulator core builds without OpenCV and without calibration: the
/// synthetic lab that needs them is the `synth` crate.
#[test]
fn the_simulator_core_depends_on_datasets_only() {
    let tree = dependencies("sim", "normal,build");
    assert!(tree.iter().any(|n| n == "datasets"), "{tree:?}");
    for other in ["opencv", "calib", "lab", "synth", "tracker"] {
        assert!(
            !tree.iter().any(|n| n == other),
            "sim uses {other}: {tree:?}"
        );
    }
}

/// The lab's set-up (camera layout, capture manifest) sits below the
/// tracker and the synthetic lab, and pulls in no OpenCV.
#[test]
fn the_lab_description_needs_no_opencv() {
    let tree = dependencies("lab", "normal,build");
    assert!(tree.iter().any(|n| n == "calib"), "{tree:?}");
    for other in ["opencv", "sim", "synth", "tracker"] {
        assert!(
            !tree.iter().any(|n| n == other),
            "lab uses {other}: {tree:?}"
        );
    }
}
