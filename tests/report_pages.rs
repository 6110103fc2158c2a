//! The report pages as a reader and a journal see them, on the shipped
//! figure-3-8, formation and obstacles-figure-3-22 sweeps with a few runs
//! each (the last two with a category panel): in headless
//! Chromium every figure fits the page (none wider than it, no sideways
//! scrolling, at a desktop's and at a narrow window's width) and renders;
//! no two labels of any figure overlap or leave the figure (each figure's
//! text laid out with the font's metrics by usvg, independently of the
//! drawing code); and `analyze --figures` writes PDF figures that
//! poppler's `pdfinfo` opens at print size with every font embedded
//! (`pdffonts`).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

mod common;
use common::{ok_json, s, simulate};

/// The shipped sweep `name` with `runs` runs per configuration (each
/// ended after `time_limit_s`, given), simulated into `dir/runs`.
fn simulated(name: &str, runs: usize, time_limit_s: Option<f64>, dir: &Path) -> PathBuf {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("sim/sweeps")
        .join(name);
    let text = std::fs::read_to_string(shipped).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("runs_per_configuration"))
        .unwrap()
        .to_string();
    let mut text = text.replace(&line, &format!("runs_per_configuration = {runs}"));
    if let Some(limit) = time_limit_s {
        text = text
            .lines()
            .map(|l| {
                if l.starts_with("time_limit_s") {
                    format!("time_limit_s = {limit:?}")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
    }
    let sweep = dir.join(name);
    std::fs::write(&sweep, text).unwrap();
    let out = dir.join("runs");
    simulate(&sweep, &out);
    out
}

/// `plumelab analyze RUNS EXTRA...` with few resamples (the figures are
/// what is checked here, not the intervals).
fn analyze(runs: &Path, extra: &[&str]) {
    let mut args = vec![
        "analyze",
        s(runs),
        "--resamples",
        "199",
        "--team-samples",
        "2000",
        "--json",
    ];
    args.extend_from_slice(extra);
    ok_json(&args);
}

/// Whether `tool` is installed; if not, says why the check is skipped,
/// which it may be only because `make test` (what `.ci/run` runs)
/// installs `package`.
fn installed(tool: &str, package: &str) -> bool {
    let found = Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        let makefile =
            std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Makefile"))
                .unwrap();
        let listed = makefile
            .lines()
            .any(|l| l.starts_with("TEST_PACKAGES") && l.split_whitespace().any(|p| p == package));
        assert!(
            listed,
            "{tool} is missing and the Makefile's TEST_PACKAGES does not install {package}"
        );
        eprintln!("skipped: {tool} is not installed here; `make test` installs it (apt-get install {package})");
    }
    found
}

fn chromium() -> Option<&'static str> {
    common::chromium::find_chromium().or_else(|| {
        installed("chromium", "chromium");
        None
    })
}

/// Measures, once the page has loaded, the page's width, how wide its
/// content is (wider: it scrolls sideways) and each figure's box, into a
/// `<pre id="layout">` the dumped DOM carries.
const MEASURE: &str = "<script>window.addEventListener('load',function(){\
var d=document.documentElement,out={page:d.clientWidth,content:d.scrollWidth,figures:[]};\
document.querySelectorAll('figure.figure').forEach(function(f){var r=f.firstElementChild.getBoundingClientRect();\
out.figures.push({id:f.id,left:r.left,right:r.right,width:r.width,height:r.height})});\
var p=document.createElement('pre');p.id='layout';p.textContent=JSON.stringify(out);document.body.appendChild(p)});</script>";

/// The report `out/report.html` in headless Chromium at `width` pixels:
/// every figure rendered and inside the page, nothing scrolling sideways,
/// no console message. Returns how many figures it has.
fn fits_the_page(browser: &str, out: &Path, width: u32) -> usize {
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    // Beside the report, so that its links resolve alike.
    let measured = out.join("report-measured.html");
    std::fs::write(
        &measured,
        page.replace("</body>", &format!("{MEASURE}</body>")),
    )
    .unwrap();
    let profile = tempfile::tempdir().unwrap();
    let run = Command::new(browser)
        .args([
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-logging=stderr",
            "--v=0",
            "--hide-scrollbars",
            "--virtual-time-budget=10000",
            &format!("--window-size={width},1000"),
            &format!("--user-data-dir={}", profile.path().display()),
            "--dump-dom",
            &format!("file://{}", measured.display()),
        ])
        .output()
        .expect("chromium runs");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let console: Vec<&str> = stderr.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(
        console.is_empty(),
        "{}: console: {console:?}",
        out.display()
    );
    let dom = String::from_utf8_lossy(&run.stdout);
    let rendered = dom
        .split("data-figures-rendered=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .expect("the report's figure check ran");
    let (n, total) = rendered.split_once(" of ").unwrap();
    assert_eq!(n, total, "{}: {rendered} figures rendered", out.display());
    let layout = dom
        .split("<pre id=\"layout\">")
        .nth(1)
        .and_then(|r| r.split("</pre>").next())
        .expect("the page was measured");
    let layout: serde_json::Value = serde_json::from_str(&layout.replace("&amp;", "&")).unwrap();
    let page_px = layout["page"].as_f64().unwrap();
    assert!(
        layout["content"].as_f64().unwrap() <= page_px,
        "{} at {width} px: the page scrolls sideways: {layout}",
        out.display()
    );
    let figures = layout["figures"].as_array().unwrap();
    for f in figures {
        let (left, right, w, h) = (
            f["left"].as_f64().unwrap(),
            f["right"].as_f64().unwrap(),
            f["width"].as_f64().unwrap(),
            f["height"].as_f64().unwrap(),
        );
        assert!(
            w > 0.0 && h > 0.0 && left >= 0.0 && right <= page_px + 0.5,
            "{} at {width} px: figure {} is not within the page ({page_px} px): {f}",
            out.display(),
            f["id"]
        );
    }
    // Each figure as wide as the page's column: none left at its own size.
    let widths: Vec<f64> = figures
        .iter()
        .map(|f| f["width"].as_f64().unwrap())
        .collect();
    assert!(
        widths.iter().all(|w| (w - widths[0]).abs() < 1.0),
        "{widths:?}"
    );
    figures.len()
}

/// A text of a figure and its box, in the SVG's pixels.
#[derive(Debug)]
struct Label {
    text: String,
    x: (f32, f32),
    y: (f32, f32),
}

/// Every text of the SVG `file`, laid out with the font's metrics (usvg
/// with the system's fonts, DejaVu Sans for sans-serif, as the figures
/// are drawn), and the figure's size.
fn labels(file: &Path, fonts: &Arc<usvg::fontdb::Database>) -> (Vec<Label>, (f32, f32)) {
    let mut options = usvg::Options::default();
    options.fontdb = fonts.clone();
    let tree = usvg::Tree::from_str(&std::fs::read_to_string(file).unwrap(), &options).unwrap();
    fn walk(group: &usvg::Group, out: &mut Vec<Label>) {
        for node in group.children() {
            match node {
                usvg::Node::Group(g) => walk(g, out),
                usvg::Node::Text(t) => {
                    let b = t.abs_bounding_box();
                    out.push(Label {
                        text: t.chunks().iter().map(|c| c.text()).collect(),
                        x: (b.left(), b.right()),
                        y: (b.top(), b.bottom()),
                    });
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(tree.root(), &mut out);
    (out, (tree.size().width(), tree.size().height()))
}

/// The system's fonts, DejaVu Sans for sans-serif, as the figures are
/// drawn.
fn fonts() -> Arc<usvg::fontdb::Database> {
    let mut db = usvg::fontdb::Database::new();
    db.load_system_fonts();
    db.set_sans_serif_family("DejaVu Sans");
    Arc::new(db)
}

/// What is wrong with the labels of the SVG `svg`: two texts that overlap
/// (by more than a pixel each way), a text that leaves the figure.
fn label_problems(svg: &Path, fonts: &Arc<usvg::fontdb::Database>) -> Vec<String> {
    let (labels, (w, h)) = labels(svg, fonts);
    let name = svg.file_name().unwrap().to_string_lossy();
    let mut problems = Vec::new();
    for l in &labels {
        if !(l.x.0 >= -1.0 && l.x.1 <= w + 1.0 && l.y.0 >= -1.0 && l.y.1 <= h + 1.0) {
            problems.push(format!(
                "{name}: '{}' leaves the {w} x {h} figure: {l:?}",
                l.text
            ));
        }
    }
    for (i, a) in labels.iter().enumerate() {
        for b in &labels[i + 1..] {
            let across = a.x.1.min(b.x.1) - a.x.0.max(b.x.0);
            let down = a.y.1.min(b.y.1) - a.y.0.max(b.y.0);
            if across > 1.0 && down > 1.0 {
                problems.push(format!(
                    "{name}: '{}' and '{}' overlap: {a:?} {b:?}",
                    a.text, b.text
                ));
            }
        }
    }
    problems
}

/// No two texts of any figure in `figures` overlap, and none leaves its
/// figure; returns how many figures.
fn labels_are_apart(figures: &Path) -> usize {
    let fonts = fonts();
    let mut svgs: Vec<PathBuf> = std::fs::read_dir(figures)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    svgs.sort();
    for svg in &svgs {
        let (labels, _) = labels(svg, &fonts);
        assert!(labels.len() >= 3, "{}: {labels:?}", svg.display());
        assert!(
            labels.iter().all(|l| l.x.1 > l.x.0 && l.y.1 > l.y.0),
            "{}: a text without extent (no font?): {labels:?}",
            svg.display()
        );
        let problems = label_problems(svg, &fonts);
        assert!(problems.is_empty(), "{problems:#?}");
    }
    svgs.len()
}

#[test]
fn the_label_check_finds_overlapping_and_cut_labels() {
    // Text as plotters writes it: the first two share a place, the third
    // runs past the right edge, the fourth stands apart.
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("crowded.svg");
    let text = |x: u32, y: u32, t: &str| {
        format!("<text x=\"{x}\" y=\"{y}\" dy=\"0.76em\" text-anchor=\"start\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"21\" fill=\"#000000\">\n{t}\n</text>\n")
    };
    std::fs::write(
        &svg,
        format!(
            "<svg width=\"300\" height=\"200\" viewBox=\"0 0 300 200\" xmlns=\"http://www.w3.org/2000/svg\">\n{}{}{}{}</svg>\n",
            text(10, 10, "D-dgap-0.05"),
            text(60, 15, "D-dgap-0.10"),
            text(250, 100, "F-sigma-0.80"),
            text(10, 150, "apart"),
        ),
    )
    .unwrap();
    let problems = label_problems(&svg, &fonts());
    assert_eq!(problems.len(), 2, "{problems:#?}");
    assert!(
        problems[0].contains("'F-sigma-0.80' leaves"),
        "{problems:#?}"
    );
    assert!(
        problems[1].contains("'D-dgap-0.05' and 'D-dgap-0.10' overlap"),
        "{problems:#?}"
    );
}

/// What `tool ARGS` printed; it must succeed.
fn output_of(tool: &str, args: &[&str]) -> String {
    let out = Command::new(tool).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{tool} {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The report of `sweep` (a few runs per configuration): the figures
/// `stems` drawn, every figure fits the page at two widths, and no
/// figure's labels overlap.
fn report_is_printable(sweep: &str, runs: usize, time_limit_s: Option<f64>, stems: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let runs = simulated(sweep, runs, time_limit_s, dir.path());
    let out = dir.path().join("report");
    analyze(&runs, &["--out", s(&out)]);
    let drawn = labels_are_apart(&out.join("figures"));
    assert!(drawn >= 4, "{sweep}: {drawn} figures");
    // Each figure's data beside it, linked from the page.
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    for stem in stems {
        assert!(out.join(format!("figures/{stem}.csv")).is_file(), "{stem}");
        assert!(
            page.contains(&format!("href=\"figures/{stem}.csv\"")),
            "{stem}"
        );
    }
    if let Some(browser) = chromium() {
        for width in [1280, 720] {
            let shown = fits_the_page(browser, &out, width);
            assert_eq!(shown, drawn, "{sweep}: every figure on the page");
        }
    }
}

/// Figures every report of runs with successes has.
const SOME_FIGURES: &[&str] = &["distance-overhead", "success-rate", "trajectories"];

#[test]
fn the_figure_3_8_report_fits_the_page_and_no_labels_overlap() {
    report_is_printable("figure-3-8.toml", 2, None, SOME_FIGURES);
}

#[test]
fn the_formation_report_fits_the_page_and_no_labels_overlap() {
    report_is_printable(
        "formation.toml",
        3,
        None,
        &[SOME_FIGURES, &["categories-formation-start"]].concat(),
    );
}

#[test]
fn the_obstacle_report_with_its_category_panel_fits_the_page_and_no_labels_overlap() {
    // Obstacles A and B and none, two betas each: the category panel's
    // long obstacle names wrapped under their groups (short runs: the
    // layout does not depend on success; without one, no d_o figure).
    report_is_printable(
        "obstacles-figure-3-22.toml",
        2,
        Some(120.0),
        &["success-rate", "trajectories", "categories-obstacles"],
    );
}

#[test]
fn figures_for_a_manuscript_are_pdfs_at_print_size_with_their_fonts_embedded() {
    let dir = tempfile::tempdir().unwrap();
    let runs = simulated("formation.toml", 2, None, dir.path());
    let figures = dir.path().join("manuscript");
    analyze(&runs, &["--figures", s(&figures), "--format", "pdf,png"]);
    let mut names: Vec<String> = std::fs::read_dir(&figures)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    // The figure set alone: no report, no tables, no SVG (not asked for);
    // each figure as PDF and PNG beside its data.
    assert!(
        !names
            .iter()
            .any(|n| n.ends_with(".svg") || n.ends_with(".html")),
        "{names:?}"
    );
    for stem in [
        "distance-overhead",
        "success-rate",
        "trajectories",
        // By formation start (left, middle, right).
        "categories-formation-start",
    ] {
        for ext in ["pdf", "png", "csv"] {
            assert!(
                names.contains(&format!("{stem}.{ext}")),
                "{stem}.{ext}: {names:?}"
            );
        }
    }
    let pdf = figures.join("success-rate.pdf");
    assert!(std::fs::read(&pdf).unwrap().starts_with(b"%PDF-"));
    if !installed("pdfinfo", "poppler-utils") || !installed("pdffonts", "poppler-utils") {
        return;
    }
    // A column figure prints 8.5 cm wide: 240 pt.
    let info = output_of("pdfinfo", &[s(&pdf)]);
    let size = info
        .lines()
        .find_map(|l| l.strip_prefix("Page size:"))
        .unwrap_or_else(|| panic!("{info}"));
    let width: f64 = size.split_whitespace().next().unwrap().parse().unwrap();
    assert!((width - 240.0).abs() < 1.0, "{info}");
    // Every font the figure uses is embedded.
    for stem in ["success-rate", "trajectories"] {
        let fonts = output_of("pdffonts", &[s(&figures.join(format!("{stem}.pdf")))]);
        let rows: Vec<&str> = fonts.lines().skip(2).collect();
        assert!(!rows.is_empty(), "{stem}: no font: {fonts}");
        for row in rows {
            // name type [encoding] emb sub uni object ID: emb is the
            // fifth column from the end.
            let columns: Vec<&str> = row.split_whitespace().collect();
            assert_eq!(
                columns[columns.len() - 5],
                "yes",
                "{stem}: not embedded: {fonts}"
            );
        }
    }
}
