//! Tsai model and fit against known parameters and SwisTrack's formula.

use std::path::Path;

use calib::points::{parse_point_list_xml, parse_points_text, PointPair};
use calib::synthetic::{point_pairs, shift_border_points, tilted_camera};
use calib::tsai::{
    fit_tsai, single_term_approximation, Distortion, FitError, FitOptions, Height, Objective,
};
use calib::tsai::{from_swistrack_xml, to_swistrack_xml, CalibrationFile, CALIBRATION_FORMAT};
use calib::tsai::{SensorConstants, TsaiCamera, TsaiParameters};

const MARKER_Z: f64 = 0.1;

/// A camera of the lab's make (`lab::LAB_CAMERAS`, which calib sits below):
/// 1024x768 pixels of 4.6 um, a 1.8 mm lens, 1.6 m up, tilted.
fn lab_camera() -> TsaiCamera {
    tilted_camera(SensorConstants::square(0.0046, 1024, 768), 1.8, 1.6)
}

fn options(height: Height) -> FitOptions {
    let mut o = FitOptions::new(lab_camera().sensor);
    o.plane_z_m = MARKER_Z;
    o.height = height;
    o.focal_mm = Some(1.8);
    o
}

#[test]
fn both_directions_agree_to_1e_9_px() {
    let camera = lab_camera();
    let mut worst: f64 = 0.0;
    for i in 0..=32 {
        for j in 0..=24 {
            let (u, v) = (i as f64 * 32.0, j as f64 * 32.0);
            let (x, y) = camera.image_to_world(u, v, MARKER_Z).unwrap();
            let (u2, v2) = camera.world_to_image(x, y, MARKER_Z).unwrap();
            worst = worst.max((u2 - u).hypot(v2 - v));
            // And the distortion alone, both ways.
            let (xd, yd) = camera.image_to_sensor(u, v);
            let (xu, yu) = camera.undistort(xd, yd);
            let (xd2, yd2) = camera.distort(xu, yu).unwrap();
            let (u3, v3) = camera.sensor_to_image(xd2, yd2);
            worst = worst.max((u3 - u).hypot(v3 - v));
        }
    }
    assert!(worst < 1e-9, "{worst} px");
}

#[test]
fn looking_straight_down_maps_like_a_pinhole_by_hand() {
    // rx = pi, no tilt, no distortion: x = cx_world + (u - cx) dx (h/f),
    // y = cy_world + (v - cy) dy (h/f) with the v axis pointing to -y... worked by hand:
    // camera frame y = -world y; Yd = dy (cy - v), Yu = f yc / zc.
    let mut camera = lab_camera();
    camera.params = TsaiParameters {
        rx: std::f64::consts::PI,
        ry: 0.0,
        rz: 0.0,
        tx: -2.0,
        ty: 1.0,
        tz: 1.6,
        f: 1.8,
        kappa1: 0.0,
        cx: 512.0,
        cy: 384.0,
        sx: 1.0,
        kappa2: 0.0,
    };
    // Camera at world (2, 1, 1.6); a point 100 px right and 50 px down.
    let (x, y) = camera.image_to_world(612.0, 434.0, 0.0).unwrap();
    let scale = 0.0046 * 1.6 / 1.8; // metres per pixel on the floor
    assert!((x - (2.0 + 100.0 * scale)).abs() < 1e-12, "{x}");
    assert!((y - (1.0 + 50.0 * scale)).abs() < 1e-12, "{y}");
    // Its field of view: the image's rectangle at that scale, about (2, 1).
    let footprint = camera.footprint(0.0);
    assert_eq!(footprint.len(), 140);
    let (half_x, half_y) = (512.0 * scale, 384.0 * scale);
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(close(footprint[0].0, 2.0 - half_x) && close(footprint[0].1, 1.0 - half_y));
    assert!(close(footprint[40].0, 2.0 + half_x) && close(footprint[40].1, 1.0 - half_y));
    for (x, y) in footprint {
        let on_side = close((x - 2.0).abs(), half_x) || close((y - 1.0).abs(), half_y);
        let inside = (x - 2.0).abs() <= half_x + 1e-12 && (y - 1.0).abs() <= half_y + 1e-12;
        assert!(on_side && inside, "({x}, {y})");
    }
}

fn relative_error(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn noise_free_data_recovers_every_parameter_to_1e_6() {
    let truth = lab_camera();
    let points = point_pairs(&truth, 400, MARKER_Z, 0.0, 1);
    // The stated height is the lens's above the floor (Tz is not, tilted).
    let height = truth.params.lens_height();
    assert!((height - truth.params.tz).abs() > 1e-3);
    let fit = fit_tsai(&points, &options(Height::Fixed(height))).unwrap();
    let got = fit.camera.params.to_array();
    for (i, want) in truth.params.to_array().iter().enumerate() {
        let e = relative_error(got[i], *want);
        assert!(
            e < 1e-6,
            "{}: {} vs {want} ({e:e})",
            TsaiParameters::NAMES[i],
            got[i]
        );
    }
    assert!(
        fit.report.max_world_error_m < 1e-6,
        "{:?}",
        fit.report.max_world_error_m
    );
    // The height may also be searched within a range.
    let fit = fit_tsai(&points, &options(Height::Range(1.5, 1.7))).unwrap();
    let got = fit.camera.params.to_array();
    for (i, want) in truth.params.to_array().iter().enumerate() {
        let e = relative_error(got[i], *want);
        assert!(
            e < 1e-6,
            "range fit {}: {} vs {want} ({e:e})",
            TsaiParameters::NAMES[i],
            got[i]
        );
    }
}

#[test]
fn with_half_a_pixel_of_noise_errors_fall_within_the_reported_sd_about_68_percent_of_the_time() {
    let truth = lab_camera().params.to_array();
    let (mut inside, mut total) = (0, 0);
    for seed in 0..12 {
        let points = point_pairs(&lab_camera(), 300, MARKER_Z, 0.5, 100 + seed);
        let mut o = options(Height::Fixed(lab_camera().params.lens_height()));
        o.folds = 0;
        let fit = fit_tsai(&points, &o).unwrap();
        for (i, name) in TsaiParameters::NAMES.iter().enumerate() {
            // kappa2 is not part of the single-term model.
            let Some(p) = fit.report.parameters.get(*name) else {
                continue;
            };
            if p.fixed {
                continue;
            }
            assert!(p.sd > 0.0, "{name}");
            total += 1;
            inside += ((p.value - truth[i]).abs() <= p.sd) as usize;
        }
        assert!(fit.report.rms_reprojection_px > 0.3 && fit.report.rms_reprojection_px < 1.0);
    }
    let fraction = inside as f64 / total as f64;
    eprintln!("{inside}/{total} = {fraction:.3} within one sd");
    // A normal variable is within one sd 68.3 % of the time; 120 draws
    // (correlated within a fit) give a spread of several percent.
    assert!((0.5..=0.85).contains(&fraction), "{fraction}");
}

#[test]
fn same_input_and_seed_give_the_same_bits() {
    let points = point_pairs(&lab_camera(), 200, MARKER_Z, 0.5, 7);
    let o = options(Height::Range(1.55, 1.75));
    let a = fit_tsai(&points, &o).unwrap();
    let b = fit_tsai(&points, &o).unwrap();
    assert_eq!(
        a.camera.params.to_array().map(f64::to_bits),
        b.camera.params.to_array().map(f64::to_bits)
    );
}

#[test]
fn max_objective_lowers_the_maximum_error() {
    let points = point_pairs(&lab_camera(), 300, MARKER_Z, 0.5, 9);
    let rms = fit_tsai(&points, &options(Height::Fixed(1.6))).unwrap();
    let mut o = options(Height::Fixed(1.6));
    o.objective = Objective::Max;
    let max = fit_tsai(&points, &o).unwrap();
    assert!(max.report.max_world_error_m <= rms.report.max_world_error_m);
    assert!(max.report.rms_world_error_m >= rms.report.rms_world_error_m * 0.999);
}

#[test]
fn outliers_are_rejected_and_named() {
    let mut points = point_pairs(&lab_camera(), 300, MARKER_Z, 0.3, 11);
    for &i in &[5usize, 77, 150] {
        points[i].world.0 += 0.5;
    }
    let mut o = options(Height::Fixed(1.6));
    o.reject_beyond_rms = Some(3.0);
    let fit = fit_tsai(&points, &o).unwrap();
    let rejected: Vec<usize> = fit.report.rejected.iter().map(|r| r.index).collect();
    assert!(
        [5, 77, 150].iter().all(|i| rejected.contains(i)),
        "{rejected:?}"
    );
    assert!(rejected.len() <= 6, "{rejected:?}");
    assert!(fit.report.max_world_error_m < 0.01);
    // Huber loss alone also keeps them from dragging the fit.
    let mut o = options(Height::Fixed(1.6));
    o.huber_m = Some(0.005);
    let fit = fit_tsai(&points, &o).unwrap();
    let e = (fit.camera.params.f - 1.8).abs();
    assert!(e < 0.01, "{e}");
}

#[test]
fn degenerate_input_is_refused() {
    let points = point_pairs(&lab_camera(), 100, MARKER_Z, 0.0, 3);
    let o = options(Height::Fixed(1.6));
    assert!(matches!(
        fit_tsai(&points[..8], &o),
        Err(FitError::TooFewPoints(8, _))
    ));
    let line: Vec<PointPair> = (0..50)
        .map(|i| PointPair {
            image: (10.0 * i as f64, 5.0 * i as f64),
            world: (0.1 * i as f64, 0.05 * i as f64),
        })
        .collect();
    assert!(matches!(fit_tsai(&line, &o), Err(FitError::Collinear)));
    let mut bad = points.clone();
    bad[4].image.1 = f64::NAN;
    let err = fit_tsai(&bad, &o).unwrap_err().to_string();
    assert!(err.contains("point 4") && err.contains("y_image"), "{err}");
    let mut o2 = FitOptions::new(lab_camera().sensor);
    o2.plane_z_m = MARKER_Z;
    assert!(matches!(fit_tsai(&points, &o2), Err(FitError::NeedScale)));
    // Points outside the image are a warning.
    let mut outside = points.clone();
    outside[0].image.0 = -40.0;
    let fit = fit_tsai(&outside, &o).unwrap();
    assert!(
        fit.report.warnings.iter().any(|w| w.contains("outside")),
        "{:?}",
        fit.report.warnings
    );
}

/// SwisTrack's TsaiImage2World.m (public repository d28b/swistrack,
/// Examples/Calibration/TSAI-PSO), written out independently: the v axis
/// flipped, then the closed-form intersection with z = 0.
fn swistrack_image_to_world(
    u: f64,
    v: f64,
    r: &[[f64; 3]; 3],
    t: [f64; 3],
    f: f64,
    k1: f64,
    c: [f64; 2],
    dx: f64,
    dy: f64,
) -> (f64, f64) {
    let (v, cy) = (-v, -c[1]);
    let xd = dx * (u - c[0]);
    let yd = dy * (v - cy);
    let r2 = xd * xd + yd * yd;
    let k = 1.0 + k1 * r2;
    let den = f * (r[0][1] * r[1][0] - r[0][0] * r[1][1])
        + k * (xd * (r[1][1] * r[2][0] - r[1][0] * r[2][1])
            + yd * (r[0][0] * r[2][1] - r[0][1] * r[2][0]));
    let num_x = f * (r[1][1] * t[0] - r[0][1] * t[1])
        + k * ((r[0][1] * yd - r[1][1] * xd) * t[2] + r[2][1] * (xd * t[1] - yd * t[0]));
    let num_y = -(f * (r[1][0] * t[0] - r[0][0] * t[1])
        + k * ((r[0][0] * yd - r[1][0] * xd) * t[2] + r[2][0] * (xd * t[1] - yd * t[0])));
    (num_x / den, num_y / den)
}

fn xml_value(xml: &str, tag: &str) -> f64 {
    let start = xml.find(&format!("<{tag}>")).unwrap() + tag.len() + 2;
    let rest = &xml[start..];
    let rest = rest.trim_start();
    let rest = rest.strip_prefix("<value>").unwrap_or(rest);
    rest[..rest.find('<').unwrap()].trim().parse().unwrap()
}

#[test]
fn swistrack_export_maps_as_plumelab_at_z_0_and_imports_back() {
    let mut camera = lab_camera();
    camera.params.sx = 1.004; // folded into dx on export
    let xml = to_swistrack_xml(&camera).unwrap();
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            let tag = format!("{}{}", (b'a' + i as u8) as char, (b'a' + j as u8) as char);
            *v = xml_value(&xml, &tag);
        }
    }
    let t = [
        xml_value(&xml, "Tx"),
        xml_value(&xml, "Ty"),
        xml_value(&xml, "Tz"),
    ];
    let c = [xml_value(&xml, "Cx"), xml_value(&xml, "Cy")];
    let (f, k, dx, dy) = (
        xml_value(&xml, "f"),
        xml_value(&xml, "k"),
        xml_value(&xml, "dx"),
        xml_value(&xml, "dy"),
    );
    let imported = from_swistrack_xml(&xml, Path::new("cam.xml"), 1024, 768).unwrap();
    for (u, v) in [
        (0.0, 0.0),
        (512.0, 384.0),
        (1023.0, 767.0),
        (100.0, 700.0),
        (900.0, 50.0),
    ] {
        let ours = camera.image_to_world(u, v, 0.0).unwrap();
        let theirs = swistrack_image_to_world(u, v, &r, t, f, k, c, dx, dy);
        assert!(
            (ours.0 - theirs.0).abs() < 1e-9 && (ours.1 - theirs.1).abs() < 1e-9,
            "{ours:?} {theirs:?}"
        );
        let back = imported.image_to_world(u, v, 0.0).unwrap();
        assert!((ours.0 - back.0).abs() < 1e-9 && (ours.1 - back.1).abs() < 1e-9);
    }
    let err = from_swistrack_xml(
        "<calibration><parameters/></calibration>",
        Path::new("x.xml"),
        1024,
        768,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("x.xml") && err.contains("<R>"), "{err}");
    let scaled = xml.replace(&format!("<aa>{:e}</aa>", r[0][0]), "<aa>2.0</aa>");
    assert!(from_swistrack_xml(&scaled, Path::new("x.xml"), 1024, 768)
        .unwrap_err()
        .to_string()
        .contains("not a rotation"));
}

#[test]
fn calibration_toml_round_trips_and_names_bad_fields() {
    let camera: TsaiCamera = lab_camera();
    let file = CalibrationFile {
        format: CALIBRATION_FORMAT.into(),
        marker_height_m: MARKER_Z,
        sensor: camera.sensor,
        parameters: camera.params,
        fit: None,
    };
    let text = file.to_toml();
    assert_eq!(
        CalibrationFile::parse(&text, Path::new("c.toml")).unwrap(),
        file
    );
    let err = CalibrationFile::parse(
        &text.replace(CALIBRATION_FORMAT, "plumelab.tsai/9"),
        Path::new("c.toml"),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("c.toml") && err.contains("plumelab.tsai/9"));
    let err = CalibrationFile::parse(&text.replace("kappa1", "kapa1"), Path::new("c.toml"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("kapa1"), "{err}");
}

#[test]
fn point_files_text_and_xml() {
    let text =
        "# camera 3\nx_image, y_image, x_world, y_world\n10 20 0.5 0.25\n11,21,0.6,0.3 # ok\n\n";
    let p = parse_points_text(text, Path::new("p.txt")).unwrap();
    assert_eq!(p.len(), 2);
    assert_eq!(p[1].image, (11.0, 21.0));
    let err = parse_points_text("1 2 3 4\n1 2 x 4\n", Path::new("p.txt"))
        .unwrap_err()
        .to_string();
    assert_eq!(err, "p.txt:2: field 3 (x_world) 'x' is not a number");
    let err = parse_points_text("1 2 3\n", Path::new("p.txt"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("p.txt:1") && err.contains("found 3"), "{err}");
    assert!(parse_points_text("# nothing\n", Path::new("p.txt")).is_err());
    // SwisTrack's example point list.
    let xml = "<?xml version=\"1.0\"?>\n<pointlist>\n\t<points>\n\t\t<point>\n\t\t\t<xworld>2</xworld>\n\t\t\t<yworld>1</yworld>\n\t\t\t<ximage>249.7672</ximage>\n\t\t\t<yimage>185.645</yimage>\n\t\t</point>\n\t</points>\n</pointlist>";
    let p = parse_point_list_xml(xml, Path::new("l.xml")).unwrap();
    assert_eq!(p[0].world, (2.0, 1.0));
    assert_eq!(p[0].image, (249.7672, 185.645));
    let err = parse_point_list_xml(
        &xml.replace("<yimage>185.645</yimage>", ""),
        Path::new("l.xml"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("l.xml") && err.contains("line 4") && err.contains("<yimage>"),
        "{err}"
    );
}

/// The worst world error of `camera` against `truth` over a grid of the image.
fn worst_over_image(camera: &TsaiCamera, truth: &TsaiCamera, plane: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..=16 {
        for j in 0..=12 {
            let (u, v) = (i as f64 * 64.0, j as f64 * 64.0);
            let (Some(a), Some(b)) = (
                camera.image_to_world(u, v, plane),
                truth.image_to_world(u, v, plane),
            ) else {
                continue;
            };
            worst = worst.max((a.0 - b.0).hypot(a.1 - b.1));
        }
    }
    worst
}

#[test]
fn a_height_range_is_the_cameras_height_above_the_floor_whatever_the_marker_height() {
    // A tilted camera 1.6617 m up, markers 10 cm above the floor.
    let mut truth = lab_camera();
    truth.params.tz = 1.6617;
    let points = point_pairs(&truth, 2000, MARKER_Z, 0.3, 21);
    let fit = fit_tsai(&points, &options(Height::Range(1.5, 1.75))).unwrap();
    let about_tz: Vec<_> = fit
        .report
        .warnings
        .iter()
        .filter(|w| w.contains("tz"))
        .collect();
    assert!(about_tz.is_empty(), "{about_tz:?}");
    let tz = fit.camera.params.tz;
    assert!((1.5..=1.75).contains(&tz), "tz {tz}");
    assert!(worst_over_image(&fit.camera, &truth, MARKER_Z) < 0.005);
}

#[test]
fn a_straight_down_camera_with_a_height_range_fits_without_alarms() {
    // Clean points from a camera looking straight down: Tz and f trade off
    // freely, so the fit must neither wander off the stated range nor warn.
    for (k, height) in [1.55, 1.6, 1.68].into_iter().enumerate() {
        let mut truth = lab_camera();
        truth.params.rx = std::f64::consts::PI;
        truth.params.ry = 0.0;
        truth.params.tz = height;
        let points = point_pairs(&truth, 1500, MARKER_Z, 0.0, 30 + k as u64);
        let fit = fit_tsai(&points, &options(Height::Range(1.5, 1.7))).unwrap();
        assert!(
            fit.report.warnings.is_empty(),
            "{height}: {:?}",
            fit.report.warnings
        );
        assert!(
            (1.5..=1.7).contains(&fit.camera.params.tz),
            "{height}: tz {}",
            fit.camera.params.tz
        );
        let worst = worst_over_image(&fit.camera, &truth, MARKER_Z);
        assert!(worst < 1e-3, "{height}: {worst} m");
    }
}

/// The lab camera with a second radial term (0.15 of r^4 at the corner,
/// r^2 = 8.6 mm^2 there).
fn two_term_camera() -> TsaiCamera {
    let mut camera = lab_camera();
    camera.params.kappa2 = 0.002;
    camera
}

fn two_term_options() -> FitOptions {
    let mut o = options(Height::Fixed(lab_camera().params.lens_height()));
    o.distortion = Distortion::K1k2;
    o
}

#[test]
fn a_two_term_lens_maps_both_ways_to_1e_9_px() {
    let camera = two_term_camera();
    let mut worst: f64 = 0.0;
    for i in 0..=32 {
        for j in 0..=24 {
            let (u, v) = (i as f64 * 32.0, j as f64 * 32.0);
            let (x, y) = camera.image_to_world(u, v, MARKER_Z).unwrap();
            let (u2, v2) = camera.world_to_image(x, y, MARKER_Z).unwrap();
            worst = worst.max((u2 - u).hypot(v2 - v));
        }
    }
    assert!(worst < 1e-9, "{worst} px");
    // By hand at one point: undistorted = distorted (1 + k1 r^2 + k2 r^4).
    let (xd, yd) = (1.5, -1.0);
    let r2: f64 = 1.5 * 1.5 + 1.0;
    let k = 1.0 + 0.03 * r2 + 0.002 * r2 * r2;
    let (xu, yu) = camera.undistort(xd, yd);
    assert!((xu - 1.5 * k).abs() < 1e-15 && (yu + k).abs() < 1e-15);
}

#[test]
fn a_known_second_radial_term_is_recovered_and_needed() {
    let truth = two_term_camera();
    let points = point_pairs(&truth, 2000, MARKER_Z, 0.3, 41);
    let two = fit_tsai(&points, &two_term_options()).unwrap();
    let one = fit_tsai(&points, &options(Height::Fixed(truth.params.lens_height()))).unwrap();
    assert_eq!(two.report.distortion, Distortion::K1k2);
    assert_eq!(one.report.distortion, Distortion::K1);
    let k2 = &two.report.parameters["kappa2"];
    assert!(!k2.fixed && k2.sd > 0.0);
    assert!(
        (k2.value - 0.002).abs() < 3.0 * k2.sd.max(2e-5),
        "kappa2 {} +- {}",
        k2.value,
        k2.sd
    );
    assert!(!one.report.parameters.contains_key("kappa2"));
    eprintln!(
        "kappa2 {} +- {}; max error one term {} m, two {} m; cross-validated rms {:?} vs {:?}",
        k2.value,
        k2.sd,
        one.report.max_world_error_m,
        two.report.max_world_error_m,
        one.report.cross_validation_rms_m,
        two.report.cross_validation_rms_m
    );
    // One term cannot describe the lens: its errors are several times larger,
    // on the fitted points and on held-out ones.
    let (cv1, cv2) = (
        one.report.cross_validation_rms_m.unwrap(),
        two.report.cross_validation_rms_m.unwrap(),
    );
    assert!(
        one.report.max_world_error_m > 3.0 * two.report.max_world_error_m,
        "{} vs {}",
        one.report.max_world_error_m,
        two.report.max_world_error_m
    );
    assert!(cv1 > 2.0 * cv2, "cross-validated rms {cv1} vs {cv2}");
    assert!(worst_over_image(&two.camera, &truth, MARKER_Z) < 0.003);
    // Both objectives and the outlier rejection work with two terms.
    let mut o = two_term_options();
    o.objective = Objective::Max;
    let max = fit_tsai(&points, &o).unwrap();
    assert!(max.report.max_world_error_m <= two.report.max_world_error_m * 1.0001);
    let mut bad = points.clone();
    bad[17].world.0 += 0.4;
    let mut o = two_term_options();
    o.reject_beyond_rms = Some(4.0);
    let rejected = fit_tsai(&bad, &o).unwrap();
    assert_eq!(
        rejected
            .report
            .rejected
            .iter()
            .map(|r| r.index)
            .collect::<Vec<_>>(),
        vec![17]
    );
}

#[test]
fn on_a_single_term_lens_the_second_term_comes_out_near_zero_and_changes_nothing() {
    let truth = lab_camera();
    let points = point_pairs(&truth, 2000, MARKER_Z, 0.3, 43);
    let two = fit_tsai(&points, &two_term_options()).unwrap();
    let one = fit_tsai(&points, &options(Height::Fixed(truth.params.lens_height()))).unwrap();
    let k2 = &two.report.parameters["kappa2"];
    assert!(
        k2.value.abs() < 3.0 * k2.sd,
        "kappa2 {} +- {}",
        k2.value,
        k2.sd
    );
    assert!(worst_over_image(&two.camera, &one.camera, MARKER_Z) < 0.001);
}

#[test]
fn swistrack_gets_no_two_term_lens_unless_approximated() {
    let camera = two_term_camera();
    let e = to_swistrack_xml(&camera).unwrap_err().to_string();
    assert!(
        e.contains("one radial distortion term") && e.contains("--force"),
        "{e}"
    );
    let (k1, worst) = single_term_approximation(&camera, MARKER_Z).unwrap();
    assert_eq!(k1.params.kappa2, 0.0);
    assert!(to_swistrack_xml(&k1).is_ok());
    // The approximation is as far off as one term must be: centimetres at
    // the border, and exactly what it says.
    let measured = worst_over_image(&k1, &camera, MARKER_Z);
    assert!(
        measured > 0.005 && measured <= worst + 1e-9,
        "{measured} vs {worst}"
    );
    let (_, none) = single_term_approximation(&lab_camera(), MARKER_Z).unwrap();
    assert!(none < 1e-4, "{none}");
    // Calibration files carry kappa2 only when it was fitted.
    let file = |c: &TsaiCamera| {
        CalibrationFile {
            format: CALIBRATION_FORMAT.into(),
            marker_height_m: MARKER_Z,
            sensor: c.sensor,
            parameters: c.params,
            fit: None,
        }
        .to_toml()
    };
    assert!(!file(&lab_camera()).contains("kappa2"));
    let text = file(&camera);
    assert!(text.contains("kappa2 = 0.002"));
    let back = CalibrationFile::parse(&text, Path::new("two.toml")).unwrap();
    assert_eq!(back.camera(), camera);
}

/// The largest world error of `params` over `points`, computed directly.
fn max_error_of(params: &TsaiParameters, points: &[PointPair]) -> f64 {
    let camera = TsaiCamera {
        sensor: lab_camera().sensor,
        params: *params,
    };
    points
        .iter()
        .map(
            |p| match camera.image_to_world(p.image.0, p.image.1, MARKER_Z) {
                Some((x, y)) => (x - p.world.0).hypot(y - p.world.1),
                None => f64::INFINITY,
            },
        )
        .fold(0.0, f64::max)
}

/// The smallest maximum error a long seeded random search ((1+1) evolution
/// strategy with a shrinking step) reaches from `start` on the maximum
/// alone, with kappa2 = 0 and the lens at `lens_height`: an estimate of the
/// single-term model's minimax independent of the fit's own method.
fn random_search_max(
    start: &TsaiParameters,
    points: &[PointPair],
    lens_height: f64,
    iterations: usize,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> f64 {
    let free: Vec<usize> = (0..11).filter(|&i| i != 5).collect();
    let scale = [
        1e-3, 1e-3, 1e-3, 2e-3, 2e-3, 0.0, 2e-3, 2e-4, 1.0, 1.0, 1e-4,
    ];
    let mut best = *start;
    let mut best_max = max_error_of(start, points);
    let mut step = 1.0;
    let normal = rand_distr::StandardNormal;
    for k in 0..iterations {
        let mut p = best.to_array();
        for &i in &free {
            let z: f64 = rand_distr::Distribution::sample(&normal, rng);
            p[i] += step * scale[i] * z;
        }
        let mut candidate = TsaiParameters::from_array(&p);
        candidate.tz = candidate.tz_for_lens_height(lens_height);
        let m = max_error_of(&candidate, points);
        if m < best_max {
            best_max = m;
            best = candidate;
            step *= 1.5;
        } else {
            step *= 0.995f64.max(if k % 1000 == 999 { 0.5 } else { 0.995 });
        }
        step = step.clamp(1e-4, 4.0);
    }
    best_max
}

/// The maximum world errors of the least-squares fit, of the max-objective
/// fit and of a 30 000-step random search from the first (printed), the
/// lens at `lens_height`.
fn max_fit_against_a_random_search(
    points: &[PointPair],
    lens_height: f64,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> (f64, f64, f64) {
    let height = Height::Fixed(lens_height);
    let rms = fit_tsai(points, &options(height)).unwrap();
    let mut o = options(height);
    o.objective = Objective::Max;
    let max = fit_tsai(points, &o).unwrap();
    let ls_max = max_error_of(&rms.camera.params, points);
    let minimax = max_error_of(&max.camera.params, points);
    assert!((minimax - max.report.max_world_error_m).abs() < 1e-9);
    let searched = random_search_max(&rms.camera.params, points, lens_height, 30_000, rng);
    eprintln!(
        "maximum world error: least squares {:.2} mm, max objective {:.2} mm, random search {:.2} mm",
        ls_max * 1e3,
        minimax * 1e3,
        searched * 1e3
    );
    (ls_max, minimax, searched)
}

#[test]
fn the_max_objective_reaches_the_minimax_of_a_long_random_search() {
    use rand::{RngExt, SeedableRng};
    // Points with five at the image border off by 2-4 cm (a badly
    // reconstructed corner): there least squares and minimax differ by
    // centimetres. (A Nelder-Mead polish from least squares, the earlier
    // method, stopped at 33.9 mm here; the random search reaches 29.7 mm.)
    let truth = lab_camera();
    let (n, k) = (2000, 5);
    let mut points = point_pairs(&truth, n, MARKER_Z, 0.5, 51);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(52);
    let mut shifted = 0;
    for p in points.iter_mut() {
        let (du, dv) = (p.image.0 - 512.0, p.image.1 - 384.0);
        if du.hypot(dv) > 560.0 && shifted < k {
            let a = rng.random::<f64>() * std::f64::consts::TAU;
            let d = 0.02 + 0.02 * rng.random::<f64>();
            p.world = (p.world.0 + d * a.cos(), p.world.1 + d * a.sin());
            shifted += 1;
        }
    }
    assert_eq!(shifted, k);
    let (ls_max, minimax, best_max) =
        max_fit_against_a_random_search(&points, truth.params.lens_height(), &mut rng);
    assert!(
        ls_max - minimax > 0.005,
        "least squares {ls_max}, minimax {minimax}"
    );
    assert!(
        minimax <= best_max + 2e-4,
        "minimax {minimax}, random search {best_max}"
    );
}

#[test]
fn on_a_lens_the_model_cannot_fit_the_max_objective_reaches_a_long_searchs_minimax() {
    use rand::SeedableRng;
    // Like a real lab camera: a lens with a second radial term fitted with
    // Tsai's single one (the minimax well above the noise, over the whole
    // border) and a few border points off by 1-3 cm, 3 000 points as a
    // rose pattern gives.
    let truth = two_term_camera();
    let mut points = point_pairs(&truth, 3000, MARKER_Z, 0.5, 61);
    let moved = shift_border_points(&mut points, &truth.sensor, 540.0, 4, (0.01, 0.03), 62);
    assert_eq!(moved, 4);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(63);
    let (_, minimax, searched) =
        max_fit_against_a_random_search(&points, truth.params.lens_height(), &mut rng);
    assert!(
        minimax <= searched + 2e-4,
        "minimax {minimax}, random search {searched}"
    );
}
