//! Any byte stream, fed in pieces, through the sentence decoder.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nmea::{ChecksumPolicy, Decoder};

fuzz_target!(|data: &[u8]| {
    let mut decoder = Decoder::with_max_len(ChecksumPolicy::Optional, 64);
    for piece in data.chunks(7) {
        decoder.push(piece);
        while decoder.next_frame().is_some() {}
        assert!(decoder.pending().len() <= 7 + 66);
    }
    let _ = nmea::Sentence::parse_bytes(data, ChecksumPolicy::Required, 512);
});
