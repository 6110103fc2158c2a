//! Lines over a common x axis.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{Csv, Field};
use crate::figure::sealed::Draw;
use crate::style::{draw_legend, finite_range, legend_line, plain_chart, series_color};
use crate::DrawError;

/// One named line of (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    /// The legend's text.
    pub name: String,
    /// The points in drawing order; non-finite ones (and on a log axis
    /// those not above 0) are left out.
    pub points: Vec<(f64, f64)>,
}

/// Lines over a common x axis, optionally with a labelled horizontal line
/// (a threshold) and a logarithmic y axis.
#[derive(Debug, Clone)]
pub struct LineChart {
    /// The caption.
    pub title: String,
    /// The x axis' description.
    pub x_label: String,
    /// The y axis' description.
    pub y_label: String,
    /// The lines, coloured in turn.
    pub series: Vec<Series>,
    /// A black horizontal line across the chart, with its legend text.
    pub horizontal_line: Option<(String, f64)>,
    /// A logarithmic y axis.
    pub log_y: bool,
}

impl LineChart {
    fn keep(&self, v: f64) -> bool {
        v.is_finite() && (!self.log_y || v > 0.0)
    }

    fn ranges(&self) -> Result<((f64, f64), (f64, f64)), &'static str> {
        let xs = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .chain(self.horizontal_line.iter().map(|h| h.1))
            .filter(|&v| self.keep(v));
        let x = finite_range(xs).ok_or("no finite x")?;
        let y = finite_range(ys).ok_or(if self.log_y {
            "no positive y for a log axis"
        } else {
            "no finite y"
        })?;
        Ok((x, y))
    }
}

impl Draw for LineChart {
    fn check(&self) -> Result<(), &'static str> {
        self.ranges().map(|_| ())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let ((x0, x1), (y0, y1)) = self.ranges()?;
        let labels = (self.x_label.as_str(), self.y_label.as_str());
        // The two axes are two coordinate types: the same drawing for each.
        macro_rules! draw_with {
            ($y_axis:expr) => {{
                let mut chart = plain_chart(root, &self.title, labels, x0..x1, $y_axis)?;
                for (k, s) in self.series.iter().enumerate() {
                    let color = series_color(k);
                    chart
                        .draw_series(LineSeries::new(
                            s.points
                                .iter()
                                .copied()
                                .filter(|p| p.0.is_finite() && self.keep(p.1)),
                            color.stroke_width(3),
                        ))?
                        .label(&s.name)
                        .legend(legend_line(color, 3));
                }
                if let Some((name, y)) = &self.horizontal_line {
                    chart
                        .draw_series(LineSeries::new([(x0, *y), (x1, *y)], BLACK.stroke_width(2)))?
                        .label(name)
                        .legend(legend_line(BLACK, 2));
                }
                draw_legend(&mut chart, SeriesLabelPosition::MiddleRight)
            }};
        }
        if self.log_y {
            draw_with!((y0..y1 * 1.5).log_scale())
        } else {
            let pad = (y1 - y0) * 0.05;
            draw_with!((y0 - pad)..(y1 + pad))
        }
    }

    fn data_csv(&self) -> String {
        let mut csv = Csv::new(&["series", "x", "y"]);
        for s in &self.series {
            for &(x, y) in &s.points {
                if x.is_finite() && self.keep(y) {
                    csv.row([Field::Text(&s.name), Field::Number(x), Field::Number(y)]);
                }
            }
        }
        if let (Some((name, y)), Ok(((x0, x1), _))) = (&self.horizontal_line, self.ranges()) {
            for x in [x0, x1] {
                csv.row([Field::Text(name), Field::Number(x), Field::Number(*y)]);
            }
        }
        csv.finish()
    }
}
