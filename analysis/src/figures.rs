//! Charts drawn with plotters, each written as `STEM.svg` and `STEM.png`
//! from one description, so the two always show the same thing.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error("cannot draw {path}: {reason}")]
    Draw { path: PathBuf, reason: String },
    #[error("{path}: nothing to draw ({reason})")]
    Empty { path: PathBuf, reason: String },
}

const SIZE: (u32, u32) = (960, 540);
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// One named line of (x, y) points.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Lines over a common x axis, optionally with a labelled horizontal line
/// (a threshold) and a logarithmic y axis.
#[derive(Debug, Clone)]
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub horizontal_line: Option<(String, f64)>,
    pub log_y: bool,
}

/// Labelled vertical bars (for example a rate per configuration).
#[derive(Debug, Clone)]
pub struct BarChart {
    pub title: String,
    pub y_label: String,
    pub bars: Vec<(String, f64)>,
    /// Interval whiskers, one (lower, upper) per bar (NaN: none); empty: no whiskers.
    pub whiskers: Vec<(f64, f64)>,
    /// The y axis range; `None` fits the bars.
    pub y_range: Option<(f64, f64)>,
}

fn draw_err(path: &Path) -> impl Fn(String) -> FigureError + '_ {
    move |reason| FigureError::Draw {
        path: path.to_path_buf(),
        reason,
    }
}

/// Points and line segments in a plane (for example residual vectors over
/// an image, or errors against a distance).
#[derive(Debug, Clone)]
pub struct ScatterChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub points: Vec<(f64, f64)>,
    /// Segments drawn from their first to their second point.
    pub segments: Vec<((f64, f64), (f64, f64))>,
    /// Fixed axis ranges; `None` fits the data. An image uses (0, width)
    /// and (height, 0) so that v grows downwards.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

impl ScatterChart {
    /// Writes STEM.svg and STEM.png; returns their paths.
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        write_both(self, stem)
    }

    fn ranges(&self) -> Option<((f64, f64), (f64, f64))> {
        let all = || {
            self.points
                .iter()
                .copied()
                .chain(self.segments.iter().flat_map(|(a, b)| [*a, *b]))
        };
        let x = self.x_range.or_else(|| finite_range(all().map(|p| p.0)))?;
        let y = self.y_range.or_else(|| finite_range(all().map(|p| p.1)))?;
        Some((x, y))
    }
}

impl Figure for ScatterChart {
    fn check(&self, stem: &Path) -> Result<(), FigureError> {
        self.ranges().map(|_| ()).ok_or_else(|| FigureError::Empty {
            path: stem.to_path_buf(),
            reason: "no finite points".into(),
        })
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let ((x0, x1), (y0, y1)) = self.ranges().ok_or("no finite points")?;
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .y_label_formatter(&|v| axis_number(*v))
            .draw()
            .map_err(|e| e.to_string())?;
        // Points first: the segments (a fitted curve, residual vectors) are
        // what a dense cloud must not hide.
        chart
            .draw_series(
                self.points
                    .iter()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .map(|p| Circle::new(*p, 2, PALETTE[0].filled())),
            )
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(
                self.segments
                    .iter()
                    .map(|(a, b)| PathElement::new(vec![*a, *b], PALETTE[1].stroke_width(2))),
            )
            .map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// A chart that can draw itself on any plotters backend.
trait Figure {
    /// Checks there is something to draw (before any file is created).
    fn check(&self, stem: &Path) -> Result<(), FigureError>;
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
    /// Pixel size of the figure.
    fn size(&self) -> (u32, u32) {
        SIZE
    }
}

/// Draws `figure` into STEM.svg and STEM.png.
fn write_both(figure: &impl Figure, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
    figure.check(stem)?;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| draw_err(dir)(e.to_string()))?;
    }
    {
        let root = SVGBackend::new(&svg, figure.size()).into_drawing_area();
        figure.draw(&root).map_err(draw_err(&svg))?;
        root.present().map_err(|e| draw_err(&svg)(e.to_string()))?;
    }
    {
        let root = BitMapBackend::new(&png, figure.size()).into_drawing_area();
        figure.draw(&root).map_err(draw_err(&png))?;
        root.present().map_err(|e| draw_err(&png)(e.to_string()))?;
    }
    Ok(vec![svg, png])
}

/// Axis numbers short enough to read: scientific beyond 1e5 and below 1e-3.
fn axis_number(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:.1e}")
    } else {
        // Six decimals, trailing zeros dropped: tick values are sums of
        // binary fractions (0.18000000000000002), not what a reader wants.
        let text = format!("{v:.6}");
        let text = text.trim_end_matches('0').trim_end_matches('.');
        if text == "-0" {
            "0".into()
        } else {
            text.into()
        }
    }
}

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    (lo <= hi).then(|| {
        if lo == hi {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        }
    })
}

impl LineChart {
    /// Writes STEM.svg and STEM.png; returns their paths.
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        write_both(self, stem)
    }

    fn keep(&self, v: f64) -> bool {
        v.is_finite() && (!self.log_y || v > 0.0)
    }

    fn ranges(&self) -> Result<((f64, f64), (f64, f64)), &'static str> {
        let xs = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .chain(self.horizontal_line.iter().map(|h| h.1))
            .filter(|&v| self.keep(v));
        let x = finite_range(xs).ok_or("no finite x")?;
        let y = finite_range(ys).ok_or(if self.log_y {
            "no positive y for a log axis"
        } else {
            "no finite y"
        })?;
        Ok((x, y))
    }
}

impl Figure for LineChart {
    fn check(&self, stem: &Path) -> Result<(), FigureError> {
        self.ranges()
            .map(|_| ())
            .map_err(|reason| FigureError::Empty {
                path: stem.to_path_buf(),
                reason: reason.into(),
            })
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let ((x0, x1), (y0, y1)) = self.ranges()?;
        macro_rules! draw_with {
            ($y_axis:expr) => {{
                root.fill(&WHITE).map_err(|e| e.to_string())?;
                let mut chart = ChartBuilder::on(root)
                    .caption(&self.title, ("sans-serif", 24))
                    .margin(12)
                    .x_label_area_size(44)
                    .y_label_area_size(80)
                    .build_cartesian_2d(x0..x1, $y_axis)
                    .map_err(|e| e.to_string())?;
                chart
                    .configure_mesh()
                    .x_desc(&self.x_label)
                    .y_desc(&self.y_label)
                    .y_label_formatter(&|v| axis_number(*v))
                    .draw()
                    .map_err(|e| e.to_string())?;
                for (k, s) in self.series.iter().enumerate() {
                    let color = PALETTE[k % PALETTE.len()];
                    chart
                        .draw_series(LineSeries::new(
                            s.points
                                .iter()
                                .copied()
                                .filter(|p| p.0.is_finite() && self.keep(p.1)),
                            color.stroke_width(2),
                        ))
                        .map_err(|e| e.to_string())?
                        .label(&s.name)
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                        });
                }
                if let Some((name, y)) = &self.horizontal_line {
                    chart
                        .draw_series(LineSeries::new([(x0, *y), (x1, *y)], BLACK.stroke_width(1)))
                        .map_err(|e| e.to_string())?
                        .label(name)
                        .legend(|(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1))
                        });
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|e| e.to_string())?;
                Ok(())
            }};
        }
        if self.log_y {
            draw_with!((y0..y1 * 1.5).log_scale())
        } else {
            let pad = (y1 - y0) * 0.05;
            draw_with!((y0 - pad)..(y1 + pad))
        }
    }
}

impl BarChart {
    /// Writes STEM.svg and STEM.png; returns their paths.
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        write_both(self, stem)
    }
}

impl Figure for BarChart {
    fn check(&self, stem: &Path) -> Result<(), FigureError> {
        if self.bars.is_empty() {
            return Err(FigureError::Empty {
                path: stem.to_path_buf(),
                reason: "no bars".into(),
            });
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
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
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(16 + 8 * longest as u32)
            .y_label_area_size(70)
            .build_cartesian_2d((0..n - 1).into_segmented(), y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            // The bar names are drawn below, reading downwards from the
            // axis (plotters centres rotated tick labels on the tick).
            .x_label_formatter(&|_| String::new())
            .y_desc(&self.y_label)
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(self.bars.iter().enumerate().map(|(i, (_, v))| {
                let mut bar = Rectangle::new(
                    [
                        (SegmentValue::Exact(i), y0.max(0.0)),
                        (SegmentValue::Exact(i + 1), *v),
                    ],
                    PALETTE[0].filled(),
                );
                bar.set_margin(0, 0, 6, 6);
                bar
            }))
            .map_err(|e| e.to_string())?;
        for (i, (lo, hi)) in self.whiskers.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite()) {
                continue;
            }
            let mid = SegmentValue::CenterOf(i);
            let style = BLACK.stroke_width(2);
            chart
                .draw_series([PathElement::new(
                    vec![(mid.clone(), *lo), (mid.clone(), *hi)],
                    style,
                )])
                .map_err(|e| e.to_string())?;
            for y in [*lo, *hi] {
                chart
                    .draw_series([Circle::new((mid.clone(), y), 3, BLACK.filled())])
                    .map_err(|e| e.to_string())?;
            }
        }
        let style = TextStyle::from(("sans-serif", 13).into_font())
            .transform(FontTransform::Rotate90)
            .color(&BLACK);
        for (i, (name, _)) in self.bars.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(SegmentValue::CenterOf(i), y0));
            // Rotated a quarter turn clockwise, the text runs down from its
            // anchor, its height to the left of it.
            root.draw(&Text::new(name.clone(), (x + 6, y + 6), style.clone()))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

/// Box plots with Tukey whiskers computed here: the box is the quartiles
/// (type 7), the whiskers reach the most extreme data within 1.5 IQR of
/// the box, and points beyond are drawn as outliers. (plotters' own box
/// plot puts the whiskers at the fences, beyond the data.)
#[derive(Debug, Clone)]
pub struct BoxPlot {
    pub title: String,
    pub y_label: String,
    pub groups: Vec<(String, Vec<f64>)>,
    /// The axis starts here unless a value is lower (1 for distance
    /// overheads, whose scale starts at the straight path).
    pub y_floor: Option<f64>,
}

/// The five numbers and outliers of one box.
#[derive(Debug, Clone, PartialEq)]
pub struct TukeyBox {
    pub q1: f64,
    pub median: f64,
    pub q3: f64,
    pub whisker_low: f64,
    pub whisker_high: f64,
    pub outliers: Vec<f64>,
}

impl TukeyBox {
    pub fn of(values: &[f64]) -> Option<TukeyBox> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| crate::stats::quantile_sorted(&v, p);
        let (q1, median, q3) = (q(0.25), q(0.5), q(0.75));
        let iqr = q3 - q1;
        let (lo_fence, hi_fence) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
        let inside: Vec<f64> = v
            .iter()
            .copied()
            .filter(|x| *x >= lo_fence && *x <= hi_fence)
            .collect();
        Some(TukeyBox {
            q1,
            median,
            q3,
            whisker_low: inside.first().copied().unwrap_or(q1),
            whisker_high: inside.last().copied().unwrap_or(q3),
            outliers: v
                .iter()
                .copied()
                .filter(|x| *x < lo_fence || *x > hi_fence)
                .collect(),
        })
    }
}

impl BoxPlot {
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        write_both(self, stem)
    }
}

impl Figure for BoxPlot {
    fn check(&self, stem: &Path) -> Result<(), FigureError> {
        if self.groups.iter().all(|g| TukeyBox::of(&g.1).is_none()) {
            return Err(FigureError::Empty {
                path: stem.to_path_buf(),
                reason: "no finite values".into(),
            });
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let n = self.groups.len();
        let (lo, hi) = finite_range(self.groups.iter().flat_map(|g| g.1.iter().copied()))
            .ok_or("no finite values")?;
        let pad = (hi - lo) * 0.05;
        let bottom = match self.y_floor {
            Some(floor) if floor <= lo => floor,
            _ => lo - pad,
        };
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(12)
            .x_label_area_size(90)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..n as f64, bottom..(hi + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(&self.y_label)
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, (name, values)) in self.groups.iter().enumerate() {
            let Some(b) = TukeyBox::of(values) else {
                continue;
            };
            let c = i as f64 + 0.5;
            let style = PALETTE[0].stroke_width(2);
            let draw = |e: PathElement<(f64, f64)>| e;
            chart
                .draw_series([Rectangle::new([(c - 0.3, b.q1), (c + 0.3, b.q3)], style)])
                .map_err(|e| e.to_string())?;
            chart
                .draw_series([
                    draw(PathElement::new(
                        vec![(c - 0.3, b.median), (c + 0.3, b.median)],
                        PALETTE[1].stroke_width(3),
                    )),
                    draw(PathElement::new(
                        vec![(c, b.q3), (c, b.whisker_high)],
                        style,
                    )),
                    draw(PathElement::new(vec![(c, b.q1), (c, b.whisker_low)], style)),
                    draw(PathElement::new(
                        vec![(c - 0.15, b.whisker_high), (c + 0.15, b.whisker_high)],
                        style,
                    )),
                    draw(PathElement::new(
                        vec![(c - 0.15, b.whisker_low), (c + 0.15, b.whisker_low)],
                        style,
                    )),
                ])
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(
                    b.outliers
                        .iter()
                        .map(|y| Cross::new((c, *y), 4, PALETTE[1].stroke_width(2))),
                )
                .map_err(|e| e.to_string())?;
            chart
                .draw_series([Text::new(
                    name.clone(),
                    (c - 0.3, lo - pad * 0.5),
                    ("sans-serif", 13),
                )])
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

/// Robot paths over the arena, each point shaded by a value in [0, 1]
/// (odor concentration), with the source disc.
#[derive(Debug, Clone)]
pub struct TrajectoryChart {
    pub title: String,
    /// The whole arena, length (x) and width (y), metres: drawn in equal
    /// aspect with its walls.
    pub arena: (f64, f64),
    pub source: (f64, f64, f64),
    pub paths: Vec<Vec<(f64, f64, f64)>>,
}

impl TrajectoryChart {
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        write_both(self, stem)
    }
}

/// A figure `width` pixels wide whose plot area shows about `extent`
/// (metres) at the same scale both ways, given its label areas and caption
/// (the ranges are then fitted exactly by [`equal_aspect_ranges`]).
/// The label areas of the equal-aspect figures, pixels: y labels, x labels.
const FLOOR_LABELS: (u32, u32) = (60, 44);

/// `x` and `y` widened (about their centres) so that the plot area of a
/// chart on an `area` of this many pixels (12 px margins, [`FLOOR_LABELS`])
/// has the same metres per pixel both ways.
fn equal_aspect_ranges(
    area: (u32, u32),
    x: (f64, f64),
    y: (f64, f64),
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let plot_w = area.0.saturating_sub(24 + FLOOR_LABELS.0).max(1) as f64;
    let plot_h = area.1.saturating_sub(24 + FLOOR_LABELS.1).max(1) as f64;
    let per_px = ((x.1 - x.0) / plot_w).max((y.1 - y.0) / plot_h);
    let widen = |(a, b): (f64, f64), px: f64| {
        let half = (per_px * px - (b - a)) / 2.0;
        (a - half)..(b + half)
    };
    (widen(x, plot_w), widen(y, plot_h))
}

fn equal_aspect_size(width: u32, extent: (f64, f64), y_label: u32, x_label: u32) -> (u32, u32) {
    let margins = 2 * 12;
    let plot_w = (width - y_label - margins) as f64;
    (
        width,
        (plot_w * extent.1 / extent.0) as u32 + x_label + margins + 40,
    )
}

impl Figure for TrajectoryChart {
    fn check(&self, stem: &Path) -> Result<(), FigureError> {
        if self.paths.iter().all(|p| p.is_empty()) || !(self.arena.0 > 0.0 && self.arena.1 > 0.0) {
            return Err(FigureError::Empty {
                path: stem.to_path_buf(),
                reason: "no paths".into(),
            });
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        let m = FLOOR_MARGIN_M;
        equal_aspect_size(
            1600,
            (self.arena.0 + 2.0 * m, self.arena.1 + 2.0 * m),
            60,
            44,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let m = FLOOR_MARGIN_M;
        let (w, h) = self.arena;
        let area = root
            .titled(&self.title, ("sans-serif", 24))
            .map_err(|e| e.to_string())?;
        let (xr, yr) = equal_aspect_ranges(area.dim_in_pixel(), (-m, w + m), (-m, h + m));
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(FLOOR_LABELS.1)
            .y_label_area_size(FLOOR_LABELS.0)
            .build_cartesian_2d(xr, yr)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("x [m] (the wind blows towards x = 0)")
            .y_desc("y [m]")
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series([PathElement::new(
                vec![(0.0, 0.0), (w, 0.0), (w, h), (0.0, h), (0.0, 0.0)],
                BLACK.stroke_width(2),
            )])
            .map_err(|e| e.to_string())?;
        for path in &self.paths {
            chart
                .draw_series(path.iter().map(|&(x, y, s)| {
                    let s = if s.is_finite() {
                        s.clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    // Grey (no odor) to red (most).
                    let color = RGBColor(
                        (120.0 + 135.0 * s) as u8,
                        (120.0 * (1.0 - s)) as u8,
                        (120.0 * (1.0 - s)) as u8,
                    );
                    Circle::new((x, y), 1, color.filled())
                }))
                .map_err(|e| e.to_string())?;
        }
        let (sx, sy, r) = self.source;
        chart
            .draw_series([PathElement::new(
                (0..=72)
                    .map(|k| {
                        let a = k as f64 / 72.0 * std::f64::consts::TAU;
                        (sx + r * a.cos(), sy + r * a.sin())
                    })
                    .collect::<Vec<_>>(),
                BLACK.stroke_width(2),
            )])
            .map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// Densities as histograms, overlaid: each series a stepped outline over
/// a light fill, bins (lower, upper, density).
#[derive(Debug, Clone)]
pub struct HistogramChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<(String, Vec<(f64, f64, f64)>)>,
    /// The x axis starts here unless a bin is lower (1 for distance
    /// overheads).
    pub x_floor: Option<f64>,
}

impl HistogramChart {
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        write_both(self, stem)
    }
}

impl Figure for HistogramChart {
    fn check(&self, stem: &Path) -> Result<(), FigureError> {
        if self.series.iter().all(|s| s.1.is_empty()) {
            return Err(FigureError::Empty {
                path: stem.to_path_buf(),
                reason: "no bins".into(),
            });
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let bins = || self.series.iter().flat_map(|s| s.1.iter());
        let (lo, hi) = finite_range(bins().flat_map(|b| [b.0, b.1])).ok_or("no finite bins")?;
        let top = bins()
            .map(|b| b.2)
            .filter(|d| d.is_finite())
            .fold(0.0f64, f64::max);
        let left = match self.x_floor {
            Some(floor) if floor <= lo => floor,
            _ => lo,
        };
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(left..hi.max(left + 1e-9), 0.0..(top * 1.08).max(1e-9))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&|v| axis_number(*v))
            .y_label_formatter(&|v| axis_number(*v))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, (name, bins)) in self.series.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(
                    bins.iter().map(|&(a, b, d)| {
                        Rectangle::new([(a, 0.0), (b, d)], color.mix(0.18).filled())
                    }),
                )
                .map_err(|e| e.to_string())?;
            // The outline as steps: up, across and down each bin.
            let mut outline = Vec::with_capacity(3 * bins.len() + 1);
            for &(a, b, d) in bins {
                outline.extend([(a, 0.0), (a, d), (b, d), (b, 0.0)]);
            }
            chart
                .draw_series([PathElement::new(outline, color.stroke_width(2))])
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// A floor plan in equal aspect: paths (for example a rose pattern's
/// circles), labelled outlines (cameras' fields of view) and marks
/// (reference points).
#[derive(Debug, Clone)]
pub struct FloorPlan {
    pub title: String,
    /// Floor width (x) and depth (y), metres.
    pub floor: (f64, f64),
    pub paths: Vec<Vec<(f64, f64)>>,
    pub outlines: Vec<(String, Vec<(f64, f64)>)>,
    pub marks: Vec<(f64, f64)>,
}

/// Margin around the floor in a floor plan, metres.
const FLOOR_MARGIN_M: f64 = 0.5;

impl FloorPlan {
    /// Writes STEM.svg and STEM.png; returns their paths.
    pub fn write(&self, stem: &Path) -> Result<Vec<PathBuf>, FigureError> {
        write_both(self, stem)
    }
}

impl Figure for FloorPlan {
    fn check(&self, stem: &Path) -> Result<(), FigureError> {
        if !(self.floor.0 > 0.0 && self.floor.1 > 0.0) || self.paths.iter().all(|p| p.is_empty()) {
            return Err(FigureError::Empty {
                path: stem.to_path_buf(),
                reason: "no floor or no paths".into(),
            });
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        let m = FLOOR_MARGIN_M;
        equal_aspect_size(
            1600,
            (self.floor.0 + 2.0 * m, self.floor.1 + 2.0 * m),
            60,
            44,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let m = FLOOR_MARGIN_M;
        let area = root
            .titled(&self.title, ("sans-serif", 24))
            .map_err(|e| e.to_string())?;
        let (xr, yr) = equal_aspect_ranges(
            area.dim_in_pixel(),
            (-m, self.floor.0 + m),
            (-m, self.floor.1 + m),
        );
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(FLOOR_LABELS.1)
            .y_label_area_size(FLOOR_LABELS.0)
            .build_cartesian_2d(xr, yr)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .draw()
            .map_err(|e| e.to_string())?;
        let (w, h) = self.floor;
        chart
            .draw_series([PathElement::new(
                vec![(0.0, 0.0), (w, 0.0), (w, h), (0.0, h), (0.0, 0.0)],
                BLACK.stroke_width(2),
            )])
            .map_err(|e| e.to_string())?;
        for path in &self.paths {
            chart
                .draw_series([PathElement::new(
                    path.clone(),
                    RGBColor(120, 120, 120).stroke_width(1),
                )])
                .map_err(|e| e.to_string())?;
        }
        for (i, (label, outline)) in self.outlines.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let mut closed = outline.clone();
            if let Some(first) = outline.first() {
                closed.push(*first);
            }
            chart
                .draw_series([PathElement::new(closed, color.stroke_width(2))])
                .map_err(|e| e.to_string())?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .draw_series(
                self.marks
                    .iter()
                    .map(|&p| Cross::new(p, 8, BLACK.stroke_width(3))),
            )
            .map_err(|e| e.to_string())?;
        if !self.outlines.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::axis_number;

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(axis_number(0.1 + 0.08), "0.18");
        assert_eq!(axis_number(2.0), "2");
        assert_eq!(axis_number(-12.5), "-12.5");
        assert_eq!(axis_number(0.0), "0");
        assert_eq!(axis_number(2.5e-4), "2.5e-4");
        assert_eq!(axis_number(123456.0), "1.2e5");
    }
}
