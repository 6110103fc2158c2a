//! A private stand-in for `datasets::scan` (the scan helper's fixed API)
//! until that branch is merged; deleted then.
#![allow(missing_docs, dead_code)]

use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScanQuantity {
    WindSpeed,
    WindDirection,
    Odor,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ScanPoint {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub quantity: ScanQuantity,
    pub value: f64,
    pub sd: Option<f64>,
    pub n: Option<u32>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanSource {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScanMetadata {
    pub date: Option<String>,
    pub sensor: Option<String>,
    pub averaging_s: Option<f64>,
    pub samples_per_point: Option<u32>,
    pub source: Option<ScanSource>,
    pub flow: Option<String>,
    pub wind_speed_m_s: Option<f64>,
    pub arena: Option<(f64, f64)>,
    pub obstacles: Vec<datasets::Obstacle>,
    pub other: BTreeMap<String, String>,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scan {
    pub metadata: ScanMetadata,
    pub points: Vec<ScanPoint>,
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct ScanError(String);

impl ScanQuantity {
    fn word(self) -> &'static str {
        match self {
            ScanQuantity::WindSpeed => "wind_speed_m_s",
            ScanQuantity::WindDirection => "wind_direction_rad",
            ScanQuantity::Odor => "odor",
        }
    }
}

impl Scan {
    pub fn read(path: &Path) -> Result<Scan, ScanError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScanError(e.to_string()))?;
        Self::parse(&text, path)
    }
    pub fn parse(text: &str, _origin: &Path) -> Result<Scan, ScanError> {
        let mut scan = Scan::default();
        for line in text.lines() {
            if let Some(rest) = line.strip_prefix("# ") {
                if let Some((k, v)) = rest.split_once(": ") {
                    match k {
                        "source" => {
                            let v: Vec<f64> = v.split(',').map(|s| s.parse().unwrap()).collect();
                            scan.metadata.source = Some(ScanSource { x_m: v[0], y_m: v[1], z_m: v[2] });
                        }
                        "wind_speed_m_s" => scan.metadata.wind_speed_m_s = v.parse().ok(),
                        "arena" => {
                            let v: Vec<f64> = v.split(',').map(|s| s.parse().unwrap()).collect();
                            scan.metadata.arena = Some((v[0], v[1]));
                        }
                        "averaging_s" => scan.metadata.averaging_s = v.parse().ok(),
                        _ => {}
                    }
                }
                continue;
            }
            if line.starts_with("x,") || line.is_empty() {
                continue;
            }
            let f: Vec<&str> = line.split(',').collect();
            let quantity = match f[3] {
                "wind_speed_m_s" => ScanQuantity::WindSpeed,
                "wind_direction_rad" => ScanQuantity::WindDirection,
                _ => ScanQuantity::Odor,
            };
            scan.points.push(ScanPoint {
                x_m: f[0].parse().unwrap(),
                y_m: f[1].parse().unwrap(),
                z_m: f[2].parse().unwrap(),
                quantity,
                value: f[4].parse().unwrap(),
                sd: f.get(5).and_then(|s| s.parse().ok()),
                n: f.get(6).and_then(|s| s.parse().ok()),
            });
        }
        Ok(scan)
    }
    pub fn write(&self, path: &Path) -> Result<(), ScanError> {
        std::fs::write(path, self.to_csv()).map_err(|e| ScanError(e.to_string()))
    }
    pub fn to_csv(&self) -> String {
        let mut s = String::new();
        let m = &self.metadata;
        if let Some(src) = m.source {
            s += &format!("# source: {},{},{}\n", src.x_m, src.y_m, src.z_m);
        }
        if let Some(w) = m.wind_speed_m_s {
            s += &format!("# wind_speed_m_s: {w}\n");
        }
        if let Some((l, w)) = m.arena {
            s += &format!("# arena: {l},{w}\n");
        }
        if let Some(a) = m.averaging_s {
            s += &format!("# averaging_s: {a}\n");
        }
        s += "x,y,z,quantity,value,sd,n\n";
        for p in &self.points {
            s += &format!(
                "{},{},{},{},{},{},{}\n",
                p.x_m,
                p.y_m,
                p.z_m,
                p.quantity.word(),
                p.value,
                p.sd.map(|v| v.to_string()).unwrap_or_default(),
                p.n.map(|v| v.to_string()).unwrap_or_default()
            );
        }
        s
    }
    pub fn points_of(&self, q: ScanQuantity) -> impl Iterator<Item = &ScanPoint> {
        self.points.iter().filter(move |p| p.quantity == q)
    }
}
