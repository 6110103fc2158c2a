//! Any bytes as a run file: strict and salvage reads must return, never panic.
#![no_main]

use datasets::runlog::{read_run_bytes, ReadMode};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // Most random inputs fail the magic check; also try them as the body of a file.
    let mut with_magic = mcap_magic().to_vec();
    with_magic.extend_from_slice(data);
    for bytes in [data, &with_magic[..]] {
        let _ = read_run_bytes(bytes, "fuzz.mcap", ReadMode::Strict);
        let _ = read_run_bytes(bytes, "fuzz.mcap", ReadMode::Salvage);
    }
});

fn mcap_magic() -> &'static [u8] {
    &[0x89, b'M', b'C', b'A', b'P', 0x30, b'\r', b'\n']
}
