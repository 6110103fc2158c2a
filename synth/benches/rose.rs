//! Rose-pattern calibration on the lab's synthetic pattern (52 circles,
//! about 60 000 odometry samples, six cameras with 3 000-5 000 samples
//! each): reading the files, the reconstruction (crossings, linear start,
//! sparse Levenberg-Marquardt with the odometry factors), the six Tsai
//! fits, and the joint refinement. The budget: reconstruction plus six fits
//! within 30 s on the 2-core machine (the thesis: "a few seconds" for the
//! reconstruction, minutes of PSO per camera).
//!
//! `cargo bench -p synth --bench rose [-- REPEATS]` prints one line per step
//! (median of the repeats).

use std::time::Instant;

use calib::rose::{calibrate_cameras, reconstruct, refine_jointly, RoseOptions, RoseRecording};
use calib::tsai::Distortion;
use synth::{lab_cameras, simulate_rose, write_rose, RosePlan};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(3);
    let dir = tempfile::tempdir().expect("temporary folder");
    let cameras = lab_cameras();
    let plan = RosePlan::lab(1);
    let (mut simulate, mut read, mut rec_s, mut fits, mut joint) =
        (vec![], vec![], vec![], vec![], vec![]);
    let mut last = None;
    for _ in 0..repeats {
        let t = Instant::now();
        let recording = simulate_rose(&cameras, &plan).expect("a valid plan");
        write_rose(dir.path(), &cameras, &plan, &recording).expect("written");
        simulate.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let session = RoseRecording::read(&dir.path().join("rose.toml")).expect("session");
        read.push(t.elapsed().as_secs_f64());
        let options = RoseOptions::new(session.wheel_base_m());
        let t = Instant::now();
        let mut rec = reconstruct(&session, &options).expect("reconstruction");
        rec_s.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let mut cals = calibrate_cameras(&session, &rec, Distortion::K1, 0).expect("fits");
        fits.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        refine_jointly(&session, &mut rec, &mut cals, &options);
        joint.push(t.elapsed().as_secs_f64());
        last = Some((session, rec));
    }
    let (session, rec) = last.expect("one repeat");
    let samples: usize = session.cameras.iter().map(|c| c.samples.len()).sum();
    println!(
        "pattern: {} circles, {} odometry samples, {} camera samples, {} crossings, {} unknowns",
        rec.circles.len(),
        session.odometry.len(),
        samples,
        rec.crossings.len(),
        3 * rec.circles.len() + 2
    );
    println!("simulate and write:      {:8.3} s", median(simulate));
    println!("read the files:          {:8.3} s", median(read));
    let (r, f) = (median(rec_s), median(fits));
    println!(
        "reconstruction:          {:8.3} s ({} iterations)",
        r, rec.iterations
    );
    println!(
        "six Tsai fits:           {:8.3} s (in parallel on {} cores)",
        f,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!("reconstruction + fits:   {:8.3} s (budget 30 s)", r + f);
    println!("joint refinement:        {:8.3} s", median(joint));
}
