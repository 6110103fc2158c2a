//! Labelled vertical bars.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::sealed::Draw;
use crate::style::{finite_range, PALETTE};
use crate::DrawError;

/// Labelled vertical bars (for example a rate per configuration).
#[derive(Debug, Clone)]
pub struct BarChart {
    /// The caption.
    pub title: String,
    /// The y axis' description.
    pub y_label: String,
    /// Each bar's name (written below the axis) and height.
    pub bars: Vec<(String, f64)>,
    /// Interval whiskers, one (lower, upper) per bar (NaN: none); empty: no whiskers.
    pub whiskers: Vec<(f64, f64)>,
    /// The y axis range; `None` fits the bars.
    pub y_range: Option<(f64, f64)>,
}

impl Draw for BarChart {
    fn check(&self) -> Result<(), &'static str> {
        if self.bars.is_empty() {
            return Err("no bars");
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let (y0, y1) = match self.y_range {
            Some(r) => r,
            None => {
                let (lo, hi) = finite_range(
                    self.bars
                        .iter()
                        .map(|b| b.1)
                        .chain(self.whiskers.iter().flat_map(|w| [w.0, w.1])),
                )
                .unwrap_or((0.0, 1.0));
                (lo.min(0.0), hi * 1.1)
            }
        };
        let n = self.bars.len();
        let longest = self
            .bars
            .iter()
            .map(|b| b.0.chars().count())
            .max()
            .unwrap_or(1);
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(16 + 8 * longest as u32)
            .y_label_area_size(70)
            .build_cartesian_2d((0..n - 1).into_segmented(), y0..y1)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            // The bar names are drawn below, reading downwards from the
            // axis (plotters centres rotated tick labels on the tick).
            .x_label_formatter(&|_| String::new())
            .y_desc(&self.y_label)
            .draw()?;
        chart.draw_series(self.bars.iter().enumerate().map(|(i, (_, v))| {
            let mut bar = Rectangle::new(
                [
                    (SegmentValue::Exact(i), y0.max(0.0)),
                    (SegmentValue::Exact(i + 1), *v),
                ],
                PALETTE[0].filled(),
            );
            bar.set_margin(0, 0, 6, 6);
            bar
        }))?;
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
            for y in [*lo, *hi] {
                chart.draw_series([Circle::new((mid.clone(), y), 3, BLACK.filled())])?;
            }
        }
        let style = TextStyle::from(("sans-serif", 13).into_font())
            .transform(FontTransform::Rotate90)
            .color(&BLACK);
        for (i, (name, _)) in self.bars.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(SegmentValue::CenterOf(i), y0));
            // Rotated a quarter turn clockwise, the text runs down from its
            // anchor, its height to the left of it.
            root.draw(&Text::new(name.clone(), (x + 6, y + 6), style.clone()))?;
        }
        Ok(())
    }
}
