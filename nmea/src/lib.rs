//! NMEA-0183-style sentence framing, as spoken by the lab's devices and by
//! SwisTrack's logs.
//!
//! - [`Sentence`]: one sentence, `$NAME,field,field,...*HH`; [`Sentence::parse`]
//!   reads one line, [`Sentence::encode`] writes one, [`Sentence::field`]
//!   parses a field and names it in the error.
//! - [`Decoder`]: cuts a byte stream (a serial port, a log file) into
//!   [`Frame`]s and resynchronises after garbage, with a bounded buffer.
//! - [`NmeaError`]: what was wrong with a line.
//!
//! ```
//! use nmea::{ChecksumPolicy, Decoder, Frame, Sentence};
//!
//! let s = Sentence::new("PARTICLE", ["3", "0.52", "1.75", "0.1"]);
//! let line = s.encode();
//! assert_eq!(line, "$PARTICLE,3,0.52,1.75,0.1*0C\r\n");
//! let back = Sentence::parse(line.trim_end(), ChecksumPolicy::Required).unwrap();
//! assert_eq!(back, s);
//! let id: u32 = back.field(0, "id").unwrap();
//! assert_eq!(id, 3);
//!
//! // A stream: noise before the sentence is skipped, the sentence comes out whole.
//! let mut decoder = Decoder::new(ChecksumPolicy::Required);
//! decoder.push(b"noise");
//! decoder.push(line.as_bytes());
//! assert_eq!(decoder.next_frame(), Some(Frame::Skipped { bytes: 5 }));
//! assert_eq!(decoder.next_frame(), Some(Frame::Sentence(s)));
//! assert_eq!(decoder.next_frame(), None);
//! ```
//!
//! The generic NMEA crates on crates.io only parse GNSS sentences, which is
//! why this small codec is written here.
//!
//! A sentence is `$NAME,field,field,...*HH` followed by CRLF or LF; `HH` is
//! the XOR of every byte between `$` and `*`, in hex (either case on input,
//! upper case on output).

#![deny(missing_docs)]

mod sentence;
mod stream;

pub use sentence::{checksum, ChecksumPolicy, NmeaError, Sentence, DEFAULT_MAX_LEN};
pub use stream::{Decoder, Frame};
