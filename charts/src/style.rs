//! The journal style every chart shares: print size and fonts, the
//! colour-blind-safe palette, the axes (major grid only), titles and
//! category names wrapped onto lines, tick labels, fitted ranges and the
//! legend.
//!
//! # Print size
//!
//! A figure is drawn at [`PX_PER_PT`] pixels per printed point (216 dpi):
//! one [`COLUMN_WIDTH_PX`] wide prints 8.5 cm wide (a journal's single
//! column, 240 pt), one [`PAGE_WIDTH_PX`] wide 17.8 cm (the full page, as
//! the 16 m arena needs). Font sizes are given in printed points
//! ([`TICK_PT`] and up, none below 7 pt) and turned into pixels by
//! [`font`]: a figure printed at its width therefore has text of those
//! sizes, and the PDF ([`crate::svg_to_pdf`]) is written at that size.
//! A chart of many categories is a full-page one
//! ([`category_chart_size`]).

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::DrawError;

/// Pixels per printed point: 3 px/pt is 216 dpi, sharp enough in print for
/// the PNG and a whole number of pixels per font size.
pub(crate) const PX_PER_PT: f64 = 3.0;

/// Width of a single-column figure: 720 px = 240 pt = 8.47 cm printed.
pub(crate) const COLUMN_WIDTH_PX: u32 = 720;

/// Width of a full-page figure (two columns): 1512 px = 504 pt = 17.8 cm.
pub(crate) const PAGE_WIDTH_PX: u32 = 1512;

/// Pixel size of a chart that is not drawn to scale: a single column, 3:4
/// (8.5 x 6.35 cm printed).
pub(crate) const SIZE: (u32, u32) = (COLUMN_WIDTH_PX, 540);

/// Most categories (bars, boxes) a single-column chart holds; more make a
/// full-page chart ([`category_chart_size`]).
const COLUMN_CATEGORIES: usize = 12;

/// Pixel size of a chart of `n` categories: a single column, or the full
/// page's width for more than [`COLUMN_CATEGORIES`] (a sweep's 27
/// configurations), so that each keeps room for its name.
pub(crate) fn category_chart_size(n: usize) -> (u32, u32) {
    if n > COLUMN_CATEGORIES {
        (PAGE_WIDTH_PX, 600)
    } else {
        SIZE
    }
}

/// The one font of every figure (PNG, SVG and PDF alike): DejaVu Sans,
/// Debian's `fonts-dejavu-core` (the Makefile installs it). SVG files name
/// `sans-serif` after it for viewers without it.
pub(crate) const FONT_FAMILY: &str = "DejaVu Sans";

/// Tick labels, legend entries and category names, printed points (the
/// 7 pt journals ask as the least).
pub(crate) const TICK_PT: f64 = 7.0;
/// Axis descriptions, printed points.
pub(crate) const LABEL_PT: f64 = 7.5;
/// Titles, printed points.
pub(crate) const TITLE_PT: f64 = 8.0;

/// The font at `pt` printed points. plotters' font size is 1.24 em (its
/// SVG writes `font-size` = size / 1.24, its bitmap text scales so too),
/// so the em of the text drawn is `pt` points at print size.
pub(crate) fn font(pt: f64) -> TextStyle<'static> {
    TextStyle::from((FONT_FAMILY, pt * PX_PER_PT * 1.24).into_font()).color(&BLACK)
}

/// Height of one line of text at `pt` points, pixels (1.25 em: the
/// font's ascent and descent, 1.17 em for DejaVu Sans, and a little air).
pub(crate) fn line_px(pt: f64) -> u32 {
    (pt * PX_PER_PT * 1.25).ceil() as u32
}

/// The Okabe-Ito palette (Okabe and Ito 2008, "Color universal design"),
/// told apart with every common colour-vision deficiency, in the order
/// series take it: blue, orange, bluish green, vermillion, reddish purple,
/// sky blue, yellow, black.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
];

/// The colour of the `k`-th series, the palette repeating.
pub(crate) fn series_color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// The major grid's lines: light grey, behind the data.
const GRID: RGBColor = RGBColor(221, 221, 221);

/// Ticks on each axis at most (plotters picks round values).
const TICKS: usize = 6;

/// Chart margins, pixels: the right one holds half of the last x tick
/// label, which is centred on the plot's edge.
const MARGIN_PX: (u32, u32, u32, u32) = (8, 30, 8, 8); // top, right, bottom, left

/// Pixels between a tick label and the axis description beside it.
const GAP_PX: u32 = 10;

/// Axis numbers short enough to read: scientific beyond 1e5 and below 1e-3.
pub(crate) fn axis_number(v: f64) -> String {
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

/// The range of the finite `values`, widened to a unit around a single
/// value (plotters cannot draw an empty range); `None` without any.
pub(crate) fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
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

/// Width and height of `text` in `style` on `area`, pixels, from the
/// font's metrics.
pub(crate) fn text_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
) -> Result<(u32, u32), DrawError> {
    Ok(area.estimate_text_size(text, style)?)
}

/// `text` broken into lines no wider than `width` pixels, breaking after a
/// space, `-`, `_`, `/` or `,` (a space at a break is dropped); and
/// whether every line fits (a piece without a break wider than `width`
/// stands alone on its line, too wide).
pub(crate) fn wrap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    width: u32,
) -> Result<(Vec<String>, bool), DrawError> {
    let mut pieces: Vec<&str> = Vec::new();
    let mut start = 0;
    for (i, c) in text.char_indices() {
        if matches!(c, ' ' | '-' | '_' | '/' | ',') {
            let end = i + c.len_utf8();
            pieces.push(&text[start..end]);
            start = end;
        }
    }
    if start < text.len() {
        pieces.push(&text[start..]);
    }
    let mut lines: Vec<String> = Vec::new();
    let mut fits = true;
    let mut line = String::new();
    for piece in pieces {
        let candidate = format!("{line}{piece}");
        if line.is_empty() || text_size(area, candidate.trim_end(), style)?.0 <= width {
            line = candidate;
        } else {
            lines.push(line.trim_end().to_string());
            line = piece.to_string();
        }
        if text_size(area, line.trim_end(), style)?.0 > width {
            fits = false;
        }
    }
    if !line.trim().is_empty() || lines.is_empty() {
        lines.push(line.trim_end().to_string());
    }
    Ok((lines, fits))
}

/// Draws `title` centred at the top of `root`, wrapped onto as many lines
/// as it needs, and returns the area below it.
pub(crate) fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, DrawError> {
    let style = font(TITLE_PT).pos(Pos::new(HPos::Center, VPos::Top));
    let (w, _) = root.dim_in_pixel();
    let (lines, _) = wrap(root, title, &style, w.saturating_sub(2 * MARGIN_PX.1))?;
    let line = line_px(TITLE_PT);
    let top = MARGIN_PX.0;
    for (k, text) in lines.iter().enumerate() {
        root.draw(&Text::new(
            text.clone(),
            ((w / 2) as i32, (top + k as u32 * line) as i32),
            style.clone(),
        ))?;
    }
    let used = top + lines.len() as u32 * line;
    Ok(root.split_vertically(used).1)
}

/// The journal style on a chart's mesh: major grid lines only (no minor
/// ones between them), light grey behind the data, black axes, at most
/// [`TICKS`] ticks per axis, tick labels and axis descriptions at their
/// print sizes.
pub(crate) fn journal_mesh<'a, 'b, 'm, X, Y, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged,
    Y: Ranged,
    DB: DrawingBackend,
{
    // No minor lines: transparent ones are not drawn (a light-line count
    // of 0 hangs plotters on a segmented axis).
    mesh.light_line_style(TRANSPARENT)
        .bold_line_style(GRID.stroke_width(1))
        .axis_style(BLACK.stroke_width(1))
        .x_labels(TICKS)
        .y_labels(TICKS)
        .label_style(font(TICK_PT))
        .axis_desc_style(font(LABEL_PT))
}

/// Width of the y label area, pixels, for the tick labels `ticks` (as
/// they will be written) and an axis description beside them.
pub(crate) fn y_label_area<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ticks: impl Iterator<Item = String>,
) -> Result<u32, DrawError> {
    let style = font(TICK_PT);
    let mut widest = 0;
    for t in ticks {
        widest = widest.max(text_size(area, &t, &style)?.0);
    }
    // Tick mark and its gap (plotters: twice the 5 px tick), the labels,
    // a gap, then the description's line.
    Ok(10 + widest + GAP_PX + line_px(LABEL_PT))
}

/// Height of the x label area, pixels, for one line of tick labels and an
/// axis description below them.
pub(crate) fn x_label_area() -> u32 {
    10 + line_px(TICK_PT) + GAP_PX / 2 + line_px(LABEL_PT)
}

/// The tick labels the mesh will write on `range` (at most [`TICKS`]).
pub(crate) fn tick_labels<R: Ranged<ValueType = f64>>(
    range: &R,
    format: impl Fn(f64) -> String,
) -> Vec<String> {
    range.key_points(TICKS).into_iter().map(format).collect()
}

/// Width of the plot area of a chart on `area` (built by
/// [`chart_builder`]) with a y label area `y_area` pixels wide.
pub(crate) fn plot_width<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, y_area: u32) -> u32 {
    area.dim_in_pixel()
        .0
        .saturating_sub(y_area + MARGIN_PX.1 + MARGIN_PX.3)
        .max(1)
}

/// The frame of a chart of `n` categories (bars, boxes) over the y range
/// `y`: `root` filled white and titled. Returns the area below the title,
/// the y label area's width and each category's slot width, pixels.
pub(crate) fn category_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    (y0, y1): (f64, f64),
    n: usize,
) -> Result<(DrawingArea<DB, Shift>, u32, f64), DrawError> {
    root.fill(&WHITE)?;
    let area = titled(root, title)?;
    let ticks = tick_labels(&RangedCoordf64::from(y0..y1), axis_number);
    let y_area = y_label_area(&area, ticks.into_iter())?;
    let slot = plot_width(&area, y_area) as f64 / n.max(1) as f64;
    Ok((area, y_area, slot))
}

/// A chart builder on `area` with the style's margins and label areas.
pub(crate) fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x_area: u32,
    y_area: u32,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(MARGIN_PX.0)
        .margin_right(MARGIN_PX.1)
        .margin_bottom(MARGIN_PX.2)
        .margin_left(MARGIN_PX.3)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area);
    builder
}

/// A titled chart on a white `root` with numbered axes in the journal
/// style, the frame of the line and scatter charts (tick labels by
/// [`axis_number`]).
pub(crate) fn plain_chart<'c, DB, Y>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    (x_label, y_label): (&str, &str),
    x: std::ops::Range<f64>,
    y: Y,
) -> Result<ChartContext<'c, DB, Cartesian2d<RangedCoordf64, Y::CoordDescType>>, DrawError>
where
    DB: DrawingBackend,
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    root.fill(&WHITE)?;
    let area = titled(root, title)?;
    let y: Y::CoordDescType = y.into();
    let y_area = y_label_area(&area, tick_labels(&y, axis_number).into_iter())?;
    let mut chart = chart_builder(&area, x_label_area(), y_area).build_cartesian_2d(x, y)?;
    journal_mesh(&mut chart.configure_mesh())
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| axis_number(*v))
        .y_label_formatter(&|v| axis_number(*v))
        .draw()?;
    Ok(chart)
}

/// A legend entry's mark: a short line in the series' style.
pub(crate) fn legend_line(
    color: RGBColor,
    width: u32,
) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width))
}

/// Draws the legend of the labelled series at `position`, on a white box
/// that lets the data show through a little, its text at the tick labels'
/// size.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawError> {
    chart
        .configure_series_labels()
        .label_font(font(TICK_PT))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()?;
    Ok(())
}

/// Most lines a category name is wrapped onto before the names are turned
/// instead.
const NAME_LINES: usize = 3;

/// Category names under a chart's x axis (bars, boxes), laid out once for
/// their slots: each written horizontally, wrapped onto at most
/// [`NAME_LINES`] lines that fit its slot, or, where one name does not fit
/// so, every name turned a quarter turn (reading upwards, ending at the
/// axis) so that the names of one chart read alike.
pub(crate) struct CategoryNames {
    /// Each name's lines (one line each when turned).
    lines: Vec<Vec<String>>,
    /// Turned a quarter turn.
    turned: bool,
    /// The height they take below the axis, pixels.
    height: u32,
}

impl CategoryNames {
    /// Lays out `names` for slots `slot_px` pixels wide on `area`.
    pub(crate) fn layout<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        names: &[String],
        slot_px: f64,
    ) -> Result<CategoryNames, DrawError> {
        let style = font(TICK_PT);
        // A little air between neighbours.
        let width = (slot_px * 0.92).max(1.0) as u32;
        let mut lines = Vec::with_capacity(names.len());
        let mut horizontal = true;
        for name in names {
            let (wrapped, fits) = wrap(area, name, &style, width)?;
            horizontal &= fits && wrapped.len() <= NAME_LINES;
            lines.push(wrapped);
        }
        if horizontal {
            let most = lines.iter().map(Vec::len).max().unwrap_or(1) as u32;
            return Ok(CategoryNames {
                lines,
                turned: false,
                height: 8 + most * line_px(TICK_PT),
            });
        }
        let mut longest = 0;
        for name in names {
            longest = longest.max(text_size(area, name, &style)?.0);
        }
        Ok(CategoryNames {
            lines: names.iter().map(|n| vec![n.clone()]).collect(),
            turned: true,
            height: 8 + longest + 4,
        })
    }

    /// The height of the x label area they need, pixels.
    pub(crate) fn height(&self) -> u32 {
        self.height
    }

    /// Draws the names on `root` below the axis points `anchors` (the
    /// slots' centres on the x axis, in `root`'s pixels).
    pub(crate) fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        anchors: impl Iterator<Item = (i32, i32)>,
    ) -> Result<(), DrawError> {
        let line = line_px(TICK_PT) as i32;
        for (lines, (x, y)) in self.lines.iter().zip(anchors) {
            if self.turned {
                let style = font(TICK_PT)
                    .transform(FontTransform::Rotate270)
                    .pos(Pos::new(HPos::Right, VPos::Center));
                root.draw(&Text::new(lines[0].clone(), (x, y + 8), style))?;
                continue;
            }
            let style = font(TICK_PT).pos(Pos::new(HPos::Center, VPos::Top));
            for (k, text) in lines.iter().enumerate() {
                root.draw(&Text::new(
                    text.clone(),
                    (x, y + 8 + k as i32 * line),
                    style.clone(),
                ))?;
            }
        }
        Ok(())
    }
}

/// Viridis (matplotlib's default map: perceptually uniform, readable in
/// grey and by colour-blind readers), eight stops.
pub(crate) const VIRIDIS: [(u8, u8, u8); 8] = [
    (68, 1, 84),
    (70, 50, 127),
    (54, 92, 141),
    (39, 127, 143),
    (31, 162, 136),
    (74, 194, 110),
    (160, 219, 57),
    (254, 232, 37),
];

/// The colour of `t` in [0, 1] (clamped) on [`VIRIDIS`].
pub(crate) fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let scaled = t * (VIRIDIS.len() - 1) as f64;
    let k = (scaled.floor() as usize).min(VIRIDIS.len() - 2);
    let f = scaled - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(254, 232, 37));
        assert_eq!(viridis(2.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        // Half way between the 4th and 5th stops.
        assert_eq!(viridis(3.5 / 7.0), RGBColor(35, 145, 140));
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(axis_number(0.1 + 0.08), "0.18");
        assert_eq!(axis_number(2.0), "2");
        assert_eq!(axis_number(-12.5), "-12.5");
        assert_eq!(axis_number(0.0), "0");
        assert_eq!(axis_number(2.5e-4), "2.5e-4");
        assert_eq!(axis_number(123456.0), "1.2e5");
    }

    #[test]
    fn text_is_readable_at_print_size() {
        // 8.5 cm = 240.9 pt; a column figure printed that wide has
        // COLUMN_WIDTH_PX / 240.9 px per point.
        let px_per_pt = COLUMN_WIDTH_PX as f64 / (85.0 / 25.4 * 72.0);
        assert!((px_per_pt - PX_PER_PT).abs() / PX_PER_PT < 0.01);
        let page = PAGE_WIDTH_PX as f64 / (178.0 / 25.4 * 72.0);
        assert!((page - PX_PER_PT).abs() / PX_PER_PT < 0.01);
        for pt in [TICK_PT, LABEL_PT, TITLE_PT] {
            // The em plotters draws, in printed points.
            let size = font(pt).font.get_size();
            assert!(size / 1.24 / px_per_pt >= 7.0, "{pt} pt");
        }
    }

    #[test]
    fn the_palette_is_okabe_ito() {
        assert_eq!(series_color(0), RGBColor(0, 114, 178));
        assert_eq!(series_color(1), RGBColor(230, 159, 0));
        assert_eq!(series_color(8), series_color(0));
    }
}
