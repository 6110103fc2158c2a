//! Points and segments in a plane.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{Csv, Field};
use crate::figure::sealed::Draw;
use crate::style::{finite_range, plain_chart, PALETTE};
use crate::DrawError;

/// Points and line segments in a plane (for example residual vectors over
/// an image, or errors against a distance).
#[derive(Debug, Clone)]
pub struct ScatterChart {
    /// The caption.
    pub title: String,
    /// The x axis' description.
    pub x_label: String,
    /// The y axis' description.
    pub y_label: String,
    /// The points, drawn as dots; non-finite ones are left out.
    pub points: Vec<(f64, f64)>,
    /// Segments drawn from their first to their second point.
    pub segments: Vec<((f64, f64), (f64, f64))>,
    /// Fixed x axis range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y axis range; `None` fits the data. An image uses (height, 0)
    /// so that v grows downwards.
    pub y_range: Option<(f64, f64)>,
}

impl ScatterChart {
    fn ranges(&self) -> Option<((f64, f64), (f64, f64))> {
        let all = || {
            self.points
                .iter()
                .copied()
                .chain(self.segments.iter().flat_map(|(a, b)| [*a, *b]))
        };
        let x = self.x_range.or_else(|| finite_range(all().map(|p| p.0)))?;
        let y = self.y_range.or_else(|| finite_range(all().map(|p| p.1)))?;
        Some((x, y))
    }
}

const NO_POINTS: &str = "no finite points";

impl Draw for ScatterChart {
    fn check(&self) -> Result<(), &'static str> {
        self.ranges().map(|_| ()).ok_or(NO_POINTS)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let ((x0, x1), (y0, y1)) = self.ranges().ok_or(NO_POINTS)?;
        let labels = (self.x_label.as_str(), self.y_label.as_str());
        let mut chart = plain_chart(root, &self.title, labels, x0..x1, y0..y1)?;
        // Points first: the segments (a fitted curve, residual vectors) are
        // what a dense cloud must not hide.
        chart.draw_series(
            self.points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|p| Circle::new(*p, 3, PALETTE[0].filled())),
        )?;
        chart.draw_series(
            self.segments
                .iter()
                .map(|(a, b)| PathElement::new(vec![*a, *b], PALETTE[1].stroke_width(2))),
        )?;
        Ok(())
    }

    fn data_csv(&self) -> String {
        let mut csv = Csv::new(&["kind", "x", "y", "x_end", "y_end"]);
        for &(x, y) in self
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
        {
            csv.row([
                Field::Text("point"),
                Field::Number(x),
                Field::Number(y),
                Field::Empty,
                Field::Empty,
            ]);
        }
        for &((x, y), (x_end, y_end)) in &self.segments {
            csv.row([
                Field::Text("segment"),
                Field::Number(x),
                Field::Number(y),
                Field::Number(x_end),
                Field::Number(y_end),
            ]);
        }
        csv.finish()
    }
}
