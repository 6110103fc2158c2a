//! Configurations that differ by a category (the obstacle, its handling,
//! the algorithm), not a number: d_o with its interval and the success
//! rate side by side in one panel, the configurations in groups of one
//! category each with the group's mean d_o across them (the thesis's
//! Figures 3.22-3.24).

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::data::{Csv, Field};
use crate::figure::sealed::Draw;
use crate::style::{
    axis_number, category_chart_size, chart_builder, font, journal_mesh, line_px, plot_width,
    text_size, tick_labels, titled, wrap, y_label_area, CategoryNames, LABEL_PT, TICK_PT,
};
use crate::sweep::{overhead_range, whisker};
use crate::{ConfigurationResult, DrawError, MeanInterval};

/// Configurations grouped by a category, each drawn as two bars in one
/// panel: its mean d_o with the interval (left axis) and its success rate
/// with the interval (grey, right axis, 0 to 1). A group's mean d_o is a
/// line on its interval's band across the group's bars; groups are
/// parted by a thin line, their names written below the configurations'.
///
/// A configuration whose [`ConfigurationResult::distance_overhead`] is
/// `None` has no d_o bar: a grey cross on the floor marks it, with
/// [`CategoryPanelChart::left_out`] in the legend.
#[derive(Debug, Clone, Default)]
pub struct CategoryPanelChart {
    /// The caption.
    pub title: String,
    /// The groups, in the order drawn (left to right).
    pub groups: Vec<CategoryGroup>,
    /// The legend's words for a configuration whose d_o is left out.
    pub left_out: String,
}

/// One group: the configurations of one category.
#[derive(Debug, Clone, Default)]
pub struct CategoryGroup {
    /// The category, written below the group (wrapped onto lines).
    pub name: String,
    /// Its configurations, drawn in this order.
    pub configurations: Vec<ConfigurationResult>,
    /// The mean d_o across the group with its interval; `None`: not drawn.
    pub group_mean: Option<MeanInterval>,
}

/// The d_o bars' colour: the palette's blue.
const D_O: RGBColor = RGBColor(0, 114, 178);
/// The success-rate bars' colour: grey, as the thesis draws them.
const SUCCESS: RGBColor = RGBColor(175, 175, 175);
/// The group mean's line and band: the palette's vermillion.
const GROUP: RGBColor = RGBColor(213, 94, 0);
/// The left-out marks' colour.
const LEFT_OUT: RGBColor = RGBColor(110, 110, 110);
/// Where in its slot (0 to 1) each bar of a configuration starts and ends.
const D_O_BAR: (f64, f64) = (0.1, 0.49);
const SUCCESS_BAR: (f64, f64) = (0.51, 0.9);

/// One legend entry's mark.
#[derive(Clone, Copy)]
enum Mark {
    Bar(RGBColor),
    Band,
    Cross,
}

impl CategoryPanelChart {
    fn configurations(&self) -> impl Iterator<Item = &ConfigurationResult> {
        self.groups.iter().flat_map(|g| g.configurations.iter())
    }

    /// The numbers the figure draws, as CSV: a header, then one
    /// `configuration` row per configuration and one `group_mean` row per
    /// drawn group mean (runs and successes summed over the group).
    pub fn data_csv(&self) -> String {
        let mut csv = Csv::new(&[
            "kind",
            "group",
            "configuration",
            "runs",
            "successes",
            "success_rate",
            "success_lower",
            "success_upper",
            "distance_overhead_mean",
            "distance_overhead_lower",
            "distance_overhead_upper",
            "distance_overhead_drawn",
        ]);
        let interval = |d: Option<MeanInterval>| {
            d.map_or([Field::Empty, Field::Empty, Field::Empty], |d| {
                [
                    Field::Number(d.mean),
                    Field::Number(d.lower),
                    Field::Number(d.upper),
                ]
            })
        };
        for g in &self.groups {
            for c in &g.configurations {
                let (lo, hi) = c.success_interval.unwrap_or((f64::NAN, f64::NAN));
                csv.row(
                    [
                        Field::Text("configuration"),
                        Field::Text(&g.name),
                        Field::Text(&c.configuration),
                        Field::Whole(c.runs),
                        Field::Whole(c.successes),
                        Field::Number(c.success_rate),
                        Field::Number(lo),
                        Field::Number(hi),
                    ]
                    .into_iter()
                    .chain(interval(c.distance_overhead))
                    .chain([Field::Text(bool_text(c.distance_overhead.is_some()))]),
                );
            }
            if let Some(m) = g.group_mean {
                let sum = |f: fn(&ConfigurationResult) -> usize| {
                    g.configurations.iter().map(f).sum::<usize>()
                };
                csv.row(
                    [
                        Field::Text("group_mean"),
                        Field::Text(&g.name),
                        Field::Empty,
                        Field::Whole(sum(|c| c.runs)),
                        Field::Whole(sum(|c| c.successes)),
                        Field::Empty,
                        Field::Empty,
                        Field::Empty,
                    ]
                    .into_iter()
                    .chain(interval(Some(m)))
                    .chain([Field::Text("true")]),
                );
            }
        }
        csv.finish()
    }

    /// The legend's entries: the two bars, the group mean and the
    /// left-out mark where drawn.
    fn legend(&self) -> Vec<(Mark, String)> {
        let mut entries = vec![
            (Mark::Bar(D_O), "mean d_o (interval)".to_string()),
            (
                Mark::Bar(SUCCESS),
                "success rate (interval, right axis)".to_string(),
            ),
        ];
        if self.groups.iter().any(|g| g.group_mean.is_some()) {
            entries.push((Mark::Band, "group mean d_o (interval)".to_string()));
        }
        if !self.left_out.is_empty() && self.configurations().any(|c| c.distance_overhead.is_none())
        {
            entries.push((Mark::Cross, self.left_out.clone()));
        }
        entries
    }
}

fn bool_text(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// Draws `entries` in rows across the top of `area`; returns the area
/// below them.
fn draw_legend_rows<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(Mark, String)],
) -> Result<DrawingArea<DB, Shift>, DrawError> {
    let style = font(TICK_PT).pos(Pos::new(HPos::Left, VPos::Center));
    let (width, _) = area.dim_in_pixel();
    let line = line_px(TICK_PT) as i32;
    let (mark, gap, space) = (24, 8, 28);
    let (left, right) = (12, width as i32 - 12);
    let (mut x, mut row) = (left, 0);
    for (m, text) in entries {
        let w = mark + gap + text_size(area, text, &style)?.0 as i32;
        if x > left && x + w > right {
            x = left;
            row += 1;
        }
        let y = 4 + row * line + line / 2;
        match m {
            Mark::Bar(color) => {
                area.draw(&Rectangle::new(
                    [(x, y - 8), (x + mark, y + 8)],
                    color.filled(),
                ))?;
            }
            Mark::Band => {
                area.draw(&Rectangle::new(
                    [(x, y - 7), (x + mark, y + 7)],
                    GROUP.mix(0.2).filled(),
                ))?;
                area.draw(&PathElement::new(
                    vec![(x, y), (x + mark, y)],
                    GROUP.stroke_width(3),
                ))?;
            }
            Mark::Cross => {
                area.draw(&Cross::new((x + mark / 2, y), 6, LEFT_OUT.stroke_width(2)))?;
            }
        }
        area.draw(&Text::new(text.clone(), (x + mark + gap, y), style.clone()))?;
        x += w + space;
    }
    let used = (4 + (row + 1) * line + 6) as u32;
    Ok(area.split_vertically(used).1)
}

const NOTHING: &str = "no configurations";

impl Draw for CategoryPanelChart {
    fn data_csv(&self) -> String {
        CategoryPanelChart::data_csv(self)
    }

    fn check(&self) -> Result<(), &'static str> {
        if self.configurations().next().is_none() {
            return Err(NOTHING);
        }
        Ok(())
    }

    fn size(&self) -> (u32, u32) {
        category_chart_size(self.configurations().count())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let n = self.configurations().count();
        if n == 0 {
            return Err(NOTHING.into());
        }
        root.fill(&WHITE)?;
        let area = titled(root, &self.title)?;
        let area = draw_legend_rows(&area, &self.legend())?;
        let (d0, d1) = overhead_range(
            self.configurations()
                .filter_map(|c| c.distance_overhead)
                .chain(self.groups.iter().filter_map(|g| g.group_mean)),
        );
        let (s0, s1) = (0.0, 1.05);
        let y_area = y_label_area(
            &area,
            tick_labels(&RangedCoordf64::from(d0..d1), axis_number).into_iter(),
        )?;
        let right_area = y_label_area(
            &area,
            tick_labels(&RangedCoordf64::from(s0..s1), axis_number).into_iter(),
        )?;
        let slot = plot_width(&area, y_area).saturating_sub(right_area).max(1) as f64 / n as f64;
        let names: Vec<String> = self
            .configurations()
            .map(|c| c.configuration.clone())
            .collect();
        let names = CategoryNames::layout(&area, &names, slot)?;
        // Each group's name wrapped onto lines as wide as its bars.
        let group_style = font(TICK_PT).pos(Pos::new(HPos::Center, VPos::Top));
        let mut group_lines = Vec::with_capacity(self.groups.len());
        for g in &self.groups {
            let width = (slot * g.configurations.len() as f64 * 0.94).max(1.0) as u32;
            group_lines.push(wrap(&area, &g.name, &group_style, width)?.0);
        }
        let most = group_lines.iter().map(Vec::len).max().unwrap_or(1) as u32;
        let x_area = names.height() + 6 + most * line_px(TICK_PT) + 4;
        let mut builder = chart_builder(&area, x_area, y_area);
        builder.right_y_label_area_size(right_area);
        let mut chart = builder
            .build_cartesian_2d(0.0..n as f64, d0..d1)?
            .set_secondary_coord(0.0..n as f64, s0..s1);
        journal_mesh(&mut chart.configure_mesh())
            .disable_x_mesh()
            .x_labels(0)
            .x_label_formatter(&|_| String::new())
            .y_label_formatter(&|v| axis_number(*v))
            .y_desc("d_o of successful runs")
            .draw()?;
        chart
            .configure_secondary_axes()
            .axis_style(BLACK.stroke_width(1))
            .label_style(font(TICK_PT))
            .axis_desc_style(font(LABEL_PT))
            .x_labels(0)
            .y_labels(6)
            .y_label_formatter(&|v| {
                // Ticks above 1 are room for the whiskers, not rates.
                if *v <= 1.0 + 1e-9 {
                    axis_number(*v)
                } else {
                    String::new()
                }
            })
            .y_desc("success rate")
            .draw()?;

        // The groups' bands under the bars, their parting lines.
        let mut start = 0usize;
        let spans: Vec<(usize, usize)> = self
            .groups
            .iter()
            .map(|g| {
                let span = (start, start + g.configurations.len());
                start = span.1;
                span
            })
            .collect();
        for ((a, b), g) in spans.iter().zip(&self.groups) {
            if *a > 0 {
                chart.draw_series([PathElement::new(
                    vec![(*a as f64, d0), (*a as f64, d1)],
                    RGBColor(150, 150, 150).stroke_width(1),
                )])?;
            }
            if let Some(m) = g.group_mean {
                if m.lower.is_finite() && m.upper.is_finite() && b > a {
                    chart.draw_series([Rectangle::new(
                        [(*a as f64 + 0.04, m.lower), (*b as f64 - 0.04, m.upper)],
                        GROUP.mix(0.2).filled(),
                    )])?;
                }
            }
        }
        // Whiskers black, their caps a sixth of a bar across.
        let (cap, whisker_style) = (0.06, BLACK.stroke_width(2));
        let finite = |(lo, hi): (f64, f64)| lo.is_finite() && hi.is_finite();
        for (i, c) in self.configurations().enumerate() {
            let x = i as f64;
            if let Some(d) = c.distance_overhead {
                chart.draw_series([Rectangle::new(
                    [(x + D_O_BAR.0, d0), (x + D_O_BAR.1, d.mean)],
                    D_O.filled(),
                )])?;
                if finite((d.lower, d.upper)) {
                    chart.draw_series([PathElement::new(
                        whisker(x + (D_O_BAR.0 + D_O_BAR.1) / 2.0, (d.lower, d.upper), cap),
                        whisker_style,
                    )])?;
                }
            } else {
                chart.draw_series([Cross::new(
                    (x + (D_O_BAR.0 + D_O_BAR.1) / 2.0, d0 + 0.03 * (d1 - d0)),
                    6,
                    LEFT_OUT.stroke_width(2),
                )])?;
            }
            chart.draw_secondary_series([Rectangle::new(
                [(x + SUCCESS_BAR.0, s0), (x + SUCCESS_BAR.1, c.success_rate)],
                SUCCESS.filled(),
            )])?;
            if let Some(interval) = c.success_interval.filter(|i| finite(*i)) {
                chart.draw_secondary_series([PathElement::new(
                    whisker(x + (SUCCESS_BAR.0 + SUCCESS_BAR.1) / 2.0, interval, cap),
                    whisker_style,
                )])?;
            }
        }
        // The group means over the bars.
        for ((a, b), g) in spans.iter().zip(&self.groups) {
            if let Some(m) = g.group_mean.filter(|m| m.mean.is_finite()) {
                chart.draw_series([PathElement::new(
                    vec![(*a as f64 + 0.04, m.mean), (*b as f64 - 0.04, m.mean)],
                    GROUP.stroke_width(3),
                )])?;
            }
        }

        // The configurations' names below the axis, the groups' below them.
        let base = root.get_base_pixel();
        let at = |x: f64| {
            let (px, py) = chart.backend_coord(&(x, d0));
            (px - base.0, py - base.1)
        };
        names.draw(root, (0..n).map(|i| at(i as f64 + 0.5)))?;
        let line = line_px(TICK_PT) as i32;
        for ((a, b), lines) in spans.iter().zip(&group_lines) {
            let (x, y) = at((*a + *b) as f64 / 2.0);
            let top = y + names.height() as i32 + 6;
            for (k, text) in lines.iter().enumerate() {
                root.draw(&Text::new(
                    text.clone(),
                    (x, top + k as i32 * line),
                    group_style.clone(),
                ))?;
            }
        }
        Ok(())
    }
}
