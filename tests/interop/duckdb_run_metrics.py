"""Runs the documented DuckDB query of the per-run metrics
(analysis/queries/run-metrics.duckdb.sql) over a Parquet export and prints
its rows as JSON.

Usage: duckdb_run_metrics.py QUERY_FILE EXPORT_DIR
"""
import json
import math
import sys

import duckdb

query_file, export = sys.argv[1:3]
query = open(query_file).read().replace("EXPORT", export)
con = duckdb.connect()
cursor = con.execute(query)
names = [d[0] for d in cursor.description]
rows = []
for row in cursor.fetchall():
    item = {}
    for name, value in zip(names, row):
        if isinstance(value, float) and not math.isfinite(value):
            value = None
        item[name] = value
    rows.append(item)
json.dump(rows, sys.stdout)
