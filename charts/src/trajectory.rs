//! Robot paths over the arena.

use plotters::prelude::*;

use crate::data::{Csv, Field};
use crate::floor::{FloorChart, FloorFrame, OnFloor};
use crate::DrawError;

/// Robot paths over the arena, each point shaded by a value in [0, 1]
/// (odor concentration), with the source disc.
#[derive(Debug, Clone)]
pub struct TrajectoryChart {
    /// The caption.
    pub title: String,
    /// The whole arena, length (x) and width (y), metres: drawn in equal
    /// aspect with its walls.
    pub arena: (f64, f64),
    /// The source disc: centre x, y and radius, metres.
    pub source: (f64, f64, f64),
    /// The paths, points (x, y, shade); a shade outside [0, 1] is clamped,
    /// a non-finite one drawn as 0.
    pub paths: Vec<Vec<(f64, f64, f64)>>,
    /// The direction the wind blew towards in each path's run, radians
    /// counter-clockwise from +x, as recorded: drawn as arrows and said on
    /// the x axis (different directions are said to differ).
    pub wind_rad: Vec<f64>,
}

impl OnFloor for TrajectoryChart {
    fn frame(&self) -> FloorFrame<'_> {
        FloorFrame {
            title: &self.title,
            floor: self.arena,
            x_label: "x [m]",
            wind_rad: &self.wind_rad,
        }
    }

    fn is_empty(&self) -> bool {
        self.paths.iter().all(|p| p.is_empty())
    }

    fn draw_on<'c, DB: DrawingBackend + 'c>(
        &self,
        chart: &mut FloorChart<'c, DB>,
    ) -> Result<(), DrawError> {
        for path in &self.paths {
            chart.draw_series(path.iter().map(|&(x, y, s)| {
                let s = if s.is_finite() {
                    s.clamp(0.0, 1.0)
                } else {
                    0.0
                };
                // Grey (no odor) to red (most).
                let color = RGBColor(
                    (120.0 + 135.0 * s) as u8,
                    (120.0 * (1.0 - s)) as u8,
                    (120.0 * (1.0 - s)) as u8,
                );
                Circle::new((x, y), 1, color.filled())
            }))?;
        }
        let (sx, sy, r) = self.source;
        chart.draw_series([PathElement::new(
            (0..=72)
                .map(|k| {
                    let a = k as f64 / 72.0 * std::f64::consts::TAU;
                    (sx + r * a.cos(), sy + r * a.sin())
                })
                .collect::<Vec<_>>(),
            BLACK.stroke_width(2),
        )])?;
        Ok(())
    }

    fn data_csv(&self) -> String {
        let mut csv = Csv::new(&["path", "x_m", "y_m", "shade"]);
        for (k, path) in self.paths.iter().enumerate() {
            for &(x, y, s) in path {
                csv.row([
                    Field::Whole(k),
                    Field::Number(x),
                    Field::Number(y),
                    Field::Number(s),
                ]);
            }
        }
        csv.finish()
    }
}
