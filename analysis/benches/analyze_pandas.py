"""The peer of `cargo bench -p analysis --bench analyze`: the same analysis
in pandas (+ numpy, scipy): per-run metrics from the Parquet export, then per
configuration the success rate with Wilson and Clopper-Pearson intervals,
mean distance overhead with t, exponential, bootstrap percentile and BCa
intervals (9 999 resamples) and team expectations (100 000 Monte Carlo
samples for N = 1, 2, 5). Prints the seconds it took and its peak resident
memory in MiB (ru_maxrss) as its last line."""
import resource
import sys
import time

import numpy as np
import pandas as pd
from scipy import stats

root = sys.argv[1]
start = time.perf_counter()
runs = pd.read_parquet(f"{root}/runs", columns=["run_id", "success", "outcome_time_s", "source_x", "source_y", "source_radius", "param_threshold", "configuration"])
poses = pd.read_parquet(f"{root}/poses", columns=["run_id", "robot", "t", "x", "y"])
odor = pd.read_parquet(f"{root}/odor", columns=["run_id", "robot", "t", "value"])

poses["step"] = np.hypot(poses.groupby(["run_id", "robot"])["x"].diff(), poses.groupby(["run_id", "robot"])["y"].diff())
g = poses.groupby(["run_id", "robot"], sort=False)
per = g.agg(d_t=("step", "sum"), x0=("x", "first"), y0=("y", "first"), x1=("x", "last"), y1=("y", "last"), t0=("t", "first"), t1=("t", "last")).reset_index()
per = per.merge(runs, on="run_id")
start_d = np.hypot(per.x0 - per.source_x, per.y0 - per.source_y)
end_d = np.hypot(per.x1 - per.source_x, per.y1 - per.source_y)
per["d_u"] = start_d - np.where(per.success, 0.0, end_d)
per["d_o"] = per.d_t / per.d_u
per["time"] = np.where(per.success, per.outcome_time_s, per.t1 - per.t0)
od = odor.merge(runs[["run_id", "param_threshold"]], on="run_id")
od["hit"] = od.value > od.param_threshold
ratio = od.groupby("run_id")["hit"].mean().rename("ratio")
per = per.merge(ratio, on="run_id", how="left")
per["upwind_speed"] = per.d_u / per.time
per["mean_speed"] = per.d_t / per.time

rng = np.random.default_rng(0)
rows = []
for cfg, grp in per.groupby("configuration"):
    n = len(grp)
    k = int(grp.success.sum())
    ok = grp[grp.success]
    d = ok.d_o.to_numpy()
    m, s = d.mean(), d.std(ddof=1)
    t = stats.t.ppf(0.975, len(d) - 1) * s / np.sqrt(len(d))
    e = 2 * len(d) * (m - 1)
    exp = (1 + e / stats.chi2.ppf(0.975, 2 * len(d)), 1 + e / stats.chi2.ppf(0.025, 2 * len(d)))
    boot = rng.choice(d, size=(9999, len(d)), replace=True).mean(axis=1)
    perc = np.percentile(boot, [2.5, 97.5])
    bca = stats.bootstrap((d,), np.mean, n_resamples=9999, method="BCa", random_state=1).confidence_interval
    z = stats.norm.ppf(0.975)
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    cp = (stats.beta.ppf(0.025, k, n - k + 1) if k else 0.0, stats.beta.ppf(0.975, k + 1, n - k) if k < n else 1.0)
    q = np.where(grp.success, grp.d_o, np.inf)
    teams = {N: np.min(rng.choice(q, size=(100_000, N)), axis=1) for N in (1, 2, 5)}
    rows.append((cfg, n, k, p, c - h, c + h, cp, m, m - t, m + t, exp, perc, bca, ok.d_t.mean(), ok.time.mean(), ok.ratio.mean(), ok.upwind_speed.mean(), ok.mean_speed.mean(), {N: np.isfinite(v).mean() for N, v in teams.items()}))
table = pd.DataFrame(rows)
elapsed = time.perf_counter() - start
print(table.iloc[:, :10].to_string())
peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{elapsed:.3f} {peak_mib:.1f}")
