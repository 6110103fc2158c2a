//! Any bytes as a SwisTrack file, strict and skipping bad lines.
#![no_main]

use std::path::Path;

use datasets::import::{parse_swistrack, SwisTrackOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    for skip_bad_lines in [false, true] {
        let options = SwisTrackOptions { skip_bad_lines, ..Default::default() };
        let _ = parse_swistrack(data, Path::new("fuzz.nmea"), &options);
    }
});
