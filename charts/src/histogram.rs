//! Histograms: the binning, and overlaid densities drawn as steps.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{Csv, Field};
use crate::figure::sealed::Draw;
use crate::style::{draw_legend, finite_range, legend_line, plain_chart, series_color};
use crate::DrawError;

/// Equal-width histogram of the finite `values` over [lo, hi] (the last
/// bin includes hi; values outside are clamped into the end bins).
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// The first bin's lower edge.
    pub lo: f64,
    /// Every bin's width.
    pub width: f64,
    /// The values in each bin.
    pub counts: Vec<usize>,
}

impl Histogram {
    /// Counts `values` into `bins` bins (at least one) over [lo, hi].
    pub fn new(values: &[f64], lo: f64, hi: f64, bins: usize) -> Histogram {
        let bins = bins.max(1);
        let width = ((hi - lo) / bins as f64).max(f64::MIN_POSITIVE);
        let mut counts = vec![0usize; bins];
        for v in values.iter().filter(|v| v.is_finite()) {
            let k = ((v - lo) / width).max(0.0) as usize;
            counts[k.min(bins - 1)] += 1;
        }
        Histogram { lo, width, counts }
    }

    /// (lower edge, upper edge, count) of each bin.
    pub fn bins(&self) -> impl Iterator<Item = (f64, f64, usize)> + '_ {
        self.counts.iter().enumerate().map(|(k, &c)| {
            let a = self.lo + k as f64 * self.width;
            (a, a + self.width, c)
        })
    }
}

/// Densities as histograms, overlaid: each series a stepped outline over
/// a light fill.
#[derive(Debug, Clone)]
pub struct HistogramChart {
    /// The caption.
    pub title: String,
    /// The x axis' description.
    pub x_label: String,
    /// The y axis' description.
    pub y_label: String,
    /// Each series' legend text and bins (lower, upper, density).
    pub series: Vec<(String, Vec<(f64, f64, f64)>)>,
    /// The x axis starts here unless a bin is lower (1 for distance
    /// overheads).
    pub x_floor: Option<f64>,
}

impl Draw for HistogramChart {
    fn check(&self) -> Result<(), &'static str> {
        if self.series.iter().all(|s| s.1.is_empty()) {
            return Err("no bins");
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let bins = || self.series.iter().flat_map(|s| s.1.iter());
        let (lo, hi) = finite_range(bins().flat_map(|b| [b.0, b.1])).ok_or("no finite bins")?;
        let top = bins()
            .map(|b| b.2)
            .filter(|d| d.is_finite())
            .fold(0.0f64, f64::max);
        let left = match self.x_floor {
            Some(floor) if floor <= lo => floor,
            _ => lo,
        };
        let labels = (self.x_label.as_str(), self.y_label.as_str());
        let mut chart = plain_chart(
            root,
            &self.title,
            labels,
            left..hi.max(left + 1e-9),
            0.0..(top * 1.08).max(1e-9),
        )?;
        for (k, (name, bins)) in self.series.iter().enumerate() {
            let color = series_color(k);
            chart
                .draw_series(bins.iter().map(|&(a, b, d)| {
                    Rectangle::new([(a, 0.0), (b, d)], color.mix(0.18).filled())
                }))?;
            // The outline as steps: up, across and down each bin.
            let mut outline = Vec::with_capacity(3 * bins.len() + 1);
            for &(a, b, d) in bins {
                outline.extend([(a, 0.0), (a, d), (b, d), (b, 0.0)]);
            }
            chart
                .draw_series([PathElement::new(outline, color.stroke_width(3))])?
                .label(name)
                .legend(legend_line(color, 3));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
    }

    fn data_csv(&self) -> String {
        let mut csv = Csv::new(&["series", "lower", "upper", "density"]);
        for (name, bins) in &self.series {
            for &(a, b, d) in bins {
                csv.row([
                    Field::Text(name),
                    Field::Number(a),
                    Field::Number(b),
                    Field::Number(d),
                ]);
            }
        }
        csv.finish()
    }
}
