//! NMEA-0183-style sentence framing, as spoken by the lab's devices and by
//! SwisTrack's logs.
//!
//! ```
//! use nmea::{Sentence, ChecksumPolicy};
//!
//! let s = Sentence::new("PARTICLE", ["3", "0.52", "1.75", "0.1"]);
//! let line = s.encode();
//! assert_eq!(line, "$PARTICLE,3,0.52,1.75,0.1*0C\r\n");
//! let back = Sentence::parse(line.trim_end(), ChecksumPolicy::Required).unwrap();
//! assert_eq!(back, s);
//! let id: u32 = back.field(0, "id").unwrap();
//! assert_eq!(id, 3);
//! ```
//!
//! The generic NMEA crates on crates.io only parse GNSS sentences, which is
//! why this small codec is written here.
//!
//! A sentence is `$NAME,field,field,...*HH` followed by CRLF or LF; `HH` is
//! the XOR of every byte between `$` and `*`, in hex (either case on input,
//! upper case on output). [`Sentence::parse`] reads one line,
//! [`Decoder`] cuts a byte stream into sentences and resynchronises after
//! garbage.

mod sentence;
mod stream;

pub use sentence::{checksum, ChecksumPolicy, NmeaError, Sentence, DEFAULT_MAX_LEN};
pub use stream::{Decoder, Frame};
