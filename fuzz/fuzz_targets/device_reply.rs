//! Any bytes from a board, through the driver's framing and reply parsing.
#![no_main]

use devices::protocol::{Protocol, Pump, Trigger, MAX_SENTENCE_LEN};
use libfuzzer_sys::fuzz_target;
use nmea::{ChecksumPolicy, Decoder, Frame};

fuzz_target!(|data: &[u8]| {
    let mut decoder = Decoder::with_max_len(ChecksumPolicy::Required, MAX_SENTENCE_LEN);
    decoder.push(data);
    while let Some(frame) = decoder.next_frame() {
        if let Frame::Sentence(s) = frame {
            let _ = Trigger::parse_reply(&s);
            let _ = Pump::parse_reply(&s);
            let _ = Trigger::parse_command_sentence(&s);
            let _ = Pump::parse_command_sentence(&s);
        }
    }
});
