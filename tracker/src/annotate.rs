//! Annotated video for checking by eye: per camera, its frames with the
//! detected LEDs circled in their colours, each pair joined, the robots'
//! ids and their recent track drawn, as lossless FFV1 MKV.

use std::collections::{BTreeMap, VecDeque};
use std::path::{Path, PathBuf};

use opencv::core::{Mat, Point, Scalar, Size, Vector};
use opencv::prelude::*;
use opencv::{imgproc, videoio};

use crate::tracking::FrameOutput;

/// Points of a robot's track drawn behind it.
const TRAIL: usize = 60;

/// Writes one annotated video per camera.
pub struct Annotator {
    /// By camera; `None` for a camera without images (a SwisTrack
    /// instance giving world positions).
    writers: Vec<Option<(videoio::VideoWriter, (i32, i32))>>,
    trails: Vec<BTreeMap<u32, VecDeque<Point>>>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

fn cv(e: opencv::Error) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

impl Annotator {
    /// Opens `DIR/NAME.annotated.mkv` for each camera (name, width, height).
    pub fn create(dir: &Path, cameras: &[(String, u32, u32)], fps: f64) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let mut writers = Vec::new();
        let mut files = Vec::new();
        let fourcc = videoio::VideoWriter::fourcc('F', 'F', 'V', '1').map_err(cv)?;
        for (name, w, h) in cameras {
            if *w == 0 || *h == 0 {
                writers.push(None);
                continue;
            }
            let path = dir.join(format!("{name}.annotated.mkv"));
            let size = (*w as i32, *h as i32);
            let writer = videoio::VideoWriter::new(
                path.to_str().unwrap_or_default(),
                fourcc,
                fps,
                Size::new(size.0, size.1),
                true,
            )
            .map_err(cv)?;
            if !writer.is_opened().map_err(cv)? {
                return Err(std::io::Error::other(format!(
                    "{}: OpenCV cannot write FFV1 video",
                    path.display()
                )));
            }
            writers.push(Some((writer, size)));
            files.push(path);
        }
        Ok(Annotator {
            trails: vec![BTreeMap::new(); writers.len()],
            writers,
            files,
        })
    }

    /// Draws and writes one frame of every camera (cameras without a kept
    /// image are skipped).
    pub fn write(&mut self, out: &FrameOutput) -> std::io::Result<()> {
        // Flat particle index (the merge's) to (camera, index in camera).
        let mut owner = Vec::new();
        for (k, c) in out.cameras.iter().enumerate() {
            owner.extend((0..c.particles.len()).map(|i| (k, i)));
        }
        let mut labels: Vec<Vec<(usize, u32)>> = vec![Vec::new(); out.cameras.len()];
        for r in &out.robots {
            for &p in &out.detections[r.detection].particles {
                let (k, i) = owner[p];
                labels[k].push((i, r.robot));
            }
        }
        for (k, c) in out.cameras.iter().enumerate() {
            let Some(bytes) = &c.image else { continue };
            let Some((writer, (w, h))) = self.writers[k].as_mut() else {
                continue;
            };
            let flat = Mat::new_rows_cols_with_data(*h, 3 * *w, bytes).map_err(cv)?;
            let mut image = flat.reshape(3, *h).map_err(cv)?.try_clone().map_err(cv)?;
            let at = |x: f64, y: f64| Point::new(x.round() as i32, y.round() as i32);
            for p in &c.pairs {
                imgproc::line(
                    &mut image,
                    at(p.red.x, p.red.y),
                    at(p.green.x, p.green.y),
                    Scalar::new(255.0, 255.0, 255.0, 0.0),
                    1,
                    imgproc::LINE_AA,
                    0,
                )
                .map_err(cv)?;
                imgproc::circle(
                    &mut image,
                    at(p.red.x, p.red.y),
                    7,
                    Scalar::new(0.0, 0.0, 255.0, 0.0),
                    1,
                    imgproc::LINE_AA,
                    0,
                )
                .map_err(cv)?;
                imgproc::circle(
                    &mut image,
                    at(p.green.x, p.green.y),
                    7,
                    Scalar::new(0.0, 255.0, 0.0, 0.0),
                    1,
                    imgproc::LINE_AA,
                    0,
                )
                .map_err(cv)?;
            }
            for &(i, robot) in &labels[k] {
                let (x, y) = c.pairs[i].image_position();
                let trail = self.trails[k].entry(robot).or_default();
                trail.push_back(at(x, y));
                if trail.len() > TRAIL {
                    trail.pop_front();
                }
                let points: Vector<Point> = trail.iter().copied().collect();
                let mut lines = Vector::<Vector<Point>>::new();
                lines.push(points);
                imgproc::polylines(
                    &mut image,
                    &lines,
                    false,
                    Scalar::new(0.0, 220.0, 255.0, 0.0),
                    1,
                    imgproc::LINE_AA,
                    0,
                )
                .map_err(cv)?;
                imgproc::put_text(
                    &mut image,
                    &robot.to_string(),
                    at(x + 10.0, y - 10.0),
                    imgproc::FONT_HERSHEY_SIMPLEX,
                    0.6,
                    Scalar::new(255.0, 255.0, 255.0, 0.0),
                    1,
                    imgproc::LINE_AA,
                    false,
                )
                .map_err(cv)?;
            }
            writer.write(&image).map_err(cv)?;
        }
        Ok(())
    }

    /// Closes the videos.
    pub fn finish(mut self) -> std::io::Result<Vec<PathBuf>> {
        for (writer, _) in self.writers.iter_mut().flatten() {
            writer.release().map_err(cv)?;
        }
        Ok(self.files)
    }
}
