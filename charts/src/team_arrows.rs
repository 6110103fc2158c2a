//! Expected against measured teams (the thesis's Figure 3.28 b): per
//! single-robot configuration and team size, a thin arrow from the single
//! robot's mean distance overhead to the mean Q_N expected of a team whose
//! robots do not interfere, and a thick one from there to the measured
//! team's mean.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::data::{csv_number, csv_row};
use crate::figure::sealed::Draw;
use crate::style::{axis_number, series_color};
use crate::DrawError;

/// Teams against their expectation: one group per single-robot
/// configuration, a slot per team size (the single robot first).
#[derive(Debug, Clone, Default)]
pub struct TeamArrowChart {
    /// The caption.
    pub title: String,
    /// The groups, left to right.
    pub groups: Vec<TeamArrowGroup>,
}

/// One single-robot configuration and its measured teams.
#[derive(Debug, Clone, Default)]
pub struct TeamArrowGroup {
    /// The single-robot configuration's name.
    pub name: String,
    /// Its mean distance overhead (successful runs).
    pub single: f64,
    /// Its measured teams, in the order drawn.
    pub teams: Vec<TeamArrow>,
}

/// One measured team configuration beside its expectation.
#[derive(Debug, Clone, Default)]
pub struct TeamArrow {
    /// The team configuration's name.
    pub team: String,
    /// Robots per team, N.
    pub team_size: u32,
    /// The mean Q_N expected from the single robot's runs.
    pub expected: f64,
    /// The team configuration's measured mean distance overhead.
    pub measured: f64,
}

/// Pixels above the plot for the legend's row.
const LEGEND_PX: u32 = 30;

/// Horizontal distance between a slot's thin and thick arrow, slots.
const ARROW_GAP: f64 = 0.12;

impl TeamArrowChart {
    /// The drawn numbers as CSV: a header, then one row per team.
    pub fn data_csv(&self) -> String {
        let mut out = csv_row(&[
            "single",
            "team",
            "team_size",
            "single_distance_overhead",
            "expected_distance_overhead",
            "measured_distance_overhead",
        ]);
        for g in &self.groups {
            for t in &g.teams {
                out += &csv_row(&[
                    g.name.clone(),
                    t.team.clone(),
                    t.team_size.to_string(),
                    csv_number(Some(g.single)),
                    csv_number(Some(t.expected)),
                    csv_number(Some(t.measured)),
                ]);
            }
        }
        out
    }

    /// The groups that can be drawn (finite numbers, at least one team).
    fn drawable(&self) -> Vec<&TeamArrowGroup> {
        self.groups
            .iter()
            .filter(|g| g.single.is_finite())
            .filter(|g| {
                g.teams
                    .iter()
                    .any(|t| t.expected.is_finite() && t.measured.is_finite())
            })
            .collect()
    }
}

/// Each drawable group's slots: (x of the single robot, x of each team).
fn slots(groups: &[&TeamArrowGroup]) -> Vec<(f64, Vec<f64>)> {
    let mut next = 0.0;
    groups
        .iter()
        .map(|g| {
            let single = next;
            let teams = (1..=g.teams.len()).map(|k| single + k as f64).collect();
            next += g.teams.len() as f64 + 2.0;
            (single, teams)
        })
        .collect()
}

impl Draw for TeamArrowChart {
    fn data_csv(&self) -> String {
        TeamArrowChart::data_csv(self)
    }

    fn check(&self) -> Result<(), &'static str> {
        if self.drawable().is_empty() {
            return Err("no team with both an expected and a measured distance overhead");
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let groups = self.drawable();
        let slots = slots(&groups);
        let last = slots
            .last()
            .map(|(s, t)| t.last().copied().unwrap_or(*s))
            .unwrap_or(0.0);
        let values = groups.iter().flat_map(|g| {
            std::iter::once(g.single).chain(g.teams.iter().flat_map(|t| [t.expected, t.measured]))
        });
        let (lo, hi) = values
            .filter(|v| v.is_finite())
            .fold((1.0f64, 1.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
        let pad = 0.15 * (hi - lo).max(0.05);
        let (y0, y1) = ((lo - 0.3 * pad).min(1.0), hi + pad);
        root.fill(&WHITE)?;
        let area = root.titled(&self.title, ("sans-serif", 22))?;
        let (legend_area, plot_area) = area.split_vertically(LEGEND_PX);
        let mut chart = ChartBuilder::on(&plot_area)
            .margin(12)
            .x_label_area_size(56)
            .y_label_area_size(80)
            .build_cartesian_2d(-0.7..last + 0.7, y0..y1)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("distance overhead d_o")
            .y_label_formatter(&|v| axis_number(*v))
            .draw()?;
        let thin = series_color(0);
        let thick = series_color(1);
        let grey = RGBColor(120, 120, 120);
        let label_font = ("sans-serif", 15).into_font().color(&BLACK);
        let centred = label_font.pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Top,
        ));
        let mut heads: Vec<((f64, f64), (f64, f64), RGBColor, u32)> = Vec::new();
        for (g, (single_x, team_xs)) in groups.iter().zip(&slots) {
            let end = team_xs.last().copied().unwrap_or(*single_x);
            chart.draw_series([PathElement::new(
                vec![(single_x - 0.3, g.single), (end + 0.3, g.single)],
                grey.stroke_width(1),
            )])?;
            chart.draw_series([Circle::new((*single_x, g.single), 5, BLACK.filled())])?;
            for (t, x) in g.teams.iter().zip(team_xs) {
                if !(t.expected.is_finite() && t.measured.is_finite()) {
                    continue;
                }
                let (a, b) = (x - ARROW_GAP, x + ARROW_GAP);
                chart.draw_series([PathElement::new(
                    vec![(a, g.single), (a, t.expected)],
                    thin.stroke_width(1),
                )])?;
                chart.draw_series([PathElement::new(
                    vec![(a, t.expected), (b, t.expected)],
                    grey.stroke_width(1),
                )])?;
                chart.draw_series([PathElement::new(
                    vec![(b, t.expected), (b, t.measured)],
                    thick.stroke_width(4),
                )])?;
                chart.draw_series([Circle::new((a, t.expected), 3, thin.stroke_width(2))])?;
                heads.push(((a, g.single), (a, t.expected), thin, 1));
                heads.push(((b, t.expected), (b, t.measured), thick, 4));
            }
            // The slots' team sizes under the axis, the group's name below.
            let (px, py) = chart.backend_coord(&(*single_x, y0));
            root.draw(&Text::new("1", (px, py + 6), centred.clone()))?;
            for (t, x) in g.teams.iter().zip(team_xs) {
                let (px, py) = chart.backend_coord(&(*x, y0));
                root.draw(&Text::new(
                    t.team_size.to_string(),
                    (px, py + 6),
                    centred.clone(),
                ))?;
            }
            let (px, py) = chart.backend_coord(&((single_x + end) / 2.0, y0));
            root.draw(&Text::new(g.name.clone(), (px, py + 26), centred.clone()))?;
        }
        // Heads in pixels, so that they keep their shape whatever the axes;
        // an arrow too short for its head ends in a dot instead.
        for (tail, tip, color, width) in heads {
            let (t0, t1) = (chart.backend_coord(&tail), chart.backend_coord(&tip));
            let size = 8 + width as i32;
            if (t1.1 - t0.1).abs() < size {
                root.draw(&Circle::new(t1, 2 + width as i32, color.filled()))?;
                continue;
            }
            let down = if t1.1 > t0.1 { 1 } else { -1 };
            let half = 3 + width as i32;
            root.draw(&Polygon::new(
                vec![
                    (t1.0, t1.1),
                    (t1.0 - half, t1.1 - down * size),
                    (t1.0 + half, t1.1 - down * size),
                ],
                color.filled(),
            ))?;
        }
        // The legend in a row above the plot, where it hides no arrow.
        let font = ("sans-serif", 15).into_font().color(&BLACK);
        let (_, legend_h) = legend_area.dim_in_pixel();
        let y = legend_h as i32 / 2;
        let mut x = 90;
        let items: [(&str, RGBColor, u32); 3] = [
            ("single robot: mean d_o", BLACK, 0),
            (
                "thin: to the expected mean Q_N (robots not interfering)",
                thin,
                1,
            ),
            ("thick: on to the measured team", thick, 4),
        ];
        for (text, color, width) in items {
            if width == 0 {
                legend_area.draw(&Circle::new((x + 10, y), 5, color.filled()))?;
            } else {
                legend_area.draw(&PathElement::new(
                    vec![(x, y), (x + 20, y)],
                    color.stroke_width(width),
                ))?;
            }
            legend_area.draw(&Text::new(
                text,
                (x + 28, y),
                font.pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Left,
                    plotters::style::text_anchor::VPos::Center,
                )),
            ))?;
            let (w, _) = legend_area
                .estimate_text_size(text, &font)
                .unwrap_or((8 * text.len() as u32, 15));
            x += 48 + w as i32;
        }
        Ok(())
    }

    /// Wide enough for every slot's labels.
    fn size(&self) -> (u32, u32) {
        let groups = self.drawable();
        let slots: usize = groups.iter().map(|g| g.teams.len() + 2).sum();
        ((60 * slots as u32 + 160).max(960), 540)
    }
}
