//! Box plots of given five-number summaries.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{Csv, Field};
use crate::figure::sealed::Draw;
use crate::style::{
    axis_number, category_chart_size, category_frame, chart_builder, finite_range, journal_mesh,
    CategoryNames, PALETTE,
};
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
    /// Each group's name (written below its box: horizontal, wrapped onto
    /// lines where the names fit, else turned) and box; `None` (a group
    /// without data) keeps its place, empty, and its name is not written.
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

    fn size(&self) -> (u32, u32) {
        category_chart_size(self.groups.len())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let n = self.groups.len();
        let (lo, hi) = finite_range(self.boxes().flat_map(BoxSummary::extremes)).ok_or(NO_BOXES)?;
        let pad = (hi - lo) * 0.05;
        let bottom = match self.y_floor {
            Some(floor) if floor <= lo => floor,
            _ => lo - pad,
        };
        let (y0, y1) = (bottom, hi + pad);
        let (area, y_area, slot) = category_frame(root, &self.title, (y0, y1), n)?;
        // Only the groups with a box are named.
        let named: Vec<(usize, String)> = self
            .groups
            .iter()
            .enumerate()
            .filter(|g| g.1 .1.is_some())
            .map(|(i, g)| (i, g.0.clone()))
            .collect();
        let texts: Vec<String> = named.iter().map(|g| g.1.clone()).collect();
        let names = CategoryNames::layout(&area, &texts, slot)?;
        let mut chart = chart_builder(&area, names.height(), y_area)
            .build_cartesian_2d(0f64..n as f64, y0..y1)?;
        journal_mesh(&mut chart.configure_mesh())
            .disable_x_mesh()
            .x_labels(0)
            .y_label_formatter(&|v| axis_number(*v))
            .y_desc(&self.y_label)
            .draw()?;
        for (i, (_, b)) in self.groups.iter().enumerate() {
            let Some(b) = b else {
                continue;
            };
            let c = i as f64 + 0.5;
            let style = PALETTE[0].stroke_width(3);
            chart.draw_series([Rectangle::new([(c - 0.3, b.q1), (c + 0.3, b.q3)], style)])?;
            chart.draw_series([
                PathElement::new(
                    vec![(c - 0.3, b.median), (c + 0.3, b.median)],
                    PALETTE[1].stroke_width(4),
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
                    .map(|y| Cross::new((c, *y), 6, PALETTE[1].stroke_width(2))),
            )?;
        }
        let base = root.get_base_pixel();
        names.draw(
            root,
            named.iter().map(|(i, _)| {
                let (x, y) = chart.backend_coord(&(*i as f64 + 0.5, y0));
                (x - base.0, y - base.1)
            }),
        )
    }

    fn data_csv(&self) -> String {
        let mut csv = Csv::new(&["group", "statistic", "value"]);
        for (name, b) in &self.groups {
            let Some(b) = b else {
                continue;
            };
            let five = [
                ("whisker_low", b.whisker_low),
                ("q1", b.q1),
                ("median", b.median),
                ("q3", b.q3),
                ("whisker_high", b.whisker_high),
            ];
            for (statistic, v) in five
                .into_iter()
                .chain(b.outliers.iter().map(|&v| ("outlier", v)))
            {
                csv.row([Field::Text(name), Field::Text(statistic), Field::Number(v)]);
            }
        }
        csv.finish()
    }
}
