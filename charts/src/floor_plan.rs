//! A floor plan: paths, labelled outlines and marks over a floor.

use plotters::prelude::*;

use crate::data::{Csv, Field};
use crate::floor::{FloorChart, FloorFrame, OnFloor};
use crate::style::{draw_legend, legend_line, series_color};
use crate::DrawError;

/// A floor plan in equal aspect: paths (for example a rose pattern's
/// circles), labelled outlines (cameras' fields of view) and marks
/// (reference points).
#[derive(Debug, Clone)]
pub struct FloorPlan {
    /// The caption.
    pub title: String,
    /// Floor width (x) and depth (y), metres.
    pub floor: (f64, f64),
    /// Grey polylines.
    pub paths: Vec<Vec<(f64, f64)>>,
    /// Closed outlines, coloured in turn, with their legend text.
    pub outlines: Vec<(String, Vec<(f64, f64)>)>,
    /// Points drawn as black crosses.
    pub marks: Vec<(f64, f64)>,
    /// The directions the wind blew towards, radians counter-clockwise
    /// from +x, as recorded (empty: no wind drawn).
    pub wind_rad: Vec<f64>,
}

impl OnFloor for FloorPlan {
    fn frame(&self) -> FloorFrame<'_> {
        FloorFrame {
            title: &self.title,
            floor: self.floor,
            x_label: "x [m]",
            wind_rad: &self.wind_rad,
            below_px: 0,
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
            chart.draw_series([PathElement::new(
                path.clone(),
                RGBColor(120, 120, 120).stroke_width(1),
            )])?;
        }
        for (i, (label, outline)) in self.outlines.iter().enumerate() {
            let color = series_color(i);
            let mut closed = outline.clone();
            if let Some(first) = outline.first() {
                closed.push(*first);
            }
            chart
                .draw_series([PathElement::new(closed, color.stroke_width(2))])?
                .label(label.clone())
                .legend(legend_line(color, 2));
        }
        chart.draw_series(
            self.marks
                .iter()
                .map(|&p| Cross::new(p, 8, BLACK.stroke_width(3))),
        )?;
        if !self.outlines.is_empty() {
            draw_legend(chart, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    }

    fn data_csv(&self) -> String {
        let mut csv = Csv::new(&["kind", "index", "label", "x_m", "y_m"]);
        let mut rows = |kind: &str, k: usize, label: &str, points: &[(f64, f64)]| {
            for &(x, y) in points {
                csv.row([
                    Field::Text(kind),
                    Field::Whole(k),
                    Field::Text(label),
                    Field::Number(x),
                    Field::Number(y),
                ]);
            }
        };
        for (k, path) in self.paths.iter().enumerate() {
            rows("path", k, "", path);
        }
        for (k, (label, outline)) in self.outlines.iter().enumerate() {
            rows("outline", k, label, outline);
        }
        rows("mark", 0, "", &self.marks);
        csv.finish()
    }
}
