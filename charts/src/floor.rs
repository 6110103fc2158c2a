//! The floor frame: a floor drawn to scale with its walls, the frame of
//! the trajectory chart and the floor plan.

use std::ops::Range;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::sealed::Draw;
use crate::DrawError;

/// Margin around the floor, metres: paths along a wall stay visible.
const MARGIN_M: f64 = 0.5;

/// Figure width, pixels: a 16 m floor wants room along its length.
const WIDTH_PX: u32 = 1600;

/// The label areas, pixels: y labels, x labels.
const LABELS: (u32, u32) = (60, 44);

/// Chart margins on each side, pixels.
const CHART_MARGIN_PX: u32 = 12;

/// A chart drawn on the floor frame: the frame gives it its size, caption,
/// axes and walls.
pub(crate) trait OnFloor {
    /// The frame, with the chart's floor.
    fn frame(&self) -> FloorFrame<'_>;
    /// Whether there is nothing to draw on the floor (no path).
    fn is_empty(&self) -> bool;
    /// Draws the chart's own things on the framed floor.
    fn draw_on<'c, DB: DrawingBackend + 'c>(
        &self,
        chart: &mut FloorChart<'c, DB>,
    ) -> Result<(), DrawError>;
}

impl<T: OnFloor> Draw for T {
    fn check(&self) -> Result<(), &'static str> {
        if !self.frame().is_drawable() {
            return Err("no floor");
        }
        if self.is_empty() {
            return Err("no paths");
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        self.frame().size()
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let mut chart = self.frame().draw(root)?;
        self.draw_on(&mut chart)
    }
}

/// A floor `floor.0` x `floor.1` metres (x along its length), drawn in
/// equal aspect with its walls and [`MARGIN_M`] around them.
pub(crate) struct FloorFrame<'a> {
    /// The caption.
    pub title: &'a str,
    /// Length (x) and width (y), metres.
    pub floor: (f64, f64),
    /// The x axis' description (where the wind blows, for an arena).
    pub x_label: &'a str,
}

/// A chart in floor metres.
pub(crate) type FloorChart<'c, DB> =
    ChartContext<'c, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

impl FloorFrame<'_> {
    /// Whether there is a floor to draw.
    fn is_drawable(&self) -> bool {
        self.floor.0 > 0.0 && self.floor.1 > 0.0
    }

    /// A figure [`WIDTH_PX`] wide and as high as the floor needs at that
    /// scale (plus the caption); the ranges are then fitted exactly to the
    /// plot area by [`equal_aspect_ranges`].
    fn size(&self) -> (u32, u32) {
        let extent = (self.floor.0 + 2.0 * MARGIN_M, self.floor.1 + 2.0 * MARGIN_M);
        let margins = 2 * CHART_MARGIN_PX;
        let plot_w = (WIDTH_PX - LABELS.0 - margins) as f64;
        (
            WIDTH_PX,
            (plot_w * extent.1 / extent.0) as u32 + LABELS.1 + margins + 40,
        )
    }

    /// Draws the caption, the axes in metres and the walls on a white
    /// `root`; returns the chart to draw on.
    fn draw<'c, DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<FloorChart<'c, DB>, DrawError> {
        let (w, h) = self.floor;
        let m = MARGIN_M;
        root.fill(&WHITE)?;
        let area = root.titled(self.title, ("sans-serif", 24))?;
        let (xr, yr) = equal_aspect_ranges(area.dim_in_pixel(), (-m, w + m), (-m, h + m));
        let mut chart = ChartBuilder::on(&area)
            .margin(CHART_MARGIN_PX)
            .x_label_area_size(LABELS.1)
            .y_label_area_size(LABELS.0)
            .build_cartesian_2d(xr, yr)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc("y [m]")
            .draw()?;
        chart.draw_series([PathElement::new(
            vec![(0.0, 0.0), (w, 0.0), (w, h), (0.0, h), (0.0, 0.0)],
            BLACK.stroke_width(2),
        )])?;
        Ok(chart)
    }
}

/// `x` and `y` widened (about their centres) so that the plot area of a
/// chart on an `area` of this many pixels (margins, [`LABELS`]) has the
/// same metres per pixel both ways.
fn equal_aspect_ranges(area: (u32, u32), x: (f64, f64), y: (f64, f64)) -> (Range<f64>, Range<f64>) {
    let margins = 2 * CHART_MARGIN_PX;
    let plot_w = area.0.saturating_sub(margins + LABELS.0).max(1) as f64;
    let plot_h = area.1.saturating_sub(margins + LABELS.1).max(1) as f64;
    let per_px = ((x.1 - x.0) / plot_w).max((y.1 - y.0) / plot_h);
    let widen = |(a, b): (f64, f64), px: f64| {
        let half = (per_px * px - (b - a)) / 2.0;
        (a - half)..(b + half)
    };
    (widen(x, plot_w), widen(y, plot_h))
}
