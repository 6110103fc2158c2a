//! Any bytes as a wind-board recording, a wind table (TOML) and a firmware
//! table (binary); what parses is fitted and estimated with.
#![no_main]

use std::path::Path;

use calib::wind::{
    estimate_recording, fit_wind_table, from_binary, AngleSource, Arithmetic, WindBoardRecording,
    WindTable,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = from_binary(data);
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz");
    let table = WindTable::parse(text, path).ok();
    if let Ok(rec) = WindBoardRecording::parse(text, path) {
        if rec.len() <= 2_000 {
            let _ = fit_wind_table(
                &rec,
                AngleSource::TurnRate {
                    rate_deg_s: 6.0,
                    start_deg: 0.0,
                },
            );
            if let Ok(fitted) = fit_wind_table(&rec, AngleSource::Recorded) {
                let _ = estimate_recording(&fitted, &rec, Arithmetic::Fixed);
            }
        }
        if let Some(table) = &table {
            let _ = estimate_recording(table, &rec, Arithmetic::Float);
        }
    }
});
