//! Median command round trip over a pseudo-terminal: the driver's STATUS
//! request to the emulated trigger box and back (`cargo bench -p devices`).
//! One pass of N requests; prints median, 90th and 99th percentiles.

use std::time::{Duration, Instant};

use devices::{EmulatedDevice, Emulator, Faults, LinkOptions, SafeState, TriggerBox};

fn main() {
    let n: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(5_000);
    let emulator =
        Emulator::spawn(EmulatedDevice::TriggerBox, Faults::default()).expect("emulator");
    let options = LinkOptions {
        reply_timeout: Duration::from_millis(200),
        ..LinkOptions::default()
    };
    let mut trigger = TriggerBox::open(emulator.path().to_str().unwrap(), options).expect("open");
    for _ in 0..100 {
        trigger.status().expect("warm-up");
    }
    let mut times: Vec<Duration> = (0..n)
        .map(|_| {
            let t0 = Instant::now();
            trigger.status().expect("status");
            t0.elapsed()
        })
        .collect();
    times.sort();
    let q = |p: f64| times[((n as f64 - 1.0) * p) as usize];
    println!(
        "trigger STATUS round trip over a pty, {n} requests: median {:?}, p90 {:?}, p99 {:?}, max {:?}",
        q(0.5),
        q(0.9),
        q(0.99),
        times[n - 1]
    );
    trigger.keep_state();
}
