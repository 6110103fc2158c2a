//! Image/world point pairs and the files they come in: plain text
//! (`x_image y_image x_world y_world`, whitespace or commas, optional
//! header, `#` comments) and SwisTrack's point-list XML.

use std::path::{Path, PathBuf};

/// One correspondence: pixels and metres on the marker plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointPair {
    pub image: (f64, f64),
    pub world: (f64, f64),
}

#[derive(Debug, thiserror::Error)]
pub enum PointsError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}:{line}: {reason}")]
    Line {
        path: PathBuf,
        line: usize,
        reason: String,
    },
    #[error("{path}: not SwisTrack point-list XML: {reason}")]
    Xml { path: PathBuf, reason: String },
    #[error("{path}: no point pairs")]
    Empty { path: PathBuf },
}

/// The spread of planar points along their principal axes: the
/// eigenvalues (largest first) of the scatter matrix about their mean, in
/// square metres. The smaller one is zero for points on a line.
pub fn principal_spread(points: impl Iterator<Item = (f64, f64)> + Clone) -> (f64, f64) {
    let n = points.clone().count().max(1) as f64;
    let (mx, my) = points
        .clone()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (x, y) in points {
        let (dx, dy) = (x - mx, y - my);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    let tr = sxx + syy;
    let disc = (tr * tr / 4.0 - (sxx * syy - sxy * sxy)).max(0.0).sqrt();
    (tr / 2.0 + disc, tr / 2.0 - disc)
}

/// The text points format `read_points` reads: `comment` as `#` lines, the
/// header `x_image y_image x_world y_world`, one pair per line with every
/// digit Rust needs to read the same number back.
pub fn points_text(comment: &str, points: &[PointPair]) -> String {
    use std::fmt::Write as _;
    let mut text = String::new();
    for line in comment.lines() {
        let _ = writeln!(text, "# {line}");
    }
    text += "x_image y_image x_world y_world\n";
    for p in points {
        let _ = writeln!(
            text,
            "{} {} {} {}",
            p.image.0, p.image.1, p.world.0, p.world.1
        );
    }
    text
}

/// Writes a points file in the text format ([`points_text`]).
pub fn write_points(path: &Path, comment: &str, points: &[PointPair]) -> Result<(), PointsError> {
    std::fs::write(path, points_text(comment, points)).map_err(|source| PointsError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a points file, text or XML (by content: XML starts with `<`).
pub fn read_points(path: &Path) -> Result<Vec<PointPair>, PointsError> {
    let text = std::fs::read_to_string(path).map_err(|source| PointsError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if text.trim_start().starts_with('<') {
        parse_point_list_xml(&text, path)
    } else {
        parse_points_text(&text, path)
    }
}

/// Parses `x_image y_image x_world y_world` lines.
pub fn parse_points_text(text: &str, path: &Path) -> Result<Vec<PointPair>, PointsError> {
    let mut out = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let bad = |reason: String| PointsError::Line {
            path: path.to_path_buf(),
            line: n + 1,
            reason,
        };
        let numbers: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
        let numbers = match numbers {
            Ok(v) => v,
            // A header: only before any data, and only words.
            Err(_) if out.is_empty() && fields.iter().all(|f| f.parse::<f64>().is_err()) => {
                continue
            }
            Err(_) => {
                let (i, f) = fields
                    .iter()
                    .enumerate()
                    .find(|(_, f)| f.parse::<f64>().is_err())
                    .expect("one field failed");
                return Err(bad(format!(
                    "field {} ({}) '{f}' is not a number",
                    i + 1,
                    COLUMN_NAMES.get(i).unwrap_or(&"extra")
                )));
            }
        };
        if numbers.len() != 4 {
            return Err(bad(format!(
                "expected 4 numbers (x_image y_image x_world y_world), found {}",
                numbers.len()
            )));
        }
        if let Some(i) = numbers.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!("{} is not finite", COLUMN_NAMES[i])));
        }
        out.push(PointPair {
            image: (numbers[0], numbers[1]),
            world: (numbers[2], numbers[3]),
        });
    }
    if out.is_empty() {
        return Err(PointsError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(out)
}

const COLUMN_NAMES: [&str; 4] = ["x_image", "y_image", "x_world", "y_world"];

/// Parses `<pointlist><points><point><xworld/><yworld/><ximage/><yimage/></point>...`.
pub fn parse_point_list_xml(text: &str, path: &Path) -> Result<Vec<PointPair>, PointsError> {
    let bad = |reason: String| PointsError::Xml {
        path: path.to_path_buf(),
        reason,
    };
    let doc = roxmltree::Document::parse(text).map_err(|e| bad(e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "pointlist" {
        return Err(bad(format!(
            "the root element is <{}>, not <pointlist>",
            root.tag_name().name()
        )));
    }
    let mut out = Vec::new();
    for (k, point) in root
        .descendants()
        .filter(|n| n.is_element() && n.tag_name().name() == "point")
        .enumerate()
    {
        let line = doc.text_pos_at(point.range().start).row;
        let value = |name: &str| -> Result<f64, PointsError> {
            let node = point
                .children()
                .find(|c| c.is_element() && c.tag_name().name() == name)
                .ok_or_else(|| bad(format!("point {} (line {line}) has no <{name}>", k + 1)))?;
            let text = node.text().unwrap_or("").trim();
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(format!(
                        "point {} (line {line}): <{name}> '{text}' is not a number",
                        k + 1
                    ))
                })
        };
        out.push(PointPair {
            image: (value("ximage")?, value("yimage")?),
            world: (value("xworld")?, value("yworld")?),
        });
    }
    if out.is_empty() {
        return Err(PointsError::Empty {
            path: path.to_path_buf(),
        });
    }
    Ok(out)
}
