//! A parameter sweep on a numeric x axis: the mean distance overhead with
//! its interval above, the success rate below, the two panels sharing the
//! x axis (the thesis's Figures 3.7-3.9 and 3.22-3.24).

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{csv_number, csv_row};
use crate::figure::sealed::Draw;
use crate::style::{axis_number, draw_legend, legend_line, series_color};
use crate::DrawError;

/// A parameter sweep: one or more series of configurations over the swept
/// parameter's value, d_o (mean and interval) in the upper panel and the
/// success rate (with its interval) in the lower one.
///
/// A point whose [`SweepPoint::distance_overhead`] is `None` has its
/// success rate drawn but no d_o: a grey cross on the upper panel's floor
/// marks where it was left out, with [`SweepChart::left_out`] in the
/// legend.
#[derive(Debug, Clone, Default)]
pub struct SweepChart {
    /// The caption.
    pub title: String,
    /// The x axis' description: the swept parameter and its unit.
    pub x_label: String,
    /// The series, each one setting of the other fields (one colour each).
    pub series: Vec<SweepSeries>,
    /// The legend's words for a point whose d_o is left out (the rule,
    /// e.g. "d_o left out: fewer than 3 successful runs").
    pub left_out: String,
}

/// One series of a sweep: the configurations that differ only in the
/// swept parameter.
#[derive(Debug, Clone, Default)]
pub struct SweepSeries {
    /// The legend's name of the series.
    pub name: String,
    /// Its configurations, one point each (drawn in x order).
    pub points: Vec<SweepPoint>,
    /// The mean d_o over the series' drawn configurations with its
    /// interval: a horizontal line across the series' x range on a band
    /// (the thesis's Figure 3.22 "mean for the group"); `None`: not drawn.
    pub group_mean: Option<MeanInterval>,
}

/// One configuration of a sweep: its result at the swept value.
#[derive(Debug, Clone, Default)]
pub struct SweepPoint {
    /// The swept parameter's value.
    pub x: f64,
    /// The configuration's runs, success rate and d_o.
    pub result: ConfigurationResult,
}

/// What a sweep or category figure draws of one configuration: its
/// success rate with its interval, and its d_o with its interval.
#[derive(Debug, Clone, Default)]
pub struct ConfigurationResult {
    /// The configuration's name.
    pub configuration: String,
    /// Its runs.
    pub runs: usize,
    /// Its successful runs.
    pub successes: usize,
    /// Successes over runs, 0 to 1.
    pub success_rate: f64,
    /// The success rate's interval (lower, upper), if any.
    pub success_interval: Option<(f64, f64)>,
    /// The mean d_o with its interval; `None`: left out (too few successes).
    pub distance_overhead: Option<MeanInterval>,
}

/// A mean with its interval; NaN bounds: no interval (no whisker).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanInterval {
    /// The mean.
    pub mean: f64,
    /// The interval's lower end.
    pub lower: f64,
    /// The interval's upper end.
    pub upper: f64,
}

impl SweepChart {
    /// The numbers the figure draws, as CSV: a header, then one `point`
    /// row per configuration and one `group_mean` row per drawn group mean
    /// (its `x` empty). Missing numbers are empty cells.
    pub fn data_csv(&self) -> String {
        let mut out = csv_row(&[
            "kind",
            "series",
            "configuration",
            "x",
            "runs",
            "successes",
            "success_rate",
            "success_lower",
            "success_upper",
            "distance_overhead_mean",
            "distance_overhead_lower",
            "distance_overhead_upper",
            "distance_overhead_drawn",
        ]);
        for s in &self.series {
            for p in &s.points {
                let d = p.result.distance_overhead;
                out += &csv_row(&[
                    "point".to_string(),
                    s.name.clone(),
                    p.result.configuration.clone(),
                    csv_number(Some(p.x)),
                    p.result.runs.to_string(),
                    p.result.successes.to_string(),
                    csv_number(Some(p.result.success_rate)),
                    csv_number(p.result.success_interval.map(|i| i.0)),
                    csv_number(p.result.success_interval.map(|i| i.1)),
                    csv_number(d.map(|d| d.mean)),
                    csv_number(d.map(|d| d.lower)),
                    csv_number(d.map(|d| d.upper)),
                    d.is_some().to_string(),
                ]);
            }
            if let Some(g) = s.group_mean {
                out += &csv_row(&[
                    "group_mean".to_string(),
                    s.name.clone(),
                    String::new(),
                    String::new(),
                    s.points
                        .iter()
                        .map(|p| p.result.runs)
                        .sum::<usize>()
                        .to_string(),
                    s.points
                        .iter()
                        .map(|p| p.result.successes)
                        .sum::<usize>()
                        .to_string(),
                    String::new(),
                    String::new(),
                    String::new(),
                    csv_number(Some(g.mean)),
                    csv_number(Some(g.lower)),
                    csv_number(Some(g.upper)),
                    "true".into(),
                ]);
            }
        }
        out
    }

    /// The x range of every finite point, widened by a margin so that the
    /// end points' whiskers stay inside.
    fn x_range(&self) -> Option<(f64, f64)> {
        let (lo, hi) = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.x))
            .filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            });
        if lo > hi {
            return None;
        }
        let pad = if hi > lo { 0.06 * (hi - lo) } else { 0.5 };
        Some((lo - pad, hi + pad))
    }

    /// The d_o axis ([`overhead_range`]) of every drawn point and group band.
    fn overhead_range(&self) -> (f64, f64) {
        overhead_range(self.series.iter().flat_map(|s| {
            s.points
                .iter()
                .filter_map(|p| p.result.distance_overhead)
                .chain(s.group_mean)
        }))
    }

    /// Each series' horizontal offset, x units: series at the same x are
    /// drawn side by side so that their whiskers do not hide each other.
    fn offsets(&self, span: f64) -> Vec<f64> {
        let k = self.series.len() as f64;
        (0..self.series.len())
            .map(|i| (i as f64 - (k - 1.0) / 2.0) * 0.012 * span)
            .collect()
    }
}

/// A d_o axis: from 1 (or below, if a value is) to a little above the
/// largest mean, interval end or group band, with room above its floor
/// for the marks of the configurations left out.
pub(crate) fn overhead_range(values: impl Iterator<Item = MeanInterval>) -> (f64, f64) {
    let (lo, hi) = values
        .flat_map(|d| [d.mean, d.lower, d.upper])
        .filter(|v| v.is_finite())
        .fold((1.0f64, 1.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let top = hi + 0.12 * (hi - lo).max(0.05);
    let bottom = if lo < 1.0 {
        lo - 0.05 * (top - lo)
    } else {
        1.0
    };
    // The left-out crosses sit just above the floor: room for them.
    (bottom - 0.04 * (top - bottom), top)
}

/// A vertical whisker from `lo` to `hi` at `x` with caps `cap` x units wide.
pub(crate) fn whisker(x: f64, (lo, hi): (f64, f64), cap: f64) -> Vec<(f64, f64)> {
    vec![
        (x - cap, lo),
        (x + cap, lo),
        (x, lo),
        (x, hi),
        (x - cap, hi),
        (x + cap, hi),
    ]
}

const NO_POINTS: &str = "no configurations with a finite x";

impl Draw for SweepChart {
    fn data_csv(&self) -> String {
        SweepChart::data_csv(self)
    }

    fn check(&self) -> Result<(), &'static str> {
        self.x_range().map(|_| ()).ok_or(NO_POINTS)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (x0, x1) = self.x_range().ok_or(NO_POINTS)?;
        let span = x1 - x0;
        let offsets = self.offsets(span);
        let cap = 0.006 * span;
        root.fill(&WHITE)?;
        let area = root.titled(&self.title, ("sans-serif", 22))?;
        let (_, height) = area.dim_in_pixel();
        let (upper, lower) = area.split_vertically((height as f64 * 0.58) as u32);
        let y_labels = 80;

        // Upper panel: d_o.
        let (d0, d1) = self.overhead_range();
        let mut top = ChartBuilder::on(&upper)
            .margin(10)
            .x_label_area_size(28)
            .y_label_area_size(y_labels)
            .build_cartesian_2d(x0..x1, d0..d1)?;
        top.configure_mesh()
            .y_desc("distance overhead d_o (successful runs)")
            .x_label_formatter(&|v| axis_number(*v))
            .y_label_formatter(&|v| axis_number(*v))
            .draw()?;
        let mut any_left_out = false;
        for (k, s) in self.series.iter().enumerate() {
            let color = series_color(k);
            let dx = offsets[k];
            if let Some(g) = s.group_mean {
                let (a, b) = s
                    .points
                    .iter()
                    .map(|p| p.x)
                    .filter(|x| x.is_finite())
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                        (a.min(x), b.max(x))
                    });
                if a <= b {
                    let (a, b) = (a - 2.0 * cap, b + 2.0 * cap);
                    if g.lower.is_finite() && g.upper.is_finite() {
                        top.draw_series([Rectangle::new(
                            [(a, g.lower), (b, g.upper)],
                            color.mix(0.15).filled(),
                        )])?;
                    }
                    top.draw_series([PathElement::new(
                        vec![(a, g.mean), (b, g.mean)],
                        color.stroke_width(1),
                    )])?;
                }
            }
            let mut drawn: Vec<(f64, MeanInterval)> = s
                .points
                .iter()
                .filter(|p| p.x.is_finite())
                .filter_map(|p| p.result.distance_overhead.map(|d| (p.x + dx, d)))
                .filter(|(_, d)| d.mean.is_finite())
                .collect();
            drawn.sort_by(|a, b| a.0.total_cmp(&b.0));
            top.draw_series(LineSeries::new(
                drawn.iter().map(|(x, d)| (*x, d.mean)),
                color.stroke_width(1),
            ))?
            .label(s.name.clone())
            .legend(legend_line(color, 2));
            for (x, d) in &drawn {
                if d.lower.is_finite() && d.upper.is_finite() {
                    top.draw_series([PathElement::new(
                        whisker(*x, (d.lower, d.upper), cap),
                        color.stroke_width(2),
                    )])?;
                }
            }
            top.draw_series(
                drawn
                    .iter()
                    .map(|(x, d)| Circle::new((*x, d.mean), 4, color.filled())),
            )?;
            let left_out: Vec<f64> = s
                .points
                .iter()
                .filter(|p| p.x.is_finite() && p.result.distance_overhead.is_none())
                .map(|p| p.x + dx)
                .collect();
            if !left_out.is_empty() {
                any_left_out = true;
                let floor = d0 + 0.03 * (d1 - d0);
                top.draw_series(
                    left_out.iter().map(|x| {
                        Cross::new((*x, floor), 5, RGBColor(110, 110, 110).stroke_width(2))
                    }),
                )?;
            }
        }
        if any_left_out && !self.left_out.is_empty() {
            top.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
                .label(self.left_out.clone())
                .legend(|(x, y)| {
                    Cross::new((x + 10, y), 5, RGBColor(110, 110, 110).stroke_width(2))
                });
        }
        draw_legend(&mut top, SeriesLabelPosition::UpperLeft)?;

        // Lower panel: the success rate, on the same x.
        let mut bottom = ChartBuilder::on(&lower)
            .margin(10)
            .x_label_area_size(48)
            .y_label_area_size(y_labels)
            .build_cartesian_2d(x0..x1, 0.0..1.05)?;
        bottom
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc("success rate")
            .x_label_formatter(&|v| axis_number(*v))
            .y_label_formatter(&|v| axis_number(*v))
            .draw()?;
        for (k, s) in self.series.iter().enumerate() {
            let color = series_color(k);
            let dx = offsets[k];
            let mut points: Vec<&SweepPoint> =
                s.points.iter().filter(|p| p.x.is_finite()).collect();
            points.sort_by(|a, b| a.x.total_cmp(&b.x));
            bottom.draw_series(LineSeries::new(
                points.iter().map(|p| (p.x + dx, p.result.success_rate)),
                color.stroke_width(1),
            ))?;
            for p in &points {
                if let Some((lo, hi)) = p.result.success_interval {
                    bottom.draw_series([PathElement::new(
                        whisker(p.x + dx, (lo, hi), cap),
                        color.stroke_width(2),
                    )])?;
                }
            }
            // Squares (the upper panel's d_o are dots): a reader of a
            // grey print tells the two panels' marks apart.
            bottom.draw_series(points.iter().map(|p| {
                EmptyElement::at((p.x + dx, p.result.success_rate))
                    + Rectangle::new([(-4, -4), (4, 4)], color.filled())
            }))?;
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        (960, 680)
    }
}
