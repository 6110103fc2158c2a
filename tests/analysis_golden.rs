//! `analyze --json` on the shipped Table 3.1 and ideal-casting sweeps,
//! against its output as it was before the analysis moved to a polars
//! pipeline (issue 15): every figure must stay within 1e-12, from the run
//! files and from their Parquet export in two shards analysed in one call;
//! and the README's DuckDB query of the per-run metrics agrees to 1e-9. A regression
//! guard, not a check of correctness (that is `analysis/tests`' job, against
//! closed forms and published tables). Regenerate only when a change of
//! figures is intended and explained: `PLUMELAB_BLESS=1 cargo test --test analysis_golden`.

use std::path::Path;

use serde_json::Value;

mod common;
use common::{ok_json, s};

/// Differences between `got` and `want` (numbers to 1e-12 relative to
/// max(1, |want|); "seconds" ignored), as paths.
fn compare(got: &Value, want: &Value, path: &str, out: &mut Vec<String>) {
    match (got, want) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, w) in b {
                if k == "seconds" {
                    continue;
                }
                match a.get(k) {
                    Some(g) => compare(g, w, &format!("{path}.{k}"), out),
                    None => out.push(format!("{path}.{k}: missing")),
                }
            }
            for k in a.keys().filter(|k| !b.contains_key(*k) && *k != "seconds") {
                out.push(format!("{path}.{k}: new"));
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                out.push(format!("{path}: {} items, was {}", a.len(), b.len()));
            }
            for (i, (g, w)) in a.iter().zip(b).enumerate() {
                compare(g, w, &format!("{path}[{i}]"), out);
            }
        }
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
            if (g - w).abs() > 1e-12 * w.abs().max(1.0) {
                out.push(format!("{path}: {g}, was {w}"));
            }
        }
        (g, w) if g != w => out.push(format!("{path}: {g}, was {w}")),
        _ => {}
    }
}

fn check(sweep: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let runs = tmp.path().join("runs");
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("sim/sweeps/{sweep}.toml"));
    common::simulate(&config, &runs);
    let got = ok_json(&[
        "analyze",
        s(&runs),
        "--out",
        s(&tmp.path().join("analysis")),
        "--seed",
        "3",
        "--json",
    ]);
    let golden =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/analyze-{sweep}.json"));
    if std::env::var_os("PLUMELAB_BLESS").is_some() {
        std::fs::write(&golden, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        return;
    }
    let want: Value = serde_json::from_str(&std::fs::read_to_string(&golden).unwrap()).unwrap();
    let mut differences = Vec::new();
    compare(&got, &want, sweep, &mut differences);
    assert!(
        differences.is_empty(),
        "{} differences:\n{}",
        differences.len(),
        differences.join("\n")
    );

    // The same figures from the sweep exported to Parquet in two shards
    // (half the configurations each), analysed in one call.
    let (a, b) = (tmp.path().join("shard-a"), tmp.path().join("shard-b"));
    common::split_configurations(
        &runs,
        &tmp.path().join("runs-a"),
        &tmp.path().join("runs-b"),
    );
    for side in ["a", "b"] {
        ok_json(&[
            "datasets",
            "export",
            s(&tmp.path().join(format!("runs-{side}"))),
            "--format",
            "parquet",
            "--out",
            s(&tmp.path().join(format!("shard-{side}"))),
            "--json",
        ]);
    }
    let analysis = tmp.path().join("analysis-shards");
    let from_shards = ok_json(&[
        "analyze",
        s(&a),
        s(&b),
        "--out",
        s(&analysis),
        "--seed",
        "3",
        "--json",
    ]);
    let mut differences = Vec::new();
    compare(
        &from_shards,
        &want,
        &format!("{sweep} (Parquet shards)"),
        &mut differences,
    );
    assert!(
        differences.is_empty(),
        "{} differences:\n{}",
        differences.len(),
        differences.join("\n")
    );
    duckdb_agrees(&[&a, &b], &analysis.join("runs.csv"));
}

/// The README's DuckDB query of the per-run metrics gives `analyze`'s
/// runs.csv to 1e-9, run by run.
fn duckdb_agrees(exports: &[&Path], runs_csv: &Path) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut checked = 0;
    for export in exports {
        let rows: Vec<Value> = serde_json::from_value(common::interop_json(
            "duckdb_run_metrics.py",
            &[
                &root.join("analysis/queries/run-metrics.duckdb.sql"),
                export,
            ],
        ))
        .unwrap();
        assert!(!rows.is_empty());
        checked += common::assert_query_rows_agree("DuckDB", &rows, runs_csv);
    }
    assert_eq!(
        checked,
        common::runs_csv(runs_csv).len(),
        "DuckDB saw every run"
    );
}

#[test]
fn table_3_1_analysis_is_unchanged() {
    check("table-3-1");
}

#[test]
fn ideal_casting_analysis_is_unchanged() {
    check("casting-ideal");
}
