//! A map of what a tunnel scan measured: each grid point's value as a
//! coloured cell over the floor, with the grid points, the arena's
//! outline, the source, obstacles and lines drawn over it (thesis Figures
//! 2.10, 2.11 and 3.20), and a colour bar.

use std::fmt::Write as _;
use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::sealed::Draw;
use crate::style::{axis_number, draw_legend, finite_range, legend_line, series_color, viridis};
use crate::DrawError;

/// Figure width, pixels (a 16 m arena wants room along its length).
const WIDTH_PX: u32 = 1600;
/// Height of the colour bar's strip under the map, pixels.
const BAR_PX: u32 = 90;
/// Floor shown beyond the arena's walls, metres.
const MARGIN_M: f64 = 0.3;
/// The label areas of the map: y labels, x labels, pixels.
const LABELS: (u32, u32) = (60, 44);
/// Chart margins, pixels.
const CHART_MARGIN_PX: u32 = 12;
/// Caption height, pixels.
const CAPTION_PX: u32 = 40;

/// Grid points closer than this on the figure are not dotted, pixels.
const MIN_DOT_SPACING_PX: f64 = 8.0;

/// A scan's values over the arena, one coloured cell per grid point.
#[derive(Debug, Clone)]
pub struct ScanMap {
    /// The caption.
    pub title: String,
    /// The arena's length (x) and width (y), metres: its outline is drawn.
    pub arena: (f64, f64),
    /// The grid points and their values, (x, y, value); non-finite values
    /// are left out.
    pub cells: Vec<(f64, f64, f64)>,
    /// What the colours stand for, with its unit: `wind speed [m/s]`.
    pub value_label: String,
    /// The values the colour bar spans; `None` fits the cells.
    pub value_range: Option<(f64, f64)>,
    /// The odor source, drawn as a ringed dot.
    pub source: Option<(f64, f64)>,
    /// Obstacles' outlines, closed polygons drawn in black.
    pub obstacles: Vec<Vec<(f64, f64)>>,
    /// Lines over the map (a plume's centre line, its edges), coloured in
    /// turn, with their legend text; a line with empty text has the
    /// colour of the one before and no legend entry (a band's other edge).
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
    /// Whether each grid point is marked with a dot (Figure 2.10); left
    /// out where they would be closer than a few pixels.
    pub show_points: bool,
}

impl ScanMap {
    /// The figure's data: a header line, then a row per cell drawn.
    pub fn data_csv(&self) -> String {
        let mut out = String::from("x_m,y_m,value\n");
        for &(x, y, v) in self.drawn() {
            let _ = writeln!(out, "{x},{y},{v}");
        }
        out
    }

    fn drawn(&self) -> impl Iterator<Item = &(f64, f64, f64)> {
        self.cells
            .iter()
            .filter(|(x, y, v)| x.is_finite() && y.is_finite() && v.is_finite())
    }

    fn value_range(&self) -> Option<(f64, f64)> {
        self.value_range
            .or_else(|| finite_range(self.drawn().map(|c| c.2)))
    }

    /// The cells' size: the smallest gap between grid lines each way (a
    /// tenth of a metre where there is one line).
    fn cell_size(&self) -> (f64, f64) {
        let gap = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.windows(2)
                .map(|w| w[1] - w[0])
                .filter(|d| *d > 1e-6)
                .fold(f64::INFINITY, f64::min)
        };
        let dx = gap(self.drawn().map(|c| c.0).collect());
        let dy = gap(self.drawn().map(|c| c.1).collect());
        let or = |d: f64, other: f64| {
            if d.is_finite() {
                d
            } else if other.is_finite() {
                other
            } else {
                0.1
            }
        };
        (or(dx, dy), or(dy, dx))
    }

    /// The floor shown, metres: the arena and a margin.
    fn extent(&self) -> ((f64, f64), (f64, f64)) {
        let (l, w) = self.arena;
        ((-MARGIN_M, l + MARGIN_M), (-MARGIN_M, w + MARGIN_M))
    }
}

/// `x` and `y` widened about their centres so that a plot area of `px`
/// pixels shows both at one scale.
fn same_scale(px: (u32, u32), x: (f64, f64), y: (f64, f64)) -> (Range<f64>, Range<f64>) {
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let scale = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let centred = |(a, b): (f64, f64), n: f64| {
        let mid = (a + b) / 2.0;
        (mid - scale * n / 2.0)..(mid + scale * n / 2.0)
    };
    (centred(x, w), centred(y, h))
}

impl Draw for ScanMap {
    fn data_csv(&self) -> String {
        ScanMap::data_csv(self)
    }

    fn check(&self) -> Result<(), &'static str> {
        if !(self.arena.0 > 0.0 && self.arena.1 > 0.0) {
            return Err("no arena");
        }
        if self.drawn().next().is_none() {
            return Err("no grid point with a value");
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        let ((x0, x1), (y0, y1)) = self.extent();
        let plot_w = (WIDTH_PX - LABELS.0 - 2 * CHART_MARGIN_PX) as f64;
        let plot_h = (plot_w * (y1 - y0) / (x1 - x0)).ceil() as u32;
        (
            WIDTH_PX,
            CAPTION_PX + plot_h + LABELS.1 + 2 * CHART_MARGIN_PX + BAR_PX,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        root.fill(&WHITE)?;
        let (_, height) = root.dim_in_pixel();
        let (map_area, bar_area) = root.split_vertically(height.saturating_sub(BAR_PX));
        let map_area = map_area.titled(&self.title, ("sans-serif", 24))?;
        let (w, h) = map_area.dim_in_pixel();
        let plot = (
            w.saturating_sub(LABELS.0 + 2 * CHART_MARGIN_PX),
            h.saturating_sub(LABELS.1 + 2 * CHART_MARGIN_PX),
        );
        let (xe, ye) = self.extent();
        let (xr, yr) = same_scale(plot, xe, ye);
        let mut chart = ChartBuilder::on(&map_area)
            .margin(CHART_MARGIN_PX)
            .x_label_area_size(LABELS.1)
            .y_label_area_size(LABELS.0)
            .build_cartesian_2d(xr, yr)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x [m] (wind towards +x)")
            .y_desc("y [m]")
            .draw()?;
        let (lo, hi) = self.value_range().ok_or("no values")?;
        let span = if hi > lo { hi - lo } else { 1.0 };
        let (dx, dy) = self.cell_size();
        chart.draw_series(self.drawn().map(|&(x, y, v)| {
            Rectangle::new(
                [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                viridis((v - lo) / span).filled(),
            )
        }))?;
        // Dots closer than a few pixels would hide the colours.
        let px_per_m = plot.0 as f64 / (xe.1 - xe.0);
        if self.show_points && dx.min(dy) * px_per_m >= MIN_DOT_SPACING_PX {
            chart.draw_series(
                self.drawn()
                    .map(|&(x, y, _)| Circle::new((x, y), 2, BLACK.filled())),
            )?;
        }
        let (l, wd) = self.arena;
        chart.draw_series([PathElement::new(
            vec![(0.0, 0.0), (l, 0.0), (l, wd), (0.0, wd), (0.0, 0.0)],
            BLACK.stroke_width(2),
        )])?;
        for outline in &self.obstacles {
            let mut closed = outline.clone();
            closed.extend(outline.first().copied());
            chart.draw_series([PathElement::new(closed, BLACK.stroke_width(3))])?;
        }
        // A line without text takes the colour of the one before it (a
        // band's second edge) and no legend entry.
        let mut k = 0;
        for (label, points) in &self.lines {
            if label.is_empty() {
                let color = series_color(k.max(1) - 1);
                chart.draw_series([PathElement::new(points.clone(), color.stroke_width(2))])?;
                continue;
            }
            let color = series_color(k);
            k += 1;
            chart
                .draw_series([PathElement::new(points.clone(), color.stroke_width(2))])?
                .label(label.clone())
                .legend(legend_line(color, 2));
        }
        if let Some(s) = self.source {
            chart.draw_series([
                Circle::new(s, 9, WHITE.filled()),
                Circle::new(s, 9, BLACK.stroke_width(2)),
                Circle::new(s, 4, RGBColor(213, 94, 0).filled()),
            ])?;
            chart.draw_series([Text::new(
                "source",
                (s.0 + 0.15, s.1 + 0.15),
                ("sans-serif", 16).into_font(),
            )])?;
        }
        if !self.lines.is_empty() {
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        self.draw_bar(&bar_area, (lo, lo + span))
    }
}

impl ScanMap {
    /// The colour bar: the value range as a strip of the map's colours
    /// over a numbered axis.
    fn draw_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (lo, hi): (f64, f64),
    ) -> Result<(), DrawError> {
        let (w, _) = area.dim_in_pixel();
        let side = (w / 4) as i32;
        let strip = area.margin(4, 4, side, side);
        let mut bar = ChartBuilder::on(&strip)
            .x_label_area_size(40)
            .build_cartesian_2d(lo..hi, 0.0..1.0)?;
        bar.configure_mesh()
            .disable_mesh()
            .y_labels(0)
            .x_labels(6)
            .x_label_formatter(&|v| axis_number(*v))
            .x_label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .x_desc(self.value_label.as_str())
            .draw()?;
        const STEPS: usize = 128;
        let step = (hi - lo) / STEPS as f64;
        bar.draw_series((0..STEPS).map(|k| {
            let a = lo + step * k as f64;
            Rectangle::new(
                [(a, 0.0), (a + step, 1.0)],
                viridis((k as f64 + 0.5) / STEPS as f64).filled(),
            )
        }))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Figure;

    #[test]
    fn a_map_draws_its_cells_and_says_its_data() {
        let cells: Vec<_> = (0..5)
            .flat_map(|i| {
                (0..3).map(move |j| (2.0 + 0.2 * i as f64, 1.0 + 0.2 * j as f64, i as f64))
            })
            .collect();
        let map = ScanMap {
            title: "wind speed".into(),
            arena: (16.0, 4.0),
            cells,
            value_label: "wind speed [m/s]".into(),
            value_range: None,
            source: Some((1.0, 2.0)),
            obstacles: vec![vec![(5.0, 1.0), (6.0, 1.0), (5.5, 2.0)]],
            lines: vec![("centre".into(), vec![(1.0, 2.0), (14.0, 2.5)])],
            show_points: true,
        };
        let (dx, dy) = map.cell_size();
        assert!(
            (dx - 0.2).abs() < 1e-9 && (dy - 0.2).abs() < 1e-9,
            "{dx} {dy}"
        );
        let csv = map.data_csv();
        assert_eq!(csv.lines().count(), 16);
        assert!(csv.starts_with("x_m,y_m,value\n2,1,0\n"));
        let dir = tempfile::tempdir().unwrap();
        let files = map.write(&dir.path().join("map")).unwrap();
        let svg = std::fs::read_to_string(&files[0]).unwrap();
        assert!(svg.contains("wind speed [m/s]") && svg.contains("source"));
        let empty = ScanMap {
            cells: vec![],
            ..map
        };
        assert!(empty.write(&dir.path().join("none")).is_err());
    }
}
