"""Reads a Parquet export with Spark 4 in a local session, without options,
and runs the documented Spark SQL query of the per-run metrics
(analysis/queries/run-metrics.spark.sql) over it; prints JSON:
{"tables": {TABLE: {"rows": N, "types": {COLUMN: TYPE}}}, "metrics": [ROW]}.

Usage: spark_run_metrics.py QUERY_FILE EXPORT_DIR

The query file is run as it is but for EXPORT, statement by statement
(what `spark-sql -f` does). The session is kept small: two cores, no UI,
two shuffle partitions.
"""
import decimal
import json
import math
import re
import shutil
import sys

try:
    from pyspark.sql import SparkSession
except ImportError:
    sys.exit("pyspark is missing: run `make test-deps` (tests/interop/requirements.txt)")
if shutil.which("java") is None:
    sys.exit("no Java runtime: run `make test-deps` (Debian's openjdk-17-jre-headless)")

TABLES = ["runs", "poses", "odor", "wind", "device_events", "behaviour", "baselines"]

query_file, export = sys.argv[1:3]
spark = (
    SparkSession.builder.master("local[2]")
    .appName("plumelab-run-metrics")
    .config("spark.ui.enabled", "false")
    .config("spark.ui.showConsoleProgress", "false")
    .config("spark.sql.shuffle.partitions", "2")
    .config("spark.driver.memory", "1g")
    .config("spark.sql.session.timeZone", "UTC")
    .getOrCreate()
)
spark.sparkContext.setLogLevel("ERROR")

tables = {}
for table in TABLES:
    df = spark.read.parquet(f"{export}/{table}")
    tables[table] = {"rows": df.count(), "types": dict(df.dtypes)}

# Statements end with ';'; comments run to the end of the line (the query
# has no '--' or ';' inside a string).
text = open(query_file).read().replace("EXPORT", export)
text = re.sub(r"--[^\n]*", "", text)
statements = [s.strip() for s in text.split(";") if s.strip()]
result = None
for statement in statements:
    result = spark.sql(statement)
names = result.columns
metrics = []
for row in result.collect():
    item = {}
    for name in names:
        value = row[name]
        if isinstance(value, decimal.Decimal):
            sys.exit(f"column {name} is a decimal (a literal such as 1.0 rather than 1.0D?)")
        if isinstance(value, float) and not math.isfinite(value):
            value = None
        item[name] = value
    metrics.append(item)
spark.stop()
json.dump({"tables": tables, "metrics": metrics}, sys.stdout)
