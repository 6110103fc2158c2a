//! Any bytes as a tunnel scan file, a traversing-system log and a plain
//! grid: each is refused with an error or read; what is read writes out
//! and reads back to the same scan.
#![no_main]

use std::path::Path;

use datasets::{Scan, ScanQuantity};
use libfuzzer_sys::fuzz_target;

fn round_trips(scan: &Scan) {
    let again = Scan::parse(&scan.to_csv(), Path::new("again"))
        .expect("a scan read writes a readable file");
    assert_eq!(&again, scan);
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz");
    if let Ok(scan) = Scan::parse(text, path) {
        if scan.check(path).is_ok() && scan.write(Path::new("/dev/null")).is_ok() {
            round_trips(&scan);
        }
    }
    if let Ok(scan) = Scan::import_log(text, path, ScanQuantity::WindSpeed, &[]) {
        let _ = scan.heights(ScanQuantity::WindSpeed);
    }
    if let Ok(scan) = Scan::import_grid(text, path, ScanQuantity::Odor, 0.05, &[]) {
        let _ = scan.layer(ScanQuantity::Odor, 0.05);
    }
});
