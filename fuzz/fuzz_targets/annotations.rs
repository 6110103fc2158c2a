//! Any text as an annotations file (`analyze --annotations FILE`, the runs
//! left out of an analysis): what parses is written back and must read
//! back the same; what does not is an error naming the file and a line of
//! it, never a panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

// The module alone: the analysis crate it belongs to pulls in polars,
// which this workspace does not build (see Cargo.toml).
#[path = "../../analysis/src/annotations.rs"]
#[allow(dead_code)]
mod annotations;

use annotations::{Annotations, AnnotationsError};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let origin = Path::new("fuzz.csv");
    match Annotations::parse(text, origin) {
        Ok(parsed) => {
            let again =
                Annotations::parse(&parsed.to_csv(), origin).expect("written text reads back");
            assert_eq!(again, parsed);
            for r in &parsed.runs {
                assert_eq!(parsed.reason(&r.run_id), Some(r.reason.as_str()));
            }
        }
        Err(AnnotationsError::Line { path, line, .. }) => {
            assert_eq!(path, origin);
            assert!(line >= 1 && line <= text.lines().count().max(1));
        }
        Err(e @ AnnotationsError::Read { .. }) => panic!("parse read a file: {e}"),
    }
});
