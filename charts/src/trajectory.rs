//! Robot paths over the arena, shaded by odor, with the colour bar that
//! reads the shading, the obstacles and a moving source's path.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{csv_number, csv_row};
use crate::floor::{draw_obstacles, FloorChart, FloorFrame, FloorObstacle, OnFloor};
use crate::style::{axis_number, viridis};
use crate::DrawError;

/// Robot paths over the arena, each point shaded by a value (odor), with
/// the source disc, the floor's obstacles and a moving source's path.
///
/// Without [`TrajectoryChart::shading`] a point's value is its shade in
/// [0, 1] (outside clamped, non-finite drawn as 0) and no colour bar is
/// drawn; with it, values are in the shading's units and a colour bar
/// under the floor reads them, the thresholds marked on it.
#[derive(Debug, Clone, Default)]
pub struct TrajectoryChart {
    /// The caption.
    pub title: String,
    /// The whole arena, length (x) and width (y), metres: drawn in equal
    /// aspect with its walls.
    pub arena: (f64, f64),
    /// The source disc: centre x, y and radius, metres.
    pub source: (f64, f64, f64),
    /// The paths, points (x, y, value).
    pub paths: Vec<Vec<(f64, f64, f64)>>,
    /// The direction the wind blew towards in each path's run, radians
    /// counter-clockwise from +x, as recorded: drawn as arrows and said on
    /// the x axis (different directions are said to differ).
    pub wind_rad: Vec<f64>,
    /// How values become shades, and the colour bar; `None`: values are
    /// shades.
    pub shading: Option<Shading>,
    /// The obstacles on the floor (tall ones filled dark, surface ones
    /// light).
    pub obstacles: Vec<FloorObstacle>,
    /// Where a moving source went (the path of its centre), metres; empty:
    /// it stood still.
    pub source_path: Vec<(f64, f64)>,
}

/// How path values become shades: `low` is the palest, `high` the
/// reddest, linearly between (or on a square-root scale, which lifts
/// faint traces), and the colour bar that says so.
#[derive(Debug, Clone, Default)]
pub struct Shading {
    /// What the values are, with their unit (the colour bar's caption).
    pub label: String,
    /// The value drawn palest (and below).
    pub low: f64,
    /// The value drawn reddest (and above).
    pub high: f64,
    /// A square-root scale between `low` and `high` instead of a linear one.
    pub sqrt: bool,
    /// Values marked on the colour bar as thresholds (the plume threshold
    /// of the shown runs' robots).
    pub thresholds: Vec<f64>,
}

impl Shading {
    /// The shade of `v`, 0 to 1 (a non-finite value: 0).
    pub fn shade(&self, v: f64) -> f64 {
        if !v.is_finite() {
            return 0.0;
        }
        let span = self.high - self.low;
        let s = if span > 0.0 {
            ((v - self.low) / span).clamp(0.0, 1.0)
        } else {
            f64::from(u8::from(v >= self.high))
        };
        if self.sqrt {
            s.sqrt()
        } else {
            s
        }
    }
}

/// The colour of a shade in [0, 1]: light green (no odor) to dark purple (most).
fn shade_color(s: f64) -> RGBColor {
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    // Viridis run backwards from its light green (no odor) to its dark
    // purple (most): readable by colour-blind readers and in grey, and
    // never as light as the white floor (its yellow end is left out).
    viridis(0.8 * (1.0 - s))
}

/// Pixels under the floor for the colour bar.
const BAR_AREA_PX: u32 = 78;

impl TrajectoryChart {
    /// The drawn points as CSV: a header, then one row per point (the
    /// path's number, x, y, value, shade).
    pub fn data_csv(&self) -> String {
        let mut out = csv_row(&["path", "x_m", "y_m", "value", "shade"]);
        for (k, path) in self.paths.iter().enumerate() {
            for &(x, y, v) in path {
                out += &csv_row(&[
                    k.to_string(),
                    csv_number(Some(x)),
                    csv_number(Some(y)),
                    csv_number(Some(v)),
                    csv_number(Some(self.shade(v))),
                ]);
            }
        }
        out
    }

    fn shade(&self, v: f64) -> f64 {
        match &self.shading {
            Some(s) => s.shade(v),
            None if v.is_finite() => v.clamp(0.0, 1.0),
            None => 0.0,
        }
    }
}

impl OnFloor for TrajectoryChart {
    fn frame(&self) -> FloorFrame<'_> {
        FloorFrame {
            title: &self.title,
            floor: self.arena,
            x_label: "x [m]",
            wind_rad: &self.wind_rad,
            below_px: if self.shading.is_some() {
                BAR_AREA_PX
            } else {
                0
            },
        }
    }

    fn is_empty(&self) -> bool {
        self.paths.iter().all(|p| p.is_empty())
    }

    fn draw_on<'c, DB: DrawingBackend + 'c>(
        &self,
        chart: &mut FloorChart<'c, DB>,
    ) -> Result<(), DrawError> {
        draw_obstacles(chart, &self.obstacles)?;
        for path in &self.paths {
            chart
                .draw_series(path.iter().map(|&(x, y, v)| {
                    Circle::new((x, y), 1, shade_color(self.shade(v)).filled())
                }))?;
        }
        if self.source_path.len() >= 2 {
            chart.draw_series([PathElement::new(
                self.source_path.clone(),
                RGBColor(0, 114, 178).stroke_width(3),
            )])?;
            let (first, last) = (
                self.source_path[0],
                self.source_path[self.source_path.len() - 1],
            );
            chart.draw_series(
                [first, last]
                    .into_iter()
                    .map(|p| Cross::new(p, 5, RGBColor(0, 114, 178).stroke_width(2))),
            )?;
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
        TrajectoryChart::data_csv(self)
    }

    fn draw_below<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        plot_x: std::ops::Range<i32>,
    ) -> Result<(), DrawError> {
        let Some(shading) = &self.shading else {
            return Ok(());
        };
        draw_colour_bar(area, plot_x, shading, self)
    }
}

/// The colour bar under the floor: the shades from `low` to `high` with
/// five value ticks, each threshold a black mark with its value, and a
/// key to the other marks drawn on the floor.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    plot_x: std::ops::Range<i32>,
    shading: &Shading,
    chart: &TrajectoryChart,
) -> Result<(), DrawError> {
    let x0 = plot_x.start;
    let width = ((plot_x.end - plot_x.start) as f64 * 0.45).max(200.0) as i32;
    let (top, bar_h) = (22, 16);
    let font = ("sans-serif", 15).into_font().color(&BLACK);
    area.draw(&Text::new(shading.label.clone(), (x0, 2), font.clone()))?;
    let steps = 200;
    for k in 0..steps {
        let a = x0 + width * k / steps;
        let b = x0 + width * (k + 1) / steps;
        let s = (k as f64 + 0.5) / steps as f64;
        // The bar's position is the shade: the colours run evenly.
        area.draw(&Rectangle::new(
            [(a, top), (b.max(a + 1), top + bar_h)],
            shade_color(s).filled(),
        ))?;
    }
    area.draw(&Rectangle::new(
        [(x0, top), (x0 + width, top + bar_h)],
        BLACK.stroke_width(1),
    ))?;
    let at = |v: f64| x0 + (shading.shade(v) * width as f64).round() as i32;
    let centred = font.pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Center,
        plotters::style::text_anchor::VPos::Top,
    ));
    for k in 0..=4 {
        // Ticks evenly along the bar, whatever the scale.
        let s = k as f64 / 4.0;
        let v = shading.low + (shading.high - shading.low) * if shading.sqrt { s * s } else { s };
        let x = x0 + (s * width as f64).round() as i32;
        area.draw(&PathElement::new(
            vec![(x, top + bar_h), (x, top + bar_h + 4)],
            BLACK.stroke_width(1),
        ))?;
        area.draw(&Text::new(
            axis_number(round_to(v, 3)),
            (x, top + bar_h + 6),
            centred.clone(),
        ))?;
    }
    let mut thresholds: Vec<f64> = shading
        .thresholds
        .iter()
        .copied()
        .filter(|t| t.is_finite())
        .collect();
    thresholds.sort_by(f64::total_cmp);
    thresholds.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
    for t in &thresholds {
        let x = at(*t);
        area.draw(&PathElement::new(
            vec![(x, top - 5), (x, top + bar_h + 2)],
            BLACK.stroke_width(3),
        ))?;
    }
    if let (Some(lo), Some(hi)) = (thresholds.first(), thresholds.last()) {
        let (lo, hi) = (axis_number(round_to(*lo, 4)), axis_number(round_to(*hi, 4)));
        let text = if lo == hi {
            format!("thick mark: plume threshold {lo}")
        } else {
            format!("thick marks: plume thresholds {lo} to {hi}")
        };
        area.draw(&Text::new(text, (x0 + width + 16, top), font.clone()))?;
    }
    // What else is on the floor, in words.
    let mut key = Vec::new();
    if chart.obstacles.iter().any(|o| o.tall) {
        key.push("dark: tall obstacle");
    }
    if chart.obstacles.iter().any(|o| !o.tall) {
        key.push("light: surface obstacle");
    }
    if chart.source_path.len() >= 2 {
        key.push("blue line: the moving source's path");
    }
    if !key.is_empty() {
        area.draw(&Text::new(
            key.join("; "),
            (x0 + width + 16, top + bar_h + 6),
            font,
        ))?;
    }
    Ok(())
}

/// `v` to `digits` significant digits (a tick's label).
fn round_to(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}
