//! The setup page's pictures, through OpenCV: a camera frame with its
//! LEDs, the blobs turned away (each labelled with why), the ROI and the
//! masked pixels drawn, as JPEG; masks painted from shapes and written as
//! PNG (what the tracker reads back as a camera's `mask`).

use std::path::Path;

use opencv::core::{Mat, Point, Rect, Scalar, Vector, CV_8UC1};
use opencv::imgcodecs;
use opencv::imgproc;
use opencv::prelude::*;

use tracker::{BgrImage, DetectorConfig, ExplainedBlobs, LedColour, Mask, Rejection};

use serde::{Deserialize, Serialize};

/// A shape painted on a camera's mask, image pixels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MaskShape {
    /// A rectangle: left, top, width, height.
    Rectangle {
        /// Left column.
        x: f64,
        /// Top row.
        y: f64,
        /// Columns.
        width: f64,
        /// Rows.
        height: f64,
    },
    /// A closed polygon through these points (x, y).
    Polygon {
        /// Its corners, at least three.
        points: Vec<[f64; 2]>,
    },
}

/// JPEG quality of the frames sent to the page.
const JPEG_QUALITY: i32 = 85;

fn cv(e: opencv::Error) -> String {
    e.to_string()
}

/// BGR colours.
const RED: (f64, f64, f64) = (40.0, 40.0, 255.0);
const GREEN: (f64, f64, f64) = (40.0, 255.0, 40.0);
const REJECTED: (f64, f64, f64) = (0.0, 200.0, 255.0);
const ROI: (f64, f64, f64) = (255.0, 200.0, 0.0);

fn colour((b, g, r): (f64, f64, f64)) -> Scalar {
    Scalar::new(b, g, r, 0.0)
}

/// The label drawn beside a blob turned away.
fn label(reason: Rejection) -> &'static str {
    match reason {
        Rejection::TooSmall => "small",
        Rejection::TooLarge => "large",
        Rejection::NotCompact => "streak",
        Rejection::OutsideRoi => "roi",
        Rejection::Masked => "mask",
    }
}

/// `image` with the masked pixels darkened and tinted, the ROI framed,
/// each LED circled in its colour and each blob turned away boxed with
/// its reason, as JPEG.
pub(super) fn annotated_jpeg(
    image: &BgrImage,
    detector: &DetectorConfig,
    blobs: &ExplainedBlobs,
) -> Result<Vec<u8>, String> {
    let (w, h) = (image.width as i32, image.height as i32);
    let mut pixels: Vec<u8> = (0..image.height)
        .flat_map(|y| image.row(y).iter().copied())
        .collect();
    if let Some(mask) = detector
        .mask
        .as_ref()
        .filter(|m| (m.width, m.height) == (image.width, image.height))
    {
        for (i, &allowed) in mask.data.iter().enumerate() {
            if allowed == 0 {
                let p = &mut pixels[3 * i..3 * i + 3];
                // A third of the light, tinted blue: hidden, but still seen.
                p[0] = p[0] / 3 + 60;
                p[1] /= 3;
                p[2] /= 3;
            }
        }
    }
    let flat = Mat::new_rows_cols_with_data(h, 3 * w, &pixels).map_err(cv)?;
    let mut mat = flat.reshape(3, h).map_err(cv)?.try_clone().map_err(cv)?;
    if let Some(roi) = detector.roi {
        imgproc::rectangle(
            &mut mat,
            Rect::new(
                roi.x as i32,
                roi.y as i32,
                roi.width as i32,
                roi.height as i32,
            ),
            colour(ROI),
            1,
            imgproc::LINE_8,
            0,
        )
        .map_err(cv)?;
    }
    let at = |x: f64, y: f64| Point::new(x.round() as i32, y.round() as i32);
    let radius = |area: u32| ((area as f64 / std::f64::consts::PI).sqrt().ceil() as i32 + 4).max(6);
    for b in &blobs.accepted {
        let c = match b.colour {
            LedColour::Red => RED,
            LedColour::Green => GREEN,
        };
        imgproc::circle(
            &mut mat,
            at(b.x, b.y),
            radius(b.area),
            colour(c),
            2,
            imgproc::LINE_AA,
            0,
        )
        .map_err(cv)?;
    }
    for r in &blobs.rejected {
        let b = &r.blob;
        let half = radius(b.area.min(400));
        let centre = at(b.x, b.y);
        imgproc::rectangle(
            &mut mat,
            Rect::new(centre.x - half, centre.y - half, 2 * half, 2 * half),
            colour(REJECTED),
            1,
            imgproc::LINE_8,
            0,
        )
        .map_err(cv)?;
        imgproc::put_text(
            &mut mat,
            label(r.reason),
            Point::new(centre.x + half + 2, centre.y + 4),
            imgproc::FONT_HERSHEY_SIMPLEX,
            0.4,
            colour(REJECTED),
            1,
            imgproc::LINE_AA,
            false,
        )
        .map_err(cv)?;
    }
    let mut jpeg = Vector::<u8>::new();
    let params = Vector::<i32>::from_slice(&[imgcodecs::IMWRITE_JPEG_QUALITY, JPEG_QUALITY]);
    if !imgcodecs::imencode(".jpg", &mat, &mut jpeg, &params).map_err(cv)? {
        return Err("OpenCV cannot encode JPEG".into());
    }
    Ok(jpeg.to_vec())
}

fn mask_mat(mask: &Mask) -> Result<Mat, String> {
    let flat = Mat::new_rows_cols_with_data(mask.height as i32, mask.width as i32, &mask.data)
        .map_err(cv)?;
    let mat = flat.try_clone().map_err(cv)?;
    debug_assert_eq!(mat.typ(), CV_8UC1);
    Ok(mat)
}

/// Paints `shapes` black (ignored) on `mask`.
pub(super) fn fill_shapes(mask: &mut Mask, shapes: &[MaskShape]) -> Result<(), String> {
    let mut mat = mask_mat(mask)?;
    let mut polygons = Vector::<Vector<Point>>::new();
    for shape in shapes {
        let corners: Vec<[f64; 2]> = match shape {
            MaskShape::Rectangle {
                x,
                y,
                width,
                height,
            } => {
                vec![
                    [*x, *y],
                    [x + width, *y],
                    [x + width, y + height],
                    [*x, y + height],
                ]
            }
            MaskShape::Polygon { points } if points.len() >= 3 => points.clone(),
            MaskShape::Polygon { points } => {
                return Err(format!(
                    "a mask polygon needs three corners or more, not {}",
                    points.len()
                ))
            }
        };
        if corners.iter().flatten().any(|v| !v.is_finite()) {
            return Err("a mask shape's corner is not a number".into());
        }
        polygons.push(
            corners
                .iter()
                .map(|&[x, y]| Point::new(x.round() as i32, y.round() as i32))
                .collect(),
        );
    }
    if polygons.is_empty() {
        return Ok(());
    }
    imgproc::fill_poly(
        &mut mat,
        &polygons,
        Scalar::all(0.0),
        imgproc::LINE_8,
        0,
        Point::new(0, 0),
    )
    .map_err(cv)?;
    mask.data.copy_from_slice(mat.data_bytes().map_err(cv)?);
    Ok(())
}

/// Writes `mask` as a PNG: black where ignored, white where looked at.
pub(super) fn write_mask_png(mask: &Mask, path: &Path) -> Result<(), String> {
    let binary = Mask {
        data: mask
            .data
            .iter()
            .map(|&v| if v == 0 { 0 } else { 255 })
            .collect(),
        ..*mask
    };
    let mat = mask_mat(&binary)?;
    let written =
        imgcodecs::imwrite(path.to_str().unwrap_or_default(), &mat, &Vector::new()).map_err(cv)?;
    if !written {
        return Err("OpenCV cannot write PNG there".into());
    }
    Ok(())
}
