"""Reads plumelab's exported files with the tools other labs use.

Usage: check_interop.py PARQUET_DIR RUNS_DIR EXPECTED_JSON

EXPECTED_JSON holds {"runs": N, "poses": N, "configurations": [...],
"messages_per_file": {file: {topic: n}}}. Exits non-zero with a message
on any mismatch.
"""
import glob
import json
import os
import sys

import duckdb
import pandas as pd
import pyarrow.dataset as ds
from mcap.reader import make_reader


def fail(msg):
    print(f"interop check failed: {msg}", file=sys.stderr)
    sys.exit(1)


parquet_dir, runs_dir, expected_path = sys.argv[1:4]
expected = json.load(open(expected_path))

# pandas (pyarrow engine) reads the Hive-partitioned folders directly.
runs = pd.read_parquet(os.path.join(parquet_dir, "runs"))
poses = pd.read_parquet(os.path.join(parquet_dir, "poses"))
if len(runs) != expected["runs"]:
    fail(f"pandas read {len(runs)} runs, expected {expected['runs']}")
if len(poses) != expected["poses"]:
    fail(f"pandas read {len(poses)} poses, expected {expected['poses']}")
if sorted(map(str, poses["configuration"].unique())) != sorted(expected["configurations"]):
    fail(f"configurations {poses['configuration'].unique()} != {expected['configurations']}")
for col in ["run_id", "campaign", "configuration", "algorithm", "outcome", "success", "source_x",
            "source_y", "source_radius", "start_time", "duration_s"]:
    if col not in runs.columns:
        fail(f"runs table lacks {col}")
if str(runs["start_time"].dtype) != "datetime64[us, UTC]":
    fail(f"start_time is {runs['start_time'].dtype}")

# pyarrow datasets with Hive partitioning.
table = ds.dataset(os.path.join(parquet_dir, "poses"), format="parquet", partitioning="hive").to_table()
if table.num_rows != expected["poses"]:
    fail(f"pyarrow read {table.num_rows} poses")

# DuckDB.
n = duckdb.sql(
    f"select count(*) from read_parquet('{parquet_dir}/poses/*/*.parquet', hive_partitioning=true)"
).fetchall()[0][0]
if n != expected["poses"]:
    fail(f"duckdb read {n} poses")

# The MCAP reference reader.
for path, topics in expected["messages_per_file"].items():
    with open(os.path.join(runs_dir, path), "rb") as f:
        reader = make_reader(f)
        counts = {}
        for schema, channel, message in reader.iter_messages():
            if schema.encoding != "jsonschema" or channel.message_encoding != "json":
                fail(f"{path}: {channel.topic} is {schema.encoding}/{channel.message_encoding}")
            json.loads(message.data)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        if counts != topics:
            fail(f"{path}: messages {counts} != {topics}")
        names = [m.name for m in reader.iter_metadata()]
        if "plumelab.run" not in names:
            fail(f"{path}: metadata records {names}")
print("interop ok: pandas, pyarrow, duckdb, mcap")
