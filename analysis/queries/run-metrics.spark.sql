-- plumelab's per-run metrics in Spark SQL (3.0 or later) over a Parquet
-- export's Hive layout (format plumelab.tables/3: its `baselines` table
-- holds the recorded thresholds), the same query as
-- run-metrics.duckdb.sql; checked
-- against `analyze` to 1e-9 in tests/spark.rs (a local Spark 4 session).
-- Replace EXPORT with the export folder (hdfs://, s3a:// ...). Spark
-- does not keep a file's row order, so a robot's poses are ordered by time.
-- Spark reads 1.0 as a decimal (and would round the ratio to 1e-5): 1.0D.
CREATE OR REPLACE TEMPORARY VIEW runs AS
    SELECT run_id, configuration, success, outcome_time_s,
           source_x, source_y, source_radius, param_threshold AS threshold
    FROM parquet.`EXPORT/runs`;
-- Camera (or simulation) poses; odometry only for a run without others.
CREATE OR REPLACE TEMPORARY VIEW poses AS
    SELECT run_id, robot, t, x, y,
           NOT (isnan(t) OR isnan(x) OR isnan(y)
                OR abs(t) = double('inf') OR abs(x) = double('inf') OR abs(y) = double('inf')) AS finite
    FROM (
        SELECT *, max(CASE WHEN origin <> 'odometry' THEN 1 ELSE 0 END)
                      OVER (PARTITION BY run_id) AS tracked
        FROM parquet.`EXPORT/poses`
    )
    WHERE origin <> 'odometry' OR tracked = 0;
-- Each robot's recorded threshold, else the run's threshold parameter.
CREATE OR REPLACE TEMPORARY VIEW odor AS
    SELECT o.run_id, o.robot, o.value,
           coalesce(b.threshold, r.threshold) AS plume_threshold
    FROM parquet.`EXPORT/odor` o
    JOIN runs r ON r.run_id = o.run_id
    LEFT JOIN parquet.`EXPORT/baselines` b ON b.run_id = o.run_id AND b.robot = o.robot
    LEFT JOIN (SELECT run_id, robot, min(t) AS released_t FROM poses GROUP BY run_id, robot) rl
        ON rl.run_id = o.run_id AND rl.robot = o.robot
    WHERE rl.released_t IS NULL OR o.t >= rl.released_t;

WITH
steps AS (
    SELECT run_id, robot, t, x, y,
           sqrt(pow(x - lag(x) OVER w, 2) + pow(y - lag(y) OVER w, 2)) AS step
    FROM poses
    WHERE finite
    WINDOW w AS (PARTITION BY run_id, robot ORDER BY t)
),
paths AS (
    SELECT run_id, robot, count(*) AS samples,
           min(t) AS t_first, min_by(x, t) AS x_first, min_by(y, t) AS y_first,
           max(t) AS t_last, max_by(x, t) AS x_last, max_by(y, t) AS y_last,
           coalesce(sum(step), 0D) AS d_t
    FROM steps
    GROUP BY run_id, robot
),
non_finite AS (
    SELECT run_id, robot, bool_or(NOT finite) AS non_finite FROM poses GROUP BY run_id, robot
),
candidates AS (
    SELECT r.*, p.robot, p.samples, p.t_first, p.t_last, p.d_t, n.non_finite,
           sqrt(pow(p.x_first - r.source_x, 2) + pow(p.y_first - r.source_y, 2)) AS start_distance,
           sqrt(pow(p.x_last - r.source_x, 2) + pow(p.y_last - r.source_y, 2)) AS end_distance
    FROM runs r
    JOIN paths p ON p.run_id = r.run_id
    JOIN non_finite n ON n.run_id = p.run_id AND n.robot = p.robot
),
result AS (
    SELECT * FROM (
        SELECT c.*, row_number() OVER (PARTITION BY run_id ORDER BY end_distance, robot) AS rank
        FROM candidates c
    ) WHERE rank = 1
),
plume AS (
    SELECT run_id, robot,
           bool_or(isnan(value) OR abs(value) = double('inf')) AS odor_non_finite,
           avg(CASE WHEN plume_threshold IS NULL THEN NULL
                    WHEN value > plume_threshold THEN 1.0D ELSE 0.0D END) AS ratio_in_plume
    FROM odor
    GROUP BY run_id, robot
),
metrics AS (
    SELECT result.*, plume.ratio_in_plume, plume.odor_non_finite,
           NOT non_finite AND samples >= 2 AS valid,
           start_distance - CASE WHEN success THEN 0 ELSE end_distance END AS d_u,
           CASE WHEN success THEN coalesce(outcome_time_s, t_last - t_first)
                ELSE t_last - t_first END AS time
    FROM result
    LEFT JOIN plume ON plume.run_id = result.run_id AND plume.robot = result.robot
)
SELECT run_id, configuration, success, robot,
       CASE WHEN valid THEN d_t END AS travelled_distance_m,
       CASE WHEN valid THEN d_u END AS upwind_distance_m,
       CASE WHEN valid AND start_distance > source_radius AND d_u > 1e-9 THEN d_t / d_u END
           AS distance_overhead,
       CASE WHEN valid AND success THEN time END AS time_to_target_s,
       CASE WHEN valid AND NOT odor_non_finite THEN ratio_in_plume END AS ratio_in_plume,
       CASE WHEN valid AND start_distance > source_radius AND d_u > 1e-9 AND time > 0
            THEN d_u / time END AS upwind_speed_m_s,
       CASE WHEN valid AND time > 0 THEN d_t / time END AS mean_speed_m_s
FROM metrics
ORDER BY run_id;
