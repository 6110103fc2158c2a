//! Any bytes as a SwisTrack simulation particle file (the layout forced,
//! so every line reaches its reader), strict and skipping bad lines, in
//! both world units.
#![no_main]

use std::path::Path;

use datasets::import::{parse_swistrack, FileLayout, SwisTrackOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for (skip_bad_lines, world_unit_m) in [(false, 1.0), (true, 0.001)] {
        let options = SwisTrackOptions {
            file_layout: FileLayout::SimulationParticles,
            skip_bad_lines,
            world_unit_m,
            ..Default::default()
        };
        let _ = parse_swistrack(data, Path::new("fuzz-particles.txt"), &options);
    }
});
