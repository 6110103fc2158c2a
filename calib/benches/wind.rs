//! The wind-direction estimator: estimates per second in floating and in
//! fixed point over a 6 000-sample turning recording (10 turns at 10 Hz),
//! the table fit's time, and, as the peer, the plain search it replaces:
//! every 0.35 degrees of the circle evaluated for every sample.
//!
//! `cargo bench -p calib --bench wind` prints one line per measurement.

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use calib::wind::*;

/// A board in closed form with a deterministic 1 % wobble per reading.
fn recording(turns: f64) -> String {
    let reading = |i: usize, a: f64| {
        let d = (a - 60.0 * i as f64).to_radians();
        100.0 * (1.0 + 0.05 * i as f64) * (1.0 + 0.6 * (0.15 + 0.85 * d.cos().max(0.0).powf(1.5)))
    };
    let wobble = |k: usize, i: usize| {
        ((k as f64 * 12.9898 + i as f64 * 78.233).sin() * 43758.5453).fract() * 2.0 - 1.0
    };
    let mut text = String::from("t,s1,s2,s3,s4,s5,s6,angle_deg\n");
    for k in 0..(turns * 600.0) as usize {
        let t = k as f64 * 0.1;
        let a = -6.0 * t;
        let s: Vec<String> = (0..6)
            .map(|i| (reading(i, a) * (1.0 + 0.01 * wobble(k, i))).to_string())
            .collect();
        text.push_str(&format!("{t:.1},{},{a}\n", s.join(",")));
    }
    text
}

fn main() {
    let rec =
        WindBoardRecording::parse(&recording(10.0), Path::new("bench.csv")).expect("recording");
    let t = Instant::now();
    let table = fit_wind_table(&rec, AngleSource::Recorded).expect("fit");
    println!(
        "table fit of {} samples: {:.1} ms",
        rec.len(),
        t.elapsed().as_secs_f64() * 1e3
    );
    for (label, arithmetic) in [
        ("floating point", Arithmetic::Float),
        ("fixed point", Arithmetic::Fixed),
    ] {
        let rounds = 20;
        let t = Instant::now();
        for _ in 0..rounds {
            black_box(
                estimate_recording(&table, &rec, arithmetic)
                    .expect("the recording has the table's sensors"),
            );
        }
        let per_second = (rounds * rec.len()) as f64 / t.elapsed().as_secs_f64();
        println!(
            "{label}: {per_second:.0} estimates/s on one core ({:.2} us each)",
            1e6 / per_second
        );
    }
    // The peer: no prior, no successive approximation, the whole circle.
    let estimator = WindEstimator::new(&table);
    let t = Instant::now();
    let shares: Vec<Vec<f64>> = rec.raw.iter().map(|r| normalise(r)).collect();
    for q in &shares {
        let best = (0..1024)
            .map(|j| j as f64 * 360.0 / 1024.0)
            .map(|a| (a, estimator.sensor_term(q, a)))
            .fold((0.0, f64::INFINITY), |b, c| if c.1 < b.1 { c } else { b });
        black_box(best);
    }
    let per_second = shares.len() as f64 / t.elapsed().as_secs_f64();
    println!("peer (full circle every 0.35 degrees, floating point): {per_second:.0} estimates/s");
}
