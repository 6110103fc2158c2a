//! The cluster route through Spark: a small sweep exported with
//! `datasets export` in two shards into one folder, read by Spark 4 (a
//! local session), pandas and DuckDB without options, and the shipped
//! `analysis/queries/run-metrics.spark.sql` (unmodified but for the export
//! path) against `analyze`'s runs.csv run by run. Needs pyspark and a Java
//! runtime (`make test-deps`); a missing one is a failure, not a skip.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use serde_json::Value;

mod common;
use common::{ok_json, s};

/// Three configurations (one robot, a team of two, casting), four runs each.
const SWEEP: &str = r#"
name = "spark"
seed = 7
runs_per_configuration = 4
[defaults]
algorithm = { kind = "surge-cast", d_cast_m = 0.4, d_lost_m = 0.614 }
[[configuration]]
label = "single"
[[configuration]]
label = "pair"
team = { size = 2 }
[[configuration]]
label = "casting"
algorithm = { kind = "casting", beta_deg = 30.0, d_lost_m = 0.614 }
"#;

const TABLES: [&str; 6] = [
    "runs",
    "poses",
    "odor",
    "wind",
    "device_events",
    "behaviour",
];

/// Runs a script of tests/interop with python3; it must succeed and print JSON.
fn interop(script: &str, args: &[&Path]) -> Value {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("python3")
        .arg(root.join("tests/interop").join(script))
        .args(args)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{script} failed (install pyspark, pandas, DuckDB and a Java runtime with `make test-deps`): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{script}: not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

#[test]
fn spark_pandas_and_duckdb_read_an_export_in_two_shards_and_spark_gives_analyze() {
    let tmp = tempfile::tempdir().unwrap();
    let sweep = tmp.path().join("sweep.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let runs = tmp.path().join("runs");
    ok_json(&[
        "sim",
        "runs",
        "--config",
        s(&sweep),
        "--out",
        s(&runs),
        "--json",
    ]);
    let analysis = tmp.path().join("analysis");
    ok_json(&["analyze", s(&runs), "--out", s(&analysis), "--json"]);

    // Two shards (alternate configurations), exported into one folder.
    let mut configurations: Vec<_> = std::fs::read_dir(&runs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    configurations.sort();
    assert_eq!(configurations.len(), 3);
    let export = tmp.path().join("export");
    let mut rows: BTreeMap<String, u64> = BTreeMap::new();
    for side in ["a", "b"] {
        let shard = tmp.path().join(format!("shard-{side}"));
        for (i, dir) in configurations.iter().enumerate() {
            if (i % 2 == 0) == (side == "a") {
                std::fs::create_dir_all(&shard).unwrap();
                std::fs::rename(dir, shard.join(dir.file_name().unwrap())).unwrap();
            }
        }
        let summary = ok_json(&[
            "datasets",
            "export",
            s(&shard),
            "--format",
            "parquet",
            "--out",
            s(&export),
            "--json",
        ]);
        for (table, n) in summary["rows"].as_object().unwrap() {
            *rows.entry(table.clone()).or_default() += n.as_u64().unwrap();
        }
    }
    assert_eq!(rows["runs"], 12);

    // pandas and DuckDB, without options: every table, every row.
    let read = interop("read_tables.py", &[&export]);
    for reader in ["pandas", "duckdb"] {
        for table in TABLES {
            assert_eq!(
                read[reader][table]["rows"].as_u64(),
                Some(rows[table]),
                "{reader} {table}"
            );
        }
        let found = read[reader]["poses"]["configurations"].as_array().unwrap();
        assert_eq!(found, &["casting", "pair", "single"], "{reader}");
    }
    assert_eq!(read["pandas"]["runs"]["start_time"], "datetime64[us, UTC]");
    assert_eq!(
        read["duckdb"]["runs"]["start_time"],
        "TIMESTAMP WITH TIME ZONE"
    );

    // Spark 4, without options: every table, then the shipped query.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spark = interop(
        "spark_run_metrics.py",
        &[
            &root.join("analysis/queries/run-metrics.spark.sql"),
            &export,
        ],
    );
    for table in TABLES {
        assert_eq!(
            spark["tables"][table]["rows"].as_u64(),
            Some(rows[table]),
            "Spark {table}"
        );
    }
    assert_eq!(spark["tables"]["runs"]["types"]["start_time"], "timestamp");
    assert_eq!(spark["tables"]["poses"]["types"]["configuration"], "string");

    let text = std::fs::read_to_string(analysis.join("runs.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let field = |fields: &[String], name: &str| {
        fields[header.iter().position(|h| *h == name).unwrap()].clone()
    };
    let ours: BTreeMap<String, Vec<String>> = lines
        .map(|l| {
            let fields: Vec<String> = l.split(',').map(str::to_string).collect();
            (fields[0].clone(), fields)
        })
        .collect();
    let metrics = spark["metrics"].as_array().unwrap();
    assert_eq!(metrics.len(), ours.len(), "Spark gives every run once");
    for row in metrics {
        let id = row["run_id"].as_str().unwrap();
        let mine = &ours[id];
        assert_eq!(
            row["configuration"],
            field(mine, "configuration").as_str(),
            "{id}"
        );
        assert_eq!(
            row["success"].as_bool().unwrap().to_string(),
            field(mine, "success"),
            "{id}"
        );
        assert_eq!(
            row["robot"].as_u64().unwrap().to_string(),
            field(mine, "robot"),
            "{id}"
        );
        for name in [
            "travelled_distance_m",
            "upwind_distance_m",
            "distance_overhead",
            "time_to_target_s",
            "ratio_in_plume",
            "upwind_speed_m_s",
            "mean_speed_m_s",
        ] {
            let want: Option<f64> = field(mine, name).parse().ok();
            match (row[name].as_f64(), want) {
                (Some(g), Some(w)) => assert!(
                    (g - w).abs() <= 1e-9 * w.abs().max(1.0),
                    "{id} {name}: Spark {g}, analyze {w}"
                ),
                (g, w) => assert_eq!(g, w, "{id} {name}"),
            }
        }
    }
}
