//! The `# key: value` lines of a scan: read into [`ScanMetadata`] and
//! written back from it.

use std::fmt::Write as _;
use std::path::Path;

use super::{ScanError, ScanMetadata, ScanSource, SCAN_FORMAT};

/// The key of the format line.
const FORMAT_KEY: &str = "format";

/// The keys with a field of their own in [`ScanMetadata`].
const NAMED_KEYS: [&str; 9] = [
    "date",
    "sensor",
    "averaging_s",
    "samples_per_point",
    "source",
    "flow",
    "wind_speed_m_s",
    "arena",
    "obstacles",
];

/// The documented keys kept in [`ScanMetadata::other`] as text: the
/// traversing system's sampling and the probe's response (which a fit of
/// the scan reads) and a synthetic scan's account of its simulated tunnel.
/// Any other `# word: text` line is a comment.
pub const FURTHER_METADATA_KEYS: [&str; 10] = [
    // Seconds the probe waits at a point before its readings count.
    "settle_s",
    // The odor board's seconds to 90 % of a step rising and recovering.
    "sensor_rise_t90_s",
    "sensor_recovery_t90_s",
    // The source disc's radius, metres.
    "source_radius_m",
    // A synthetic scan's simulation step, configuration, seed, plume (JSON),
    // wind drift per metre and wind readings per point.
    "dt_s",
    "configuration",
    "seed",
    "simulated_plume",
    "simulated_wind_drift_per_m",
    "wind_readings_per_point",
];

/// Whether `key` is a documented metadata key (the format line's, a named
/// field's or one of [`FURTHER_METADATA_KEYS`]).
fn is_documented(key: &str) -> bool {
    key == FORMAT_KEY || NAMED_KEYS.contains(&key) || FURTHER_METADATA_KEYS.contains(&key)
}

/// A metadata key: letters, digits, `_`, `-` and `.`.
fn is_key(key: &str) -> bool {
    !key.is_empty()
        && key
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.'))
}

/// `(key, value)` of a `#` comment's text when it is a metadata line
/// (`key: value`, the key a documented one); `None` for a comment (any
/// other text, `# Note: ...` included).
pub(super) fn key_value(comment: &str) -> Option<(&str, &str)> {
    let (key, value) = comment.split_once(':')?;
    let key = key.trim();
    is_documented(key).then(|| (key, value.trim()))
}

/// Reads the metadata lines of a file (`(line, comment text after '#')`)
/// into `metadata`: each key once, the format line checked, then
/// `overrides` (given outside the file, line 0) set over them.
pub(super) fn read(
    comments: &[(usize, &str)],
    overrides: &[(String, String)],
    origin: &Path,
) -> Result<ScanMetadata, ScanError> {
    let mut metadata = ScanMetadata::default();
    let mut seen: Vec<(&str, usize)> = Vec::new();
    let bad = |line: usize, key: &str, reason: String| ScanError::Metadata {
        path: origin.to_path_buf(),
        line,
        key: key.to_string(),
        reason,
    };
    for &(line, comment) in comments {
        let Some((key, value)) = key_value(comment) else {
            continue;
        };
        if let Some(&(_, first)) = seen.iter().find(|(k, _)| *k == key) {
            return Err(bad(
                line,
                key,
                format!("given again (first on line {first})"),
            ));
        }
        seen.push((key, line));
        if key == FORMAT_KEY {
            if value != SCAN_FORMAT {
                return Err(bad(
                    line,
                    key,
                    format!("'{value}' is not {SCAN_FORMAT}, the format this version reads"),
                ));
            }
            continue;
        }
        set(&mut metadata, key, value).map_err(|reason| bad(line, key, reason))?;
    }
    for (key, value) in overrides {
        set(&mut metadata, key, value).map_err(|reason| bad(0, key, reason))?;
    }
    Ok(metadata)
}

fn number(value: &str) -> Result<f64, String> {
    value
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("'{value}' is not a number"))
}

/// `n` comma-separated numbers.
fn numbers(value: &str, n: usize, shape: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = value.split(',').collect();
    if parts.len() != n {
        return Err(format!("'{value}' is not {shape}"));
    }
    parts
        .into_iter()
        .map(|p| number(p).map_err(|_| format!("'{value}' is not {shape} in numbers")))
        .collect()
}

/// [`ScanMetadata::set`].
pub(super) fn set(m: &mut ScanMetadata, key: &str, value: &str) -> Result<(), String> {
    if !is_key(key) {
        return Err("a key is letters, digits, '_', '-' and '.'".into());
    }
    let value = value.trim();
    match key {
        "date" => m.date = Some(value.to_string()),
        "sensor" => m.sensor = Some(value.to_string()),
        "flow" => m.flow = Some(value.to_string()),
        "averaging_s" => {
            let v = number(value)?;
            if v <= 0.0 {
                return Err(format!("{v} s: must be positive"));
            }
            m.averaging_s = Some(v);
        }
        "samples_per_point" => {
            let n: u32 = value
                .parse()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| format!("'{value}' is not a positive whole number"))?;
            m.samples_per_point = Some(n);
        }
        "wind_speed_m_s" => {
            let v = number(value)?;
            if v < 0.0 {
                return Err(format!("{v} m/s: must not be negative"));
            }
            m.wind_speed_m_s = Some(v);
        }
        "source" => {
            let v = numbers(value, 3, "x, y, z")?;
            m.source = Some(ScanSource {
                x_m: v[0],
                y_m: v[1],
                z_m: v[2],
            });
        }
        "arena" => {
            let v = numbers(value, 2, "length, width")?;
            if v[0] <= 0.0 || v[1] <= 0.0 {
                return Err(format!("{} m x {} m: both must be positive", v[0], v[1]));
            }
            m.arena = Some((v[0], v[1]));
        }
        "obstacles" => {
            m.obstacles = serde_json::from_str(value)
                .map_err(|e| format!("not a JSON list of obstacles: {e}"))?;
        }
        FORMAT_KEY => return Err(format!("the format is {SCAN_FORMAT}, not set by hand")),
        _ if FURTHER_METADATA_KEYS.contains(&key) => {
            m.other.insert(key.to_string(), value.to_string());
        }
        _ => {
            return Err(format!(
                "not a metadata key (the keys: {}, {})",
                NAMED_KEYS.join(", "),
                FURTHER_METADATA_KEYS.join(", ")
            ))
        }
    }
    Ok(())
}

/// The metadata lines of a file, the format line first; values exactly as
/// [`set`] reads them back.
pub(super) fn lines(m: &ScanMetadata) -> String {
    let mut out = format!("# {FORMAT_KEY}: {SCAN_FORMAT}\n");
    let mut line = |key: &str, value: &str| {
        let _ = writeln!(out, "# {key}: {}", one_line(value));
    };
    if let Some(v) = &m.date {
        line("date", v);
    }
    if let Some(v) = &m.sensor {
        line("sensor", v);
    }
    if let Some(v) = m.averaging_s {
        line("averaging_s", &v.to_string());
    }
    if let Some(v) = m.samples_per_point {
        line("samples_per_point", &v.to_string());
    }
    if let Some(s) = m.source {
        line("source", &format!("{}, {}, {}", s.x_m, s.y_m, s.z_m));
    }
    if let Some(v) = &m.flow {
        line("flow", v);
    }
    if let Some(v) = m.wind_speed_m_s {
        line("wind_speed_m_s", &v.to_string());
    }
    if let Some((l, w)) = m.arena {
        line("arena", &format!("{l}, {w}"));
    }
    if !m.obstacles.is_empty() {
        line(
            "obstacles",
            &serde_json::to_string(&m.obstacles).expect("obstacles are JSON"),
        );
    }
    for (k, v) in &m.other {
        line(k, v);
    }
    out
}

/// A value on one line: line breaks become spaces ([`ScanMetadata::check_writable`]
/// refuses them before a file is written).
fn one_line(value: &str) -> String {
    value.replace(['\r', '\n'], " ")
}

impl ScanMetadata {
    /// Whether every value reads back as written: text on one line without
    /// surrounding spaces, keys of `other` that are words and none of the
    /// named keys.
    pub(super) fn check_writable(&self, path: &Path) -> Result<(), ScanError> {
        let bad = |key: &str, reason: &str| ScanError::Metadata {
            path: path.to_path_buf(),
            line: 0,
            key: key.to_string(),
            reason: reason.to_string(),
        };
        let texts = [
            ("date", self.date.as_deref()),
            ("sensor", self.sensor.as_deref()),
            ("flow", self.flow.as_deref()),
        ];
        let named = texts.into_iter().filter_map(|(k, v)| Some((k, v?)));
        for (key, value) in named.chain(self.other.iter().map(|(k, v)| (k.as_str(), v.as_str()))) {
            if value.contains(['\r', '\n']) || value.trim() != value {
                return Err(bad(
                    key,
                    "a value is one line without leading or trailing spaces",
                ));
            }
        }
        for key in self.other.keys() {
            if !FURTHER_METADATA_KEYS.contains(&key.as_str()) {
                return Err(bad(
                    key,
                    "not a documented key of `other` (datasets::FURTHER_METADATA_KEYS): it would \
                     read back as a comment",
                ));
            }
        }
        Ok(())
    }
}
