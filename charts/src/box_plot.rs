//! Box plots of given five-number summaries.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::sealed::Draw;
use crate::style::{finite_range, PALETTE};
use crate::DrawError;

/// Box plots, one per group, side by side. The numbers are the caller's
/// (plotters' own box plot computes its quartiles and puts the whiskers at
/// the fences, beyond the data): analysis computes Tukey boxes, whiskers
/// at the most extreme data within 1.5 IQR.
#[derive(Debug, Clone)]
pub struct BoxPlot {
    /// The caption.
    pub title: String,
    /// The y axis' description.
    pub y_label: String,
    /// Each group's name (written below its box) and box; `None` (a group
    /// without data) keeps its place, empty.
    pub groups: Vec<(String, Option<BoxSummary>)>,
    /// The axis starts here unless a value is lower (1 for distance
    /// overheads, whose scale starts at the straight path).
    pub y_floor: Option<f64>,
}

/// The numbers one box shows.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSummary {
    /// Lower quartile: the box's bottom.
    pub q1: f64,
    /// The line across the box.
    pub median: f64,
    /// Upper quartile: the box's top.
    pub q3: f64,
    /// Where the lower whisker ends.
    pub whisker_low: f64,
    /// Where the upper whisker ends.
    pub whisker_high: f64,
    /// Values drawn as crosses beyond the whiskers.
    pub outliers: Vec<f64>,
}

impl BoxSummary {
    /// The extremes the axis must show: the whiskers' ends (which enclose
    /// the box) and the outliers.
    fn extremes(&self) -> impl Iterator<Item = f64> + '_ {
        [self.whisker_low, self.whisker_high]
            .into_iter()
            .chain(self.outliers.iter().copied())
    }
}

impl BoxPlot {
    fn boxes(&self) -> impl Iterator<Item = &BoxSummary> + '_ {
        self.groups.iter().filter_map(|g| g.1.as_ref())
    }
}

const NO_BOXES: &str = "no boxes";

impl Draw for BoxPlot {
    fn check(&self) -> Result<(), &'static str> {
        finite_range(self.boxes().flat_map(BoxSummary::extremes))
            .map(|_| ())
            .ok_or(NO_BOXES)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let n = self.groups.len();
        let (lo, hi) = finite_range(self.boxes().flat_map(BoxSummary::extremes)).ok_or(NO_BOXES)?;
        let pad = (hi - lo) * 0.05;
        let bottom = match self.y_floor {
            Some(floor) if floor <= lo => floor,
            _ => lo - pad,
        };
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(90)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..n as f64, bottom..(hi + pad))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(&self.y_label)
            .draw()?;
        for (i, (name, b)) in self.groups.iter().enumerate() {
            let Some(b) = b else {
                continue;
            };
            let c = i as f64 + 0.5;
            let style = PALETTE[0].stroke_width(2);
            chart.draw_series([Rectangle::new([(c - 0.3, b.q1), (c + 0.3, b.q3)], style)])?;
            chart.draw_series([
                PathElement::new(
                    vec![(c - 0.3, b.median), (c + 0.3, b.median)],
                    PALETTE[1].stroke_width(3),
                ),
                PathElement::new(vec![(c, b.q3), (c, b.whisker_high)], style),
                PathElement::new(vec![(c, b.q1), (c, b.whisker_low)], style),
                PathElement::new(
                    vec![(c - 0.15, b.whisker_high), (c + 0.15, b.whisker_high)],
                    style,
                ),
                PathElement::new(
                    vec![(c - 0.15, b.whisker_low), (c + 0.15, b.whisker_low)],
                    style,
                ),
            ])?;
            chart.draw_series(
                b.outliers
                    .iter()
                    .map(|y| Cross::new((c, *y), 4, PALETTE[1].stroke_width(2))),
            )?;
            chart.draw_series([Text::new(
                name.clone(),
                (c - 0.3, lo - pad * 0.5),
                ("sans-serif", 13),
            )])?;
        }
        Ok(())
    }
}
