//! What every chart shares: size, colours, tick labels, fitted ranges and
//! the legend.

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use crate::DrawError;

/// Pixel size of a chart that is not drawn to scale.
pub(crate) const SIZE: (u32, u32) = (960, 540);

/// The series colours, in order (matplotlib's first six, which readers of
/// the thesis's figures know).
pub(crate) const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// The colour of the `k`-th series, the palette repeating.
pub(crate) fn series_color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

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

/// A captioned chart on a white `root` with numbered axes, the frame of
/// the line and scatter charts (y tick labels by [`axis_number`]).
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
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 24))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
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
/// that lets the data show through a little.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawError> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(position)
        .draw()?;
    Ok(())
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
