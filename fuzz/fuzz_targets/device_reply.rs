//! Any bytes from a board, through the driver's framing and reply parsing.
#![no_main]

use devices::{Protocol, PumpProtocol, TriggerProtocol, MAX_SENTENCE_LEN};
use libfuzzer_sys::fuzz_target;
use nmea::{ChecksumPolicy, Decoder, Frame};

fuzz_target!(|data: &[u8]| {
    let mut decoder = Decoder::with_max_len(ChecksumPolicy::Required, MAX_SENTENCE_LEN);
    decoder.push(data);
    while let Some(frame) = decoder.next_frame() {
        if let Frame::Sentence(s) = frame {
            let _ = TriggerProtocol::parse_reply(&s);
            let _ = PumpProtocol::parse_reply(&s);
            let _ = TriggerProtocol::parse_command_sentence(&s);
            let _ = PumpProtocol::parse_command_sentence(&s);
        }
    }
});
