//! A theoretical distribution per group in grey with the measured runs over
//! it: the thesis's Figures 3.13, 3.15 and 3.16.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::box_plot::BoxSummary;
use crate::data::{Csv, Field};
use crate::figure::sealed::Draw;
use crate::style::{draw_legend, finite_range, legend_line, series_color};
use crate::DrawError;

/// Groups side by side (one per configuration), each with a theory's
/// distribution of a value shaded in grey (darker where likelier), the
/// theory's mean (a solid black line through the groups), the value of
/// an ideal case (dashed black), and the measured runs as dots with their
/// box.
#[derive(Debug, Clone)]
pub struct DistributionChart {
    /// The caption.
    pub title: String,
    /// The y axis' description.
    pub y_label: String,
    /// The groups, left to right.
    pub groups: Vec<DistributionGroup>,
    /// The legend's words for the ideal case's dashed line.
    pub ideal_label: String,
    /// The axis starts here unless a value is lower (1 for a distance overhead).
    pub y_floor: Option<f64>,
}

/// One group of a [`DistributionChart`].
#[derive(Debug, Clone, Default)]
pub struct DistributionGroup {
    /// Written below the group.
    pub name: String,
    /// The theory's density: (value, density) at evenly spaced values,
    /// ascending; empty: no theory for this group.
    pub density: Vec<(f64, f64)>,
    /// The theory's mean.
    pub mean: Option<f64>,
    /// The ideal case's value.
    pub ideal: Option<f64>,
    /// The measured runs' values.
    pub runs: Vec<f64>,
    /// Their box (quartiles, median, whiskers, outliers).
    pub runs_box: Option<BoxSummary>,
}

/// Rows of the grey shading over the y axis.
const SHADES: usize = 160;
/// The shading goes up to the density's quantile of this (its long tail
/// would squeeze the data).
const SHOWN_MASS: f64 = 0.99;

impl DistributionChart {
    /// The figure's numbers as CSV: `group,kind,value,density`, a row per
    /// density point (`density`), the `mean`, the `ideal` value and each
    /// `run`.
    pub fn data_csv(&self) -> String {
        let mut csv = Csv::new(&["group", "kind", "value", "density"]);
        for g in &self.groups {
            let row = |csv: &mut Csv, kind, value, density| {
                csv.row([
                    Field::Text(&g.name),
                    Field::Text(kind),
                    Field::Number(value),
                    density,
                ])
            };
            for &(v, d) in &g.density {
                row(&mut csv, "density", v, Field::Number(d));
            }
            if let Some(m) = g.mean {
                row(&mut csv, "mean", m, Field::Empty);
            }
            if let Some(i) = g.ideal {
                row(&mut csv, "ideal", i, Field::Empty);
            }
            for &r in &g.runs {
                row(&mut csv, "run", r, Field::Empty);
            }
        }
        csv.finish()
    }

    /// The y values the axis must show.
    fn extent(&self) -> Option<(f64, f64)> {
        finite_range(self.groups.iter().flat_map(|g| {
            let shown = shown_top(&g.density);
            g.runs
                .iter()
                .copied()
                .chain(g.mean)
                .chain(g.ideal)
                .chain(g.density.first().map(|d| d.0))
                .chain(shown)
        }))
    }
}

/// The density at `v`, linear between the points, 0 beyond them.
fn interpolate(density: &[(f64, f64)], v: f64) -> f64 {
    let k = density.partition_point(|d| d.0 < v);
    if k == 0 || k == density.len() {
        return 0.0;
    }
    let ((v0, d0), (v1, d1)) = (density[k - 1], density[k]);
    d0 + (d1 - d0) * (v - v0) / (v1 - v0)
}

/// The value below which [`SHOWN_MASS`] of the density lies.
fn shown_top(density: &[(f64, f64)]) -> Option<f64> {
    let total: f64 = density.iter().map(|d| d.1).sum();
    let mut sum = 0.0;
    for (v, d) in density {
        sum += d;
        if sum >= SHOWN_MASS * total {
            return Some(*v);
        }
    }
    density.last().map(|d| d.0)
}

const NOTHING: &str = "no distribution and no runs";

impl Draw for DistributionChart {
    fn data_csv(&self) -> String {
        DistributionChart::data_csv(self)
    }

    fn check(&self) -> Result<(), &'static str> {
        self.extent().map(|_| ()).ok_or(NOTHING)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let n = self.groups.len();
        let (lo, hi) = self.extent().ok_or(NOTHING)?;
        let pad = (hi - lo) * 0.05;
        let bottom = match self.y_floor {
            Some(floor) if floor <= lo => floor,
            _ => lo - pad,
        };
        let top = hi + pad;
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(12)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..n as f64, bottom..top)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(&self.y_label)
            .draw()?;
        let row = (top - bottom) / SHADES as f64;
        let mut shaded = false;
        for (i, g) in self.groups.iter().enumerate() {
            // The density at each shading row's centre (interpolated
            // between the given points), scaled to the group's darkest row.
            let rows: Vec<f64> = (0..SHADES)
                .map(|k| interpolate(&g.density, bottom + (k as f64 + 0.5) * row))
                .collect();
            let darkest = rows.iter().copied().fold(0.0, f64::max);
            if darkest <= 0.0 {
                continue;
            }
            let x = i as f64;
            let cells = rows.iter().enumerate().filter_map(|(k, d)| {
                // The square root keeps a long tail in sight beside its peak.
                let level = (d / darkest).sqrt();
                (level > 0.03).then(|| {
                    let grey = (255.0 - 175.0 * level).round() as u8;
                    let y = bottom + k as f64 * row;
                    Rectangle::new(
                        [(x + 0.04, y), (x + 0.96, y + row)],
                        RGBColor(grey, grey, grey).filled(),
                    )
                })
            });
            let series = chart.draw_series(cells)?;
            if !shaded {
                series
                    .label("theory: distribution (darker: likelier)")
                    .legend(|(x, y)| {
                        Rectangle::new(
                            [(x, y - 5), (x + 20, y + 5)],
                            RGBColor(150, 150, 150).filled(),
                        )
                    });
                shaded = true;
            }
        }
        let centre = |i: usize| i as f64 + 0.5;
        // One point per group that has the value, at the group's centre.
        let through = |value: fn(&DistributionGroup) -> Option<f64>| -> Vec<(f64, f64)> {
            let at = |(i, g): (usize, &DistributionGroup)| value(g).map(|v| (centre(i), v));
            self.groups.iter().enumerate().filter_map(at).collect()
        };
        let means = through(|g| g.mean);
        if !means.is_empty() {
            chart
                .draw_series(LineSeries::new(means.clone(), BLACK.stroke_width(2)))?
                .label("theory: mean of the distribution")
                .legend(legend_line(BLACK, 2));
            chart.draw_series(means.iter().map(|p| Circle::new(*p, 3, BLACK.filled())))?;
        }
        let ideals = through(|g| g.ideal);
        if !ideals.is_empty() {
            // A single group's ideal value is a short dash across it.
            let points = if ideals.len() == 1 {
                let (x, y) = ideals[0];
                vec![(x - 0.45, y), (x + 0.45, y)]
            } else {
                ideals
            };
            chart
                .draw_series(DashedLineSeries::new(points, 8, 6, BLACK.stroke_width(2)))?
                .label(self.ideal_label.as_str())
                .legend(|(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 20, y)], 5, 3, BLACK.stroke_width(2))
                });
        }
        let runs = series_color(0);
        let mut dots = false;
        for (i, g) in self.groups.iter().enumerate() {
            let c = centre(i);
            if let Some(b) = &g.runs_box {
                let style = runs.stroke_width(2);
                chart.draw_series([
                    PathElement::new(
                        vec![
                            (c - 0.25, b.q1),
                            (c + 0.25, b.q1),
                            (c + 0.25, b.q3),
                            (c - 0.25, b.q3),
                            (c - 0.25, b.q1),
                        ],
                        style,
                    ),
                    PathElement::new(
                        vec![(c - 0.25, b.median), (c + 0.25, b.median)],
                        series_color(1).stroke_width(3),
                    ),
                    PathElement::new(vec![(c, b.q3), (c, b.whisker_high)], style),
                    PathElement::new(vec![(c, b.q1), (c, b.whisker_low)], style),
                ])?;
            }
            // Spread across the group, in a fixed order, so that equal
            // values stay apart.
            let count = g.runs.len().max(1) as f64;
            let series = chart.draw_series(g.runs.iter().enumerate().map(|(k, v)| {
                let x = c - 0.3 + 0.6 * (k as f64 + 0.5) / count;
                Circle::new((x, *v), 3, runs.mix(0.7).filled())
            }))?;
            if !dots && !g.runs.is_empty() {
                series
                    .label("runs (box: quartiles, median)")
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, runs.filled()));
                dots = true;
            }
            chart.draw_series([Text::new(
                g.name.clone(),
                (c - 0.3, bottom + (top - bottom) * 0.04),
                ("sans-serif", 13),
            )])?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        Ok(())
    }
}
