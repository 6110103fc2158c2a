//! `analyze --json` on the shipped Table 3.1 and ideal-casting sweeps,
//! against its output as it was before the analysis moves to a polars
//! pipeline (issue 15): every figure must stay within 1e-12. A regression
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
    ok_json(&[
        "sim",
        "runs",
        "--config",
        s(&config),
        "--out",
        s(&runs),
        "--json",
    ]);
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
}

#[test]
fn table_3_1_analysis_is_unchanged() {
    check("table-3-1");
}

#[test]
fn ideal_casting_analysis_is_unchanged() {
    check("casting-ideal");
}
