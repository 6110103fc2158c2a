//! Camera input through OpenCV: an image sequence and a lossless FFV1 video
//! written here come back pixel for pixel; bad inputs name the camera.

use opencv::core::{Mat, Size, Vector, CV_8UC3};
use opencv::prelude::*;
use opencv::{imgcodecs, videoio};
use tracker::{detect_blobs, DetectorConfig, FrameSource, InputError};

fn frame(k: usize, w: usize, h: usize) -> Vec<u8> {
    let mut bgr = vec![10u8; 3 * w * h];
    // A red square moving right, a green one moving down.
    for (x0, y0, px) in [
        (5 + 3 * k, 10, [20u8, 30, 230]),
        (40, 5 + 2 * k, [30, 220, 20]),
    ] {
        for y in y0..y0 + 3 {
            for x in x0..x0 + 3 {
                bgr[3 * (y * w + x)..3 * (y * w + x) + 3].copy_from_slice(&px);
            }
        }
    }
    bgr
}

fn mat(bgr: &[u8], w: usize, h: usize) -> Mat {
    let flat = Mat::new_rows_cols_with_data(h as i32, (3 * w) as i32, bgr).unwrap();
    let m = flat.reshape(3, h as i32).unwrap().try_clone().unwrap();
    assert_eq!(m.typ(), CV_8UC3);
    m
}

fn read_all(source: &mut FrameSource) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    while let Some(image) = source.next_frame().unwrap() {
        let mut bytes = Vec::new();
        for y in 0..image.height {
            bytes.extend_from_slice(image.row(y));
        }
        out.push(bytes);
    }
    out
}

#[test]
fn an_image_sequence_and_an_ffv1_video_read_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (64, 48);
    let frames: Vec<Vec<u8>> = (0..6).map(|k| frame(k, w, h)).collect();
    std::fs::create_dir_all(dir.path().join("frames")).unwrap();
    for (k, f) in frames.iter().enumerate() {
        let path = dir.path().join(format!("frames/{k:06}.png"));
        assert!(imgcodecs::imwrite(path.to_str().unwrap(), &mat(f, w, h), &Vector::new()).unwrap());
    }
    let mut images = FrameSource::open("cam1", "frames/%06d.png", dir.path()).unwrap();
    assert_eq!(images.size(), (w as u32, h as u32));
    assert_eq!(read_all(&mut images), frames);

    let video = dir.path().join("cam1.mkv");
    let fourcc = videoio::VideoWriter::fourcc('F', 'F', 'V', '1').unwrap();
    let mut writer = videoio::VideoWriter::new(
        video.to_str().unwrap(),
        fourcc,
        10.0,
        Size::new(w as i32, h as i32),
        true,
    )
    .unwrap();
    assert!(writer.is_opened().unwrap(), "OpenCV writes FFV1 in MKV");
    for f in &frames {
        writer.write(&mat(f, w, h)).unwrap();
    }
    writer.release().unwrap();
    let mut source = FrameSource::open("cam1", "cam1.mkv", dir.path()).unwrap();
    let back = read_all(&mut source);
    assert_eq!(back.len(), frames.len());
    assert_eq!(back, frames, "FFV1 is lossless");
    // And the detector finds the LEDs in what was read.
    let mut source = FrameSource::open("cam1", "cam1.mkv", dir.path()).unwrap();
    let image = source.next_frame().unwrap().unwrap();
    assert_eq!(detect_blobs(&image, &DetectorConfig::default()).len(), 2);
}

#[test]
fn a_missing_or_unreadable_input_names_the_camera_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let e = FrameSource::open("cam3", "nothing.mkv", dir.path()).unwrap_err();
    assert!(matches!(e, InputError::Open { .. }));
    let text = e.to_string();
    assert!(
        text.contains("camera cam3")
            && text.contains("nothing.mkv")
            && text.contains("does not exist"),
        "{text}"
    );
    std::fs::write(dir.path().join("broken.mkv"), b"not a video at all").unwrap();
    let e = FrameSource::open("cam4", "broken.mkv", dir.path()).unwrap_err();
    assert!(
        e.to_string().contains("camera cam4") && e.to_string().contains("broken.mkv"),
        "{e}"
    );
}

#[test]
fn a_gstreamer_pipeline_is_an_input() {
    // The route to GigE cameras; here GStreamer's test source (the
    // gstreamer1.0-plugins-base package, installed by the Makefile).
    let pipeline = "gst:videotestsrc num-buffers=4 ! video/x-raw,width=64,height=48 ! videoconvert ! video/x-raw,format=BGR ! appsink";
    let mut source = FrameSource::open("gige1", pipeline, std::path::Path::new("")).unwrap();
    let mut frames = 0;
    while let Some(image) = source.next_frame().unwrap() {
        assert_eq!((image.width, image.height), (64, 48));
        frames += 1;
    }
    assert_eq!(frames, 4);
}
