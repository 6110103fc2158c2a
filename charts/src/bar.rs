//! Labelled vertical bars, with interval whiskers and each run's value as
//! a dot over its bar (the thesis's Figures 4.26-4.30).

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{Csv, Field};
use crate::figure::sealed::Draw;
use crate::style::{
    axis_number, category_chart_size, category_frame, chart_builder, finite_range, journal_mesh,
    CategoryNames, PX_PER_PT,
};
use crate::DrawError;

/// Labelled vertical bars (for example a rate per configuration).
#[derive(Debug, Clone)]
pub struct BarChart {
    /// The caption.
    pub title: String,
    /// The y axis' description.
    pub y_label: String,
    /// Each bar's name (written below the axis: horizontal, wrapped onto
    /// lines where the names fit their bars, else turned) and height.
    pub bars: Vec<(String, f64)>,
    /// Interval whiskers, one (lower, upper) per bar (NaN: none); empty: no whiskers.
    pub whiskers: Vec<(f64, f64)>,
    /// Values drawn as dots over each bar (each run's value, for
    /// example), one list per bar in the bars' order; empty: no dots.
    /// Non-finite values are left out.
    pub dots: Vec<Vec<f64>>,
    /// The y axis range; `None` fits the bars, whiskers and dots.
    pub y_range: Option<(f64, f64)>,
}

/// The bars' colour: the palette's first (blue) lightened to 55 % over
/// white, opaque so that the grid stays behind it and dots and whiskers
/// stand out on it.
const BAR: RGBColor = RGBColor(115, 177, 212);

/// A dot's radius, pixels (2 pt across).
const DOT_PX: i32 = (1.0 * PX_PER_PT) as i32;

impl BarChart {
    fn dots_of(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        self.dots
            .get(i)
            .into_iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
    }
}

impl Draw for BarChart {
    fn check(&self) -> Result<(), &'static str> {
        if self.bars.is_empty() {
            return Err("no bars");
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        category_chart_size(self.bars.len())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (y0, y1) = match self.y_range {
            Some(r) => r,
            None => {
                let (lo, hi) = finite_range(
                    self.bars
                        .iter()
                        .map(|b| b.1)
                        .chain(self.whiskers.iter().flat_map(|w| [w.0, w.1]))
                        .chain(self.dots.iter().flatten().copied()),
                )
                .unwrap_or((0.0, 1.0));
                (lo.min(0.0), hi * 1.1)
            }
        };
        let n = self.bars.len();
        let (area, y_area, slot) = category_frame(root, &self.title, (y0, y1), n)?;
        let names: Vec<String> = self.bars.iter().map(|b| b.0.clone()).collect();
        let names = CategoryNames::layout(&area, &names, slot)?;
        let mut chart = chart_builder(&area, names.height(), y_area)
            .build_cartesian_2d((0..n - 1).into_segmented(), y0..y1)?;
        journal_mesh(&mut chart.configure_mesh())
            .disable_x_mesh()
            .x_labels(n)
            // The names are drawn below by CategoryNames.
            .x_label_formatter(&|_| String::new())
            .y_label_formatter(&|v| axis_number(*v))
            .y_desc(&self.y_label)
            .draw()?;
        // A fifth of each slot between neighbours.
        let gap = (slot * 0.1).round().max(2.0) as u32;
        chart.draw_series(self.bars.iter().enumerate().map(|(i, (_, v))| {
            let mut bar = Rectangle::new(
                [
                    (SegmentValue::Exact(i), y0.max(0.0)),
                    (SegmentValue::Exact(i + 1), *v),
                ],
                BAR.filled(),
            );
            bar.set_margin(0, 0, gap, gap);
            bar
        }))?;
        // Each value a hollow dot (overlapping runs stay countable),
        // spread across the bar's middle half in the given order.
        let spread = slot * 0.5;
        for i in 0..n {
            let values: Vec<f64> = self.dots_of(i).collect();
            let last = values.len().saturating_sub(1).max(1) as f64;
            chart.draw_series(values.iter().enumerate().map(|(k, v)| {
                let dx = if values.len() > 1 {
                    ((k as f64 / last - 0.5) * spread).round() as i32
                } else {
                    0
                };
                EmptyElement::at((SegmentValue::CenterOf(i), *v))
                    + Circle::new((dx, 0), DOT_PX, BLACK.stroke_width(1))
            }))?;
        }
        for (i, (lo, hi)) in self.whiskers.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite()) {
                continue;
            }
            let mid = SegmentValue::CenterOf(i);
            let style = BLACK.stroke_width(2);
            chart.draw_series([PathElement::new(
                vec![(mid.clone(), *lo), (mid.clone(), *hi)],
                style,
            )])?;
            // Caps across the whisker's ends (dots are the runs').
            let cap = (slot * 0.15).clamp(3.0, 12.0) as i32;
            chart.draw_series([*lo, *hi].map(|y| {
                EmptyElement::at((mid.clone(), y))
                    + PathElement::new(vec![(-cap, 0), (cap, 0)], style)
            }))?;
        }
        let base = root.get_base_pixel();
        names.draw(
            root,
            (0..n).map(|i| {
                let (x, y) = chart.backend_coord(&(SegmentValue::CenterOf(i), y0));
                (x - base.0, y - base.1)
            }),
        )
    }

    fn data_csv(&self) -> String {
        let mut csv = Csv::new(&["bar", "height", "whisker_low", "whisker_high", "dot"]);
        for (i, (name, height)) in self.bars.iter().enumerate() {
            let (lo, hi) = self
                .whiskers
                .get(i)
                .copied()
                .unwrap_or((f64::NAN, f64::NAN));
            let bar = || {
                [
                    Field::Text(name),
                    Field::Number(*height),
                    Field::Number(lo),
                    Field::Number(hi),
                ]
            };
            let dots: Vec<f64> = self.dots_of(i).collect();
            if dots.is_empty() {
                csv.row(bar().into_iter().chain([Field::Empty]));
            }
            for v in dots {
                csv.row(bar().into_iter().chain([Field::Number(v)]));
            }
        }
        csv.finish()
    }
}
