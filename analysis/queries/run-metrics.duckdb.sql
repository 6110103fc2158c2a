-- plumelab's per-run metrics as one DuckDB query over a Parquet export's
-- Hive layout (`plumelab datasets export --format parquet`), with
-- `plumelab analyze`'s defaults: the raw path on the camera (or simulation)
-- poses (odometry poses only for a run that has no others), d_u to the
-- source centre, each robot's plume threshold the one its run recorded
-- (the `baselines` table, format plumelab.tables/3) else the run's
-- `threshold` parameter (no ratio in plume without either), counted from
-- each robot's first pose on (a session's fresh-air baseline comes before
-- it), the team's
-- result the robot that ended closest to the source. Replace EXPORT with
-- the export folder (or an s3:// URL). The rows
-- of a robot are in time order in their file, so file_row_number orders them.
-- Checked against `analyze` to 1e-9 in tests/interop.rs.
WITH
runs AS (
    SELECT run_id, configuration, success, outcome_time_s,
           source_x, source_y, source_radius, param_threshold AS threshold
    FROM read_parquet('EXPORT/runs/*/*.parquet', hive_partitioning = true)
),
poses AS (
    SELECT run_id, robot, t, x, y, filename, file_row_number,
           isfinite(t) AND isfinite(x) AND isfinite(y) AS finite
    FROM (
        SELECT *, max(CASE WHEN origin <> 'odometry' THEN 1 ELSE 0 END)
                      OVER (PARTITION BY run_id) AS tracked
        FROM read_parquet('EXPORT/poses/*/*.parquet', hive_partitioning = true,
                          filename = true, file_row_number = true)
    )
    WHERE origin <> 'odometry' OR tracked = 0
),
steps AS (
    SELECT run_id, robot, t, x, y,
           row_number() OVER w AS k,
           sqrt((x - lag(x) OVER w) ** 2 + (y - lag(y) OVER w) ** 2) AS step
    FROM poses
    WHERE finite
    WINDOW w AS (PARTITION BY run_id, robot ORDER BY filename, file_row_number)
),
paths AS (
    SELECT run_id, robot, count(*) AS samples,
           arg_min(t, k) AS t_first, arg_min(x, k) AS x_first, arg_min(y, k) AS y_first,
           arg_max(t, k) AS t_last, arg_max(x, k) AS x_last, arg_max(y, k) AS y_last,
           coalesce(sum(step), 0) AS d_t
    FROM steps
    GROUP BY run_id, robot
),
non_finite AS (
    SELECT run_id, robot, bool_or(NOT finite) AS non_finite
    FROM poses
    GROUP BY run_id, robot
),
result AS (
    SELECT r.*, p.robot, p.samples, p.t_first, p.t_last, p.d_t, n.non_finite,
           sqrt((p.x_first - r.source_x) ** 2 + (p.y_first - r.source_y) ** 2) AS start_distance,
           sqrt((p.x_last - r.source_x) ** 2 + (p.y_last - r.source_y) ** 2) AS end_distance
    FROM runs r
    JOIN paths p USING (run_id)
    JOIN non_finite n USING (run_id, robot)
    QUALIFY row_number() OVER (PARTITION BY r.run_id ORDER BY end_distance, p.robot) = 1
),
recorded AS (
    SELECT run_id, robot, threshold AS recorded_threshold
    FROM read_parquet('EXPORT/baselines/*/*.parquet', hive_partitioning = true)
),
released AS (
    SELECT run_id, robot, min(t) AS released_t
    FROM poses
    GROUP BY run_id, robot
),
odor AS (
    SELECT o.run_id, o.robot, o.value,
           coalesce(b.recorded_threshold, r.threshold) AS plume_threshold
    FROM read_parquet('EXPORT/odor/*/*.parquet', hive_partitioning = true) o
    JOIN runs r USING (run_id)
    LEFT JOIN recorded b USING (run_id, robot)
    LEFT JOIN released rl USING (run_id, robot)
    WHERE rl.released_t IS NULL OR o.t >= rl.released_t
),
plume AS (
    SELECT run_id, robot, bool_or(NOT isfinite(value)) AS odor_non_finite,
           avg(CASE WHEN plume_threshold IS NULL THEN NULL
                    WHEN value > plume_threshold THEN 1.0 ELSE 0.0 END) AS ratio_in_plume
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
    LEFT JOIN plume USING (run_id, robot)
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
