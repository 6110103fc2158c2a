//! The floor frame: a floor drawn to scale with its walls, the frame of
//! the trajectory chart and the floor plan.

use std::ops::Range;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::sealed::Draw;
use crate::style::{axis_number, font, journal_mesh, series_color, titled, PAGE_WIDTH_PX, TICK_PT};
use crate::DrawError;

/// Margin around the floor, metres: paths along a wall stay visible.
const MARGIN_M: f64 = 0.5;

/// Figure width, pixels: a 16 m floor wants room along its length, a full
/// page (17.8 cm printed).
const WIDTH_PX: u32 = PAGE_WIDTH_PX;

/// The label areas, pixels: y labels, x labels (the style's fonts).
const LABELS: (u32, u32) = (90, 76);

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
    /// Draws under the floor, on the [`FloorFrame::below_px`] strip
    /// (`plot_x`: the floor's plot area's pixel columns): a colour bar.
    fn draw_below<DB: DrawingBackend>(
        &self,
        _area: &DrawingArea<DB, Shift>,
        _plot_x: Range<i32>,
    ) -> Result<(), DrawError> {
        Ok(())
    }

    /// The data drawn on the floor, as CSV (the figure's data).
    fn data_csv(&self) -> String;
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
        let frame = self.frame();
        let (_, height) = root.dim_in_pixel();
        let (floor, below) = root.split_vertically(height.saturating_sub(frame.below_px));
        root.fill(&WHITE)?;
        let mut chart = frame.draw(&floor)?;
        self.draw_on(&mut chart)?;
        let plot_x = chart.plotting_area().get_pixel_range().0;
        if frame.below_px > 0 {
            self.draw_below(&below, plot_x)?;
        }
        Ok(())
    }

    fn data_csv(&self) -> String {
        OnFloor::data_csv(self)
    }
}

/// An obstacle as the floor draws it: its outline (a closed polygon,
/// metres) and whether it is tall (the wind flows around it: filled dark)
/// or a surface one (the wind passes over: filled light).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FloorObstacle {
    /// The outline's corners in order, metres (not repeated at the end).
    pub outline: Vec<(f64, f64)>,
    /// Whether it is taller than the plume.
    pub tall: bool,
}

/// Draws `obstacles` on the floor: tall ones dark grey, surface ones light
/// grey, both outlined in black.
pub(crate) fn draw_obstacles<'c, DB: DrawingBackend + 'c>(
    chart: &mut FloorChart<'c, DB>,
    obstacles: &[FloorObstacle],
) -> Result<(), DrawError> {
    for o in obstacles.iter().filter(|o| o.outline.len() >= 3) {
        let fill = if o.tall {
            RGBColor(90, 90, 90)
        } else {
            RGBColor(205, 205, 205)
        };
        chart.draw_series([Polygon::new(o.outline.clone(), fill.filled())])?;
        let mut closed = o.outline.clone();
        closed.push(o.outline[0]);
        chart.draw_series([PathElement::new(closed, BLACK.stroke_width(1))])?;
    }
    Ok(())
}

/// A floor `floor.0` x `floor.1` metres (x along its length), drawn in
/// equal aspect with its walls and [`MARGIN_M`] around them.
pub(crate) struct FloorFrame<'a> {
    /// The caption.
    pub title: &'a str,
    /// Length (x) and width (y), metres.
    pub floor: (f64, f64),
    /// The x axis' description.
    pub x_label: &'a str,
    /// The directions the wind blew towards in the floor's runs, radians
    /// counter-clockwise from +x, as recorded (none: no wind to show).
    /// Drawn as arrows above the floor and said on the x axis.
    pub wind_rad: &'a [f64],
    /// Pixels under the floor's chart for the chart's own drawing
    /// ([`OnFloor::draw_below`]); 0: none.
    pub below_px: u32,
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
            (plot_w * extent.1 / extent.0) as u32 + LABELS.1 + margins + 40 + self.below_px,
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
        let area = titled(root, self.title)?;
        let (xr, yr) = equal_aspect_ranges(area.dim_in_pixel(), (-m, w + m), (-m, h + m));
        let mut chart = ChartBuilder::on(&area)
            .margin(CHART_MARGIN_PX)
            .x_label_area_size(LABELS.1)
            .y_label_area_size(LABELS.0)
            .build_cartesian_2d(xr, yr)?;
        let directions = distinct_directions(self.wind_rad);
        let x_desc = match wind_label(&directions) {
            Some(wind) => format!("{}; {wind}", self.x_label),
            None => self.x_label.to_string(),
        };
        journal_mesh(&mut chart.configure_mesh())
            // A tick every metre or two along the floor.
            .x_labels(12)
            .x_label_formatter(&|v| axis_number(*v))
            .y_label_formatter(&|v| axis_number(*v))
            .x_desc(x_desc)
            .y_desc("y [m]")
            .draw()?;
        chart.draw_series([PathElement::new(
            vec![(0.0, 0.0), (w, 0.0), (w, h), (0.0, h), (0.0, 0.0)],
            BLACK.stroke_width(2),
        )])?;
        // One arrow per direction in the margin above the floor, each
        // with its text.
        for (i, &a) in directions.iter().enumerate() {
            let centre = (0.4 + ARROW_SPACING_M * i as f64, h + m / 2.0);
            chart.draw_series([PathElement::new(
                arrow(centre, a, ARROW_M),
                series_color(0).stroke_width(3),
            )])?;
            chart.draw_series([Text::new(
                format!("wind towards {}", direction_text(a)),
                (centre.0 + ARROW_M, centre.1 + m / 4.0),
                font(TICK_PT),
            )])?;
        }
        Ok(chart)
    }
}

/// A wind arrow's length, metres (it fits in the margin whatever its
/// direction).
const ARROW_M: f64 = 0.4;

/// Metres between the wind arrows of different directions.
const ARROW_SPACING_M: f64 = 3.5;

/// `directions` (radians) normalised to (-pi, pi], one of each (to 0.1
/// degree), in order of appearance; non-finite ones left out.
fn distinct_directions(directions: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for &a in directions.iter().filter(|a| a.is_finite()) {
        let mut a = a.rem_euclid(std::f64::consts::TAU);
        if a > std::f64::consts::PI {
            a -= std::f64::consts::TAU;
        }
        let same = |b: &f64| {
            let d = (a - b).rem_euclid(std::f64::consts::TAU);
            d.min(std::f64::consts::TAU - d) < 0.1f64.to_radians()
        };
        if !out.iter().any(same) {
            out.push(a);
        }
    }
    out
}

/// Where a direction points, in the floor's axes: `+x`, `-x`, `+y`, `-y`,
/// or degrees counter-clockwise from +x.
fn direction_text(a: f64) -> String {
    let degrees = a.to_degrees();
    let near = |d: f64| {
        let e = (degrees - d).rem_euclid(360.0);
        e.min(360.0 - e) < 0.1
    };
    if near(0.0) {
        "+x".into()
    } else if near(180.0) {
        "-x".into()
    } else if near(90.0) {
        "+y".into()
    } else if near(-90.0) {
        "-y".into()
    } else {
        format!("{degrees:.0} deg from +x")
    }
}

/// What the x axis says of the wind: `wind towards +x`, or that the runs
/// recorded different directions; `None` without a direction.
fn wind_label(directions: &[f64]) -> Option<String> {
    match directions {
        [] => None,
        [a] => Some(format!("wind towards {} (as recorded)", direction_text(*a))),
        many => Some(format!(
            "runs with different wind directions: towards {}",
            many.iter()
                .map(|a| direction_text(*a))
                .collect::<Vec<_>>()
                .join(", towards ")
        )),
    }
}

/// An arrow of `length` metres centred on `centre`, pointing along `a`
/// (radians counter-clockwise from +x): the shaft tail to tip, then the
/// two strokes of its head.
fn arrow(centre: (f64, f64), a: f64, length: f64) -> Vec<(f64, f64)> {
    let (c, s) = (a.cos(), a.sin());
    let tail = (centre.0 - c * length / 2.0, centre.1 - s * length / 2.0);
    let tip = (centre.0 + c * length / 2.0, centre.1 + s * length / 2.0);
    let head = |turn: f64| {
        let b = a + turn;
        (
            tip.0 + 0.3 * length * b.cos(),
            tip.1 + 0.3 * length * b.sin(),
        )
    };
    let back = 150f64.to_radians();
    vec![tail, tip, head(back), tip, head(-back)]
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn a_wind_arrow_points_where_the_air_went() {
        // Towards +x: tail left of the centre, tip right, head behind the tip.
        let p = arrow((5.0, 4.25), 0.0, 0.4);
        assert!((p[0].0 - 4.8).abs() < 1e-12 && (p[1].0 - 5.2).abs() < 1e-12);
        assert!((p[0].1 - 4.25).abs() < 1e-12 && (p[1].1 - 4.25).abs() < 1e-12);
        assert!(p[2].0 < p[1].0 && p[4].0 < p[1].0 && p[2].1 > p[4].1);
        // Towards -x and +y.
        let p = arrow((0.0, 0.0), PI, 1.0);
        assert!((p[1].0 + 0.5).abs() < 1e-12 && p[1].1.abs() < 1e-12);
        let p = arrow((0.0, 0.0), FRAC_PI_2, 1.0);
        assert!(p[1].0.abs() < 1e-12 && (p[1].1 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_label_follows_the_recorded_directions() {
        assert_eq!(wind_label(&distinct_directions(&[])), None);
        assert_eq!(
            wind_label(&distinct_directions(&[0.0, 1e-5, std::f64::consts::TAU])).unwrap(),
            "wind towards +x (as recorded)"
        );
        assert_eq!(
            wind_label(&distinct_directions(&[PI])).unwrap(),
            "wind towards -x (as recorded)"
        );
        assert_eq!(
            wind_label(&distinct_directions(&[-FRAC_PI_2])).unwrap(),
            "wind towards -y (as recorded)"
        );
        assert_eq!(
            wind_label(&distinct_directions(&[0.0, PI, -PI, 30f64.to_radians()])).unwrap(),
            "runs with different wind directions: towards +x, towards -x, towards 30 deg from +x"
        );
    }
}
