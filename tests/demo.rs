//! `plumelab demo` end to end: every step ran and says what it found, and
//! the reports open in headless Chromium with every figure drawn and no
//! console message.

use std::path::Path;

use serde_json::Value;

mod common;
use common::chromium::renders_cleanly;
use common::{ok_json, s};

fn result<'a>(summary: &'a Value, step: usize, name: &str) -> &'a str {
    summary["steps"][step]["results"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r[0].as_str().unwrap().contains(name))
        .unwrap_or_else(|| panic!("step {step} has no '{name}': {}", summary["steps"][step]))[1]
        .as_str()
        .unwrap()
}

/// The first number after `after` in `text`.
fn number_after(text: &str, after: &str) -> f64 {
    text.split(after)
        .nth(1)
        .and_then(|r| r.trim().split([' ', ',']).next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number after '{after}' in '{text}'"))
}

#[test]
fn the_demo_runs_every_step_and_its_reports_render() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let summary = ok_json(&["demo", "--out", s(&out), "--seed", "7", "--json"]);
    let steps = summary["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 6, "{summary}");
    // 1: the rose pattern's reconstruction within a centimetre.
    let rose = result(&summary, 0, "reconstruction against the truth");
    assert!(number_after(rose, "global mean") < 10.0, "{rose}");
    // 2: the wind board within the thesis's few degrees.
    let wind = result(&summary, 1, "estimated wind angle");
    assert!(number_after(wind, "standard error") < 6.0, "{wind}");
    // 4: tracked back through the calibrated cameras to centimetres.
    for step_result in steps[3]["results"].as_array().unwrap() {
        let text = step_result[1].as_str().unwrap();
        assert!(number_after(text, "mean") < 15.0, "{text}");
    }
    // 5: the rehearsed session ended with the devices safe.
    let session = result(&summary, 4, "session");
    assert!(
        session.contains("trigger box after: disabled") && session.contains("pump after: stopped"),
        "{session}"
    );
    // 6: the reports, with where the numbers came from and the thesis's
    // real robots beside the simulated Table 3.1.
    let report = Path::new(summary["report"].as_str().unwrap());
    let dom = renders_cleanly(report, 5);
    assert!(dom.contains("How this data was made") && dom.contains("Where the numbers come from"));
    assert!(dom.contains("plumelab sim rose"));
    let table = Path::new(summary["table_3_1_report"].as_str().unwrap());
    let dom = renders_cleanly(table, 5);
    assert!(
        dom.contains("real robots") && dom.contains("1.4323"),
        "no thesis values"
    );
}
