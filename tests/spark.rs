//! The cluster route through Spark: a small sweep exported with
//! `datasets export` in two shards into one folder, read by Spark 4 (a
//! local session), pandas and DuckDB without options, and the shipped
//! `analysis/queries/run-metrics.spark.sql` (unmodified but for the export
//! path) against `analyze`'s runs.csv run by run. Needs pyspark and a Java
//! runtime (`make test-deps`); a missing one is a failure, not a skip.

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::Value;

mod common;
use common::{interop_json, ok_json, s, simulate, split_configurations};

const TABLES: [&str; 7] = [
    "runs",
    "poses",
    "odor",
    "wind",
    "device_events",
    "behaviour",
    "baselines",
];

#[test]
fn spark_pandas_and_duckdb_read_an_export_in_two_shards_and_spark_gives_analyze() {
    let tmp = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sweep = root.join("tests/interop/spark-sweep.toml");
    let runs = tmp.path().join("runs");
    simulate(&sweep, &runs);
    let analysis = tmp.path().join("analysis");
    ok_json(&["analyze", s(&runs), "--out", s(&analysis), "--json"]);

    // Two shards (alternate configurations), exported into one folder.
    let shard = |side: &str| tmp.path().join(format!("shard-{side}"));
    assert_eq!(split_configurations(&runs, &shard("a"), &shard("b")), 3);
    let export = tmp.path().join("export");
    let mut rows: BTreeMap<String, u64> = BTreeMap::new();
    for side in ["a", "b"] {
        let summary = ok_json(&[
            "datasets",
            "export",
            s(&shard(side)),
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
    assert_eq!(rows["runs"], 9);

    // pandas and DuckDB, without options: every table, every row.
    let read = interop_json("read_tables.py", &[&export]);
    for reader in ["pandas", "duckdb"] {
        for table in TABLES {
            assert_eq!(
                read[reader][table]["rows"].as_u64(),
                Some(rows[table]),
                "{reader} {table}"
            );
        }
        let found = read[reader]["poses"]["configurations"].as_array().unwrap();
        assert_eq!(found, &["alone", "spiral", "trio"], "{reader}");
    }
    assert_eq!(read["pandas"]["runs"]["start_time"], "datetime64[us, UTC]");
    assert_eq!(
        read["duckdb"]["runs"]["start_time"],
        "TIMESTAMP WITH TIME ZONE"
    );

    // Spark 4, without options: every table, then the shipped query.
    let spark = interop_json(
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

    let runs_csv = analysis.join("runs.csv");
    let ours = common::runs_csv(&runs_csv);
    let metrics = spark["metrics"].as_array().unwrap();
    assert_eq!(metrics.len(), ours.len(), "Spark gives every run once");
    for row in metrics {
        let id = row["run_id"].as_str().unwrap();
        for name in ["configuration", "success", "robot"] {
            let got = match &row[name] {
                Value::String(text) => text.clone(),
                other => other.to_string(),
            };
            assert_eq!(got, ours[id][name], "{id} {name}");
        }
    }
    common::assert_query_rows_agree("Spark", metrics, &runs_csv);
}
