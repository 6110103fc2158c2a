"""Reads every table of a Parquet export with pandas (pyarrow) and DuckDB,
each without options, and prints JSON: {"pandas": {TABLE: {"rows": N,
"start_time": TYPE}}, "duckdb": {...}} (start_time's type for `runs` only).

Usage: read_tables.py EXPORT_DIR
"""
import json
import sys

try:
    import duckdb
    import pandas as pd
except ImportError as e:
    sys.exit(f"{e.name} is missing: run `make test-deps` (tests/interop/requirements.txt)")

TABLES = ["runs", "poses", "odor", "wind", "device_events", "behaviour", "baselines"]

export = sys.argv[1]
out = {"pandas": {}, "duckdb": {}}
for table in TABLES:
    df = pd.read_parquet(f"{export}/{table}")
    entry = {"rows": len(df), "configurations": sorted(map(str, df["configuration"].unique()))}
    if table == "runs":
        entry["start_time"] = str(df["start_time"].dtype)
    out["pandas"][table] = entry
    # DuckDB finds the Hive partition column by itself.
    files = f"read_parquet('{export}/{table}/*/*.parquet')"
    entry = {
        "rows": duckdb.sql(f"SELECT count(*) FROM {files}").fetchall()[0][0],
        "configurations": [
            r[0] for r in duckdb.sql(f"SELECT DISTINCT configuration FROM {files} ORDER BY 1").fetchall()
        ],
    }
    if table == "runs":
        rel = duckdb.sql(f"SELECT start_time FROM {files}")
        entry["start_time"] = str(rel.types[0])
    out["duckdb"][table] = entry
json.dump(out, sys.stdout)
