//! The rose pattern end to end: `sim rose` drives a synthetic pattern under
//! the lab's six cameras, `calib rose` reconstructs it and calibrates every
//! camera. The accuracy is recomputed here from the written files against
//! the truth, apart from `calib rose`'s own figures.

use std::path::Path;

use calib::tsai::{from_swistrack_xml, CalibrationFile};
use serde_json::Value;

mod common;
use common::{fails, ok_json, s};

/// Rows of a CSV with a header, as numbers.
fn csv(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
        .collect()
}

/// The true position at t, linear between the truth's samples.
fn truth_at(truth: &[Vec<f64>], t: f64) -> Option<(f64, f64)> {
    let i = truth.iter().position(|r| r[0] >= t)?;
    if i == 0 {
        return (truth[0][0] == t).then(|| (truth[0][1], truth[0][2]));
    }
    let (a, b) = (&truth[i - 1], &truth[i]);
    let w = (t - a[0]) / (b[0] - a[0]);
    Some((a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])))
}

fn simulate(dir: &Path, seed: &str) -> Value {
    ok_json(&["sim", "rose", "--out", s(dir), "--seed", seed, "--json"])
}

/// `calib rose --json` of the pattern in `rose` into `out`, with `extra` flags.
fn calibrate(rose: &Path, out: &Path, extra: &[&str]) -> Value {
    let manifest = rose.join("rose.toml");
    let mut args = vec![
        "calib",
        "rose",
        "--session",
        s(&manifest),
        "--out",
        s(out),
        "--json",
    ];
    args.extend_from_slice(extra);
    ok_json(&args)
}

#[test]
fn a_synthetic_pattern_calibrates_the_six_cameras_to_centimetres() {
    let tmp = tempfile::tempdir().unwrap();
    let (rose, out) = (tmp.path().join("rose"), tmp.path().join("out"));
    let sim = simulate(&rose, "3");
    let truth_csv = rose.join("truth.csv");
    let summary = ok_json(&[
        "calib",
        "rose",
        "--session",
        s(&rose.join("rose.toml")),
        "--out",
        s(&out),
        "--truth",
        s(&truth_csv),
        "--json",
    ]);
    assert_eq!(summary["circles"], 52);
    assert_eq!(summary["references"], 3);
    assert!(summary["crossings"].as_u64().unwrap() > 300, "{summary}");
    assert!(summary["residual_rms_m"].as_f64().unwrap() < 0.01);

    // Global and local errors, recomputed from reconstruction.csv (searching
    // the truth linearly: a separate, simple computation).
    let truth = csv(&truth_csv);
    let rec = csv(&out.join("reconstruction.csv"));
    let mut j = 0;
    let mut pairs = Vec::new();
    for r in &rec {
        while j + 1 < truth.len() && truth[j + 1][0] < r[0] {
            j += 1;
        }
        let (a, b) = (&truth[j], &truth[(j + 1).min(truth.len() - 1)]);
        let w = if b[0] > a[0] {
            (r[0] - a[0]) / (b[0] - a[0])
        } else {
            0.0
        };
        pairs.push((
            (r[2], r[3]),
            (a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])),
        ));
    }
    let errors: Vec<f64> = pairs
        .iter()
        .map(|(p, t)| (p.0 - t.0).hypot(p.1 - t.1))
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let max = errors.iter().copied().fold(0.0, f64::max);
    assert!(mean <= 0.01, "global error mean {mean} m (thesis: 5 cm)");
    assert!((mean - summary["global_error_mean_m"].as_f64().unwrap()).abs() < 1e-4);
    assert!((max - summary["global_error_max_m"].as_f64().unwrap()).abs() < 1e-4);
    let sub: Vec<_> = pairs.iter().step_by(25).collect();
    let (mut sum, mut n) = (0.0, 0);
    for (i, (pi, ti)) in sub.iter().enumerate() {
        for (pj, tj) in &sub[i + 1..] {
            let d = (ti.0 - tj.0).hypot(ti.1 - tj.1);
            if d < 0.5 {
                sum += ((pi.0 - pj.0).hypot(pi.1 - pj.1) - d).abs();
                n += 1;
            }
        }
    }
    let local = sum / n as f64;
    assert!(
        n > 10_000 && local <= 0.01,
        "local error {local} m over {n} pairs (thesis: 2 cm)"
    );

    // Every camera's calibration against the true positions of its track.
    let cameras = summary["cameras"].as_array().unwrap();
    assert_eq!(cameras.len(), 6);
    for cam in cameras {
        let name = cam["name"].as_str().unwrap();
        assert!(cam["points"].as_u64().unwrap() > 2000, "{cam}");
        for key in [
            "mean_world_error_m",
            "max_world_error_m",
            "rms_reprojection_px",
        ] {
            assert!(cam[key].as_f64().unwrap() > 0.0, "{name}: {key}");
        }
        let file = CalibrationFile::read(&out.join(format!("{name}.toml"))).unwrap();
        let camera = file.camera();
        let worst = csv(&rose.join(format!("{name}.csv")))
            .iter()
            .filter_map(|r| {
                let t = truth_at(&truth, r[0])?;
                let w = camera.image_to_world(r[1], r[2], 0.1).unwrap();
                Some((w.0 - t.0).hypot(w.1 - t.1))
            })
            .fold(0.0, f64::max);
        assert!(
            worst < 0.03,
            "{name}: max world error {worst} m against the truth (thesis: 8 cm)"
        );
        // SwisTrack's XML maps as the TOML does (on the floor plane).
        let xml = std::fs::read_to_string(out.join(format!("{name}.xml"))).unwrap();
        let swistrack = from_swistrack_xml(&xml, Path::new("x"), 1024, 768).unwrap();
        let (a, b) = (
            camera.image_to_world(100.0, 700.0, 0.0).unwrap(),
            swistrack.image_to_world(100.0, 700.0, 0.0).unwrap(),
        );
        assert!((a.0 - b.0).hypot(a.1 - b.1) < 1e-6);
        let points = std::fs::read_to_string(out.join(format!("{name}.points"))).unwrap();
        assert_eq!(
            points
                .lines()
                .filter(|l| !l.starts_with('#') && !l.starts_with('x'))
                .count() as u64,
            cam["points"].as_u64().unwrap()
        );
    }
    assert!(out.join("pattern.png").exists() && out.join("pattern.svg").exists());

    // The odometry calibration: the robot's true wheels, which nobody told the solver.
    let (est, truth_f) = (
        &summary["odometry_calibration"],
        &sim["true_odometry_factors"],
    );
    let e_true = truth_f["imbalance"].as_f64().unwrap();
    let e = est["imbalance"].as_f64().unwrap();
    assert!(
        (e - e_true).abs() < 0.1 * e_true,
        "imbalance {e}, true {e_true}"
    );
    assert!((est["scale"].as_f64().unwrap() - truth_f["scale"].as_f64().unwrap()).abs() < 5e-4);

    // The same recording and seed give the same files.
    let again = tmp.path().join("again");
    calibrate(&rose, &again, &[]);
    for f in ["reconstruction.csv", "cam1.toml", "cam4.points", "cam6.xml"] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(again.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn rigid_placements_leave_the_circles_bent_and_joint_refinement_keeps_the_accuracy() {
    let tmp = tempfile::tempdir().unwrap();
    let rose = tmp.path().join("rose");
    simulate(&rose, "5");
    let manifest = rose.join("rose.toml");
    let truth = rose.join("truth.csv");
    let rigid = ok_json(&[
        "calib",
        "rose",
        "--session",
        s(&manifest),
        "--out",
        s(&tmp.path().join("rigid")),
        "--truth",
        s(&truth),
        "--rigid",
        "--json",
    ]);
    let joint = ok_json(&[
        "calib",
        "rose",
        "--session",
        s(&manifest),
        "--out",
        s(&tmp.path().join("joint")),
        "--truth",
        s(&truth),
        "--joint",
        "--json",
    ]);
    let rigid_mean = rigid["global_error_mean_m"].as_f64().unwrap();
    let joint_mean = joint["global_error_mean_m"].as_f64().unwrap();
    assert!(rigid_mean > 0.015, "rigid placements: {rigid_mean} m");
    assert!(
        joint_mean <= 0.01 && joint["local_error_mean_m"].as_f64().unwrap() <= 0.01,
        "{joint}"
    );
    assert!(
        joint["joint"]["overlap_pairs"].as_u64().unwrap() > 1000,
        "{joint}"
    );
    for cam in joint["cameras"].as_array().unwrap() {
        assert!(
            cam["against_truth"]["max_world_error_m"].as_f64().unwrap() < 0.03,
            "{cam}"
        );
    }
}

#[test]
fn bad_rose_recordings_are_refused_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let rose = tmp.path().join("rose");
    simulate(&rose, "1");
    let manifest = rose.join("rose.toml");
    let out = tmp.path().join("out");
    let missing = tmp.path().join("nothing.toml");
    let e = fails(&["calib", "rose", "--session", s(&missing), "--out", s(&out)]);
    assert!(e.contains("nothing.toml"), "{e}");
    // A sample outside the image.
    let track = std::fs::read_to_string(rose.join("cam2.csv")).unwrap();
    let mut lines: Vec<&str> = track.lines().collect();
    let bad = format!("{},2000.0,10.0", lines[7].split(',').next().unwrap());
    lines[7] = &bad;
    std::fs::write(rose.join("cam2.csv"), lines.join("\n")).unwrap();
    let e = fails(&["calib", "rose", "--session", s(&manifest), "--out", s(&out)]);
    assert!(
        e.contains("cam2.csv:8:") && e.contains("outside camera cam2's 1024x768 image"),
        "{e}"
    );
    std::fs::write(rose.join("cam2.csv"), track).unwrap();
    // One reference only: it leaves the pattern free to turn about it.
    let refs = std::fs::read_to_string(rose.join("references.toml")).unwrap();
    let one: String = refs
        .split("[[reference]]")
        .take(2)
        .collect::<Vec<_>>()
        .join("[[reference]]");
    std::fs::write(rose.join("references.toml"), one).unwrap();
    let e = fails(&["calib", "rose", "--session", s(&manifest), "--out", s(&out)]);
    assert!(
        e.contains("references.toml")
            && e.contains("fewer than two distinct points")
            && e.contains("circle 0 at (2, 1)"),
        "{e}"
    );
    // Two references at one marked point are one point.
    let same = format!("{refs}\n[[reference]]\ncircle = 1\nx = 2.001\ny = 1\n");
    let same = same.replacen("x = 9\ny = 3", "x = 2\ny = 1.001", 1);
    let same = same.replacen("x = 16\ny = 1", "x = 2.005\ny = 1", 1);
    std::fs::write(rose.join("references.toml"), same).unwrap();
    let e = fails(&["calib", "rose", "--session", s(&manifest), "--out", s(&out)]);
    assert!(
        e.contains("references.toml") && e.contains("fewer than two distinct points"),
        "{e}"
    );
    assert!(!out.exists(), "nothing is written on failure");
}

#[test]
fn a_two_term_lens_model_calibrates_the_cameras_without_swistrack_files() {
    let tmp = tempfile::tempdir().unwrap();
    let rose = tmp.path().join("rose");
    simulate(&rose, "2");
    let out = tmp.path().join("out");
    let summary = ok_json(&[
        "calib",
        "rose",
        "--session",
        s(&rose.join("rose.toml")),
        "--out",
        s(&out),
        "--truth",
        s(&rose.join("truth.csv")),
        "--distortion",
        "k1k2",
        "--json",
    ]);
    for cam in summary["cameras"].as_array().unwrap() {
        let name = cam["name"].as_str().unwrap();
        assert!(
            cam["against_truth"]["max_world_error_m"].as_f64().unwrap() < 0.03,
            "{cam}"
        );
        assert!(!out.join(format!("{name}.xml")).exists());
        assert!(
            cam["warnings"]
                .to_string()
                .contains("one radial distortion term"),
            "{cam}"
        );
        let file = CalibrationFile::read(&out.join(format!("{name}.toml"))).unwrap();
        // The synthetic lenses have two terms: the second comes out as the
        // true camera's (sim rose's truth/).
        let truth = CalibrationFile::read(&rose.join(format!("truth/{name}.toml"))).unwrap();
        let (fitted, true_k2) = (file.parameters.kappa2, truth.parameters.kappa2);
        assert!(
            true_k2 > 5e-4 && (fitted - true_k2).abs() < 0.15 * true_k2,
            "{name}: kappa2 {fitted}, true {true_k2}"
        );
    }
}

/// References where the robot's true track crosses the line y = `y` at
/// about each of `xs`: (circle, t, x, y), from the truth and the odometry's
/// circle spans alone (the reference's time must lie inside its circle).
fn references_on_line(rose: &Path, y: &[f64], xs: &[f64]) -> Vec<(i64, f64, f64, f64)> {
    let truth = csv(&rose.join("truth.csv"));
    let odometry = csv(&rose.join("odometry.csv"));
    let mut spans: std::collections::BTreeMap<i64, (f64, f64)> = Default::default();
    for r in odometry.iter().filter(|r| r[1] >= 0.0) {
        let span = spans.entry(r[1] as i64).or_insert((r[0], r[0]));
        span.1 = r[0];
    }
    xs.iter()
        .zip(y)
        .map(|(&x_want, &y_line)| {
            let mut best: Option<(i64, f64, f64, f64)> = None;
            for w in truth.windows(2) {
                let (a, b) = (&w[0], &w[1]);
                if (a[2] - y_line) * (b[2] - y_line) > 0.0 || a[2] == b[2] {
                    continue;
                }
                let f = (y_line - a[2]) / (b[2] - a[2]);
                let (t, x) = (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]));
                // Well inside a circle, away from its ends.
                let Some((&circle, _)) = spans
                    .iter()
                    .find(|(_, &(start, end))| t > start + 1.0 && t < end - 1.0)
                else {
                    continue;
                };
                if best.is_none_or(|b| (x - x_want).abs() < (b.2 - x_want).abs()) {
                    best = Some((circle, t, x, y_line));
                }
            }
            best.expect("the pattern crosses the line")
        })
        .collect()
}

fn write_references(path: &Path, refs: &[(i64, f64, f64, f64)]) {
    let text: String = refs
        .iter()
        .map(|(c, t, x, y)| format!("[[reference]]\ncircle = {c}\nt = {t}\nx = {x}\ny = {y}\n\n"))
        .collect();
    std::fs::write(path, text).unwrap();
}

/// Three references on one line (the tunnel's centre line, y = 2 m) fix
/// the pattern as well as three off it: two distinct points already fix
/// its placement and scale. Both sets are taken from the truth the same
/// way, so only their layout differs.
#[test]
fn references_on_one_line_reconstruct_the_pattern_as_well_as_references_off_it() {
    let tmp = tempfile::tempdir().unwrap();
    let rose = tmp.path().join("rose");
    simulate(&rose, "4");
    let xs = [3.0, 9.0, 15.0];
    let on_line = references_on_line(&rose, &[2.0, 2.0, 2.0], &xs);
    let off_line = references_on_line(&rose, &[1.0, 3.0, 1.0], &xs);
    let truth = rose.join("truth.csv");
    let calibrate = |name: &str, refs: &[(i64, f64, f64, f64)]| {
        write_references(&rose.join("references.toml"), refs);
        calibrate(&rose, &tmp.path().join(name), &["--truth", s(&truth)])
    };
    let off = calibrate("off", &off_line);
    let on = calibrate("on", &on_line);
    for (summary, refs) in [(&off, &off_line), (&on, &on_line)] {
        let agreement = &summary["reference_agreement"];
        let listed = agreement["references"].as_array().unwrap();
        assert_eq!(listed.len(), 3, "{agreement}");
        for (r, want) in listed.iter().zip(refs.iter()) {
            assert_eq!(r["circle"], want.0, "{agreement}");
            // The marks are the truth: residuals of the crossings' noise.
            assert!(r["residual_m"].as_f64().unwrap() < 0.005, "{agreement}");
        }
        assert_eq!(agreement["redundancy"], 2, "{agreement}");
        let residuals: Vec<f64> = listed
            .iter()
            .map(|r| r["residual_m"].as_f64().unwrap())
            .collect();
        let rms = (residuals.iter().map(|r| r * r).sum::<f64>() / 3.0).sqrt();
        assert!((rms - agreement["rms_m"].as_f64().unwrap()).abs() < 1e-9);
    }
    // As good as off the line: within a quarter of the off-line error, and
    // a millimetre (a pixel's noise at the marker plane is about 4 mm).
    let within = |on: f64, off: f64, what: &str| {
        assert!(
            on <= 1.25 * off + 0.001,
            "{what}: on the line {on} m, off {off} m"
        );
    };
    for key in [
        "global_error_mean_m",
        "global_error_max_m",
        "local_error_mean_m",
    ] {
        within(on[key].as_f64().unwrap(), off[key].as_f64().unwrap(), key);
    }
    let cameras = |summary: &Value| -> Vec<f64> {
        summary["cameras"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["against_truth"]["max_world_error_m"].as_f64().unwrap())
            .collect()
    };
    for (k, (a, b)) in cameras(&on).iter().zip(cameras(&off)).enumerate() {
        within(*a, b, &format!("cam{} max world error", k + 1));
    }
    eprintln!(
        "global error mean: on the line {}, off {}",
        on["global_error_mean_m"], off["global_error_mean_m"]
    );
    // Two of the references are enough (the outer ones, 12 m apart), and
    // say they check nothing: within the first test's 1 cm (thesis: 5 cm).
    let two = calibrate("two", &[on_line[0], on_line[2]]);
    assert_eq!(two["reference_agreement"]["redundancy"], 0, "{two}");
    let mean = two["global_error_mean_m"].as_f64().unwrap();
    assert!(mean <= 0.01, "two references: global error mean {mean} m");
}

/// A synthetic pattern's files as `sim rose` wrote them before its drive was
/// split into steering, wheels and camera view (commit e13922a): CRC-32 and
/// length of each, so a refactoring that changes a byte fails here. The
/// camera tracks and `rose.toml` re-blessed once since, from that code with
/// only the thesis's camera geometry changed (lenses 1.7 m up, a second
/// radial term); the robot's files are as they were.
#[test]
fn a_synthetic_pattern_is_the_same_files_as_before_the_split() {
    let tmp = tempfile::tempdir().unwrap();
    let rose = tmp.path().join("rose");
    ok_json(&[
        "sim",
        "rose",
        "--out",
        s(&rose),
        "--seed",
        "9",
        "--circles",
        "10",
        "--wheel-mismatch-mm",
        "0.08",
        "--pixel-noise-px",
        "1",
        "--json",
    ]);
    for (name, crc, len) in ROSE_PINNED {
        let bytes = std::fs::read(rose.join(name)).unwrap();
        assert_eq!(
            (crc32fast::hash(&bytes), bytes.len()),
            (*crc, *len),
            "{name}"
        );
    }
}

const ROSE_PINNED: &[(&str, u32, usize)] = &[
    ("cam1.csv", 0x522ddf33, 41463),
    ("cam2.csv", 0xc54c5afd, 49750),
    ("cam3.csv", 0x66cde935, 59116),
    ("cam4.csv", 0x14cfcaec, 57973),
    ("cam5.csv", 0xaff536e6, 51737),
    ("cam6.csv", 0xf54e2c1e, 58643),
    ("odometry.csv", 0x27447dc5, 869882),
    ("references.toml", 0x7a1c731e, 192),
    ("rose.toml", 0x33d6bcc9, 912),
    ("truth.csv", 0xc8659fe3, 1472879),
];
