use crate::sentence::{ChecksumPolicy, NmeaError, Sentence, DEFAULT_MAX_LEN};

/// What the [`Decoder`] found in the byte stream.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Frame {
    /// A complete, valid sentence.
    Sentence(Sentence),
    /// A complete line that is not a valid sentence; `line` is its text (lossy UTF-8).
    Invalid {
        /// The line as received, lossy UTF-8, without its line ending
        /// (the first 40 bytes and `...` for an over-long line).
        line: String,
        /// Why it was rejected.
        error: NmeaError,
    },
    /// Bytes that were skipped while looking for the next `$` (line noise, a
    /// sentence cut short by a new `$`, or the rest of an over-long line).
    Skipped {
        /// How many bytes were skipped.
        bytes: usize,
    },
}

/// Cuts a byte stream (a serial port, a log file) into sentences.
///
/// Feed bytes with [`Decoder::push`], then take frames with
/// [`Decoder::next_frame`] until it returns `None`. Anything before a `$` is
/// skipped; a `$` inside a sentence starts a new one (the old one was cut
/// short); a line longer than the limit is dropped up to its end. The buffer
/// never grows past the limit, whatever arrives.
#[derive(Debug)]
pub struct Decoder {
    policy: ChecksumPolicy,
    max_len: usize,
    buf: Vec<u8>,
    pos: usize,
    skipping_long_line: bool,
}

impl Decoder {
    /// A decoder with the default line length limit, [`DEFAULT_MAX_LEN`].
    pub fn new(policy: ChecksumPolicy) -> Self {
        Self::with_max_len(policy, DEFAULT_MAX_LEN)
    }

    /// A decoder that drops lines longer than `max_len` bytes (line ending not counted).
    pub fn with_max_len(policy: ChecksumPolicy, max_len: usize) -> Self {
        Decoder {
            policy,
            max_len,
            buf: Vec::new(),
            pos: 0,
            skipping_long_line: false,
        }
    }

    /// Appends bytes as they arrived; they need not end on a sentence boundary.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.extend_from_slice(bytes);
    }

    /// Bytes received but not yet returned as a frame (a partial sentence).
    pub fn pending(&self) -> &[u8] {
        &self.buf[self.pos..]
    }

    /// The next complete frame in what was pushed, or `None` when only a
    /// partial sentence (or nothing) is left.
    pub fn next_frame(&mut self) -> Option<Frame> {
        let frame = self.scan();
        if self.pos > 0 && (self.pos == self.buf.len() || self.pos > 4096) {
            self.buf.drain(..self.pos);
            self.pos = 0;
        }
        frame
    }

    fn scan(&mut self) -> Option<Frame> {
        let rest = &self.buf[self.pos..];
        if self.skipping_long_line {
            match rest.iter().position(|&b| b == b'\n' || b == b'$') {
                Some(i) => {
                    let skip = if rest[i] == b'\n' { i + 1 } else { i };
                    self.skipping_long_line = false;
                    self.pos += skip;
                    return Some(Frame::Skipped { bytes: skip });
                }
                None => {
                    let n = rest.len();
                    self.pos += n;
                    return (n > 0).then_some(Frame::Skipped { bytes: n });
                }
            }
        }
        let start = match rest.iter().position(|&b| b == b'$') {
            Some(0) => 0,
            Some(i) => {
                self.pos += i;
                return Some(Frame::Skipped { bytes: i });
            }
            None => {
                // Keep nothing: there is no sentence start in what we have.
                let n = rest.len();
                self.pos += n;
                return (n > 0).then_some(Frame::Skipped { bytes: n });
            }
        };
        debug_assert_eq!(start, 0);
        let body = &rest[1..];
        let end = body.iter().position(|&b| b == b'\n' || b == b'$');
        match end {
            Some(i) if body[i] == b'$' => {
                // A new sentence starts before this one ended: this one was cut.
                self.pos += i + 1;
                Some(Frame::Skipped { bytes: i + 1 })
            }
            Some(i) => {
                let line = &rest[..i + 2];
                self.pos += i + 2;
                Some(
                    match Sentence::parse_bytes(line, self.policy, self.max_len) {
                        Ok(s) => Frame::Sentence(s),
                        Err(error) => Frame::Invalid {
                            line: String::from_utf8_lossy(line).trim_end().to_string(),
                            error,
                        },
                    },
                )
            }
            None if rest.len() > self.max_len + 2 => {
                self.skipping_long_line = true;
                let n = rest.len();
                self.pos += n;
                Some(Frame::Invalid {
                    line: String::from_utf8_lossy(&rest[..40.min(n)]).into_owned() + "...",
                    error: NmeaError::TooLong {
                        len: n,
                        limit: self.max_len,
                    },
                })
            }
            None => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn sentences(frames: Vec<Frame>) -> Vec<Sentence> {
        frames
            .into_iter()
            .filter_map(|f| match f {
                Frame::Sentence(s) => Some(s),
                _ => None,
            })
            .collect()
    }

    fn drain(d: &mut Decoder) -> Vec<Frame> {
        std::iter::from_fn(|| d.next_frame()).collect()
    }

    #[test]
    fn resynchronises_after_garbage_and_cut_sentences() {
        let mut d = Decoder::new(ChecksumPolicy::Required);
        let good = Sentence::new("TRG", ["ON"]).encode();
        d.push(b"\x00\xffnoise$TRG,O");
        d.push(good.as_bytes());
        d.push(b"$BAD*00\r\n");
        let frames = drain(&mut d);
        assert_eq!(
            sentences(frames.clone()),
            vec![Sentence::new("TRG", ["ON"])]
        );
        assert!(frames.iter().any(|f| matches!(
            f,
            Frame::Invalid {
                error: NmeaError::ChecksumMismatch { .. },
                ..
            }
        )));
        assert!(d.pending().is_empty());
    }

    #[test]
    fn partial_sentence_waits_for_more_bytes() {
        let mut d = Decoder::new(ChecksumPolicy::Required);
        let line = Sentence::new("PUMP", ["STATUS"]).encode();
        let (a, b) = line.as_bytes().split_at(5);
        d.push(a);
        assert!(drain(&mut d).is_empty());
        d.push(b);
        assert_eq!(
            sentences(drain(&mut d)),
            vec![Sentence::new("PUMP", ["STATUS"])]
        );
    }

    #[test]
    fn over_long_line_is_dropped_and_buffer_stays_bounded() {
        let mut d = Decoder::with_max_len(ChecksumPolicy::Optional, 16);
        d.push(b"$");
        for _ in 0..100 {
            d.push(&[b'A'; 64]);
            drain(&mut d);
            assert!(d.pending().len() <= 64 + 18);
        }
        d.push(b"\n$OK,1\n");
        assert_eq!(sentences(drain(&mut d)), vec![Sentence::new("OK", ["1"])]);
    }

    proptest! {
        #[test]
        fn encode_then_decode_round_trips(
            name in "[A-Z][A-Z0-9]{0,10}",
            fields in proptest::collection::vec("[a-zA-Z0-9 .:;_=/+#%&()<>?@^~-]{0,12}", 0..8),
        ) {
            // Any printable text but the framing characters '$', '*' and ','.
            let s = Sentence::new(name, fields);
            let line = s.encode();
            prop_assert_eq!(Sentence::parse(&line, ChecksumPolicy::Required).unwrap(), s.clone());
            let mut d = Decoder::new(ChecksumPolicy::Required);
            d.push(line.as_bytes());
            prop_assert_eq!(sentences(drain(&mut d)), vec![s]);
        }

        #[test]
        fn any_byte_stream_never_panics(chunks in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..200), 0..20)) {
            let mut d = Decoder::with_max_len(ChecksumPolicy::Optional, 64);
            for c in &chunks {
                d.push(c);
                let _ = drain(&mut d);
                prop_assert!(d.pending().len() <= c.len() + 66);
            }
            for c in &chunks {
                let _ = Sentence::parse_bytes(c, ChecksumPolicy::Optional, 64);
            }
        }
    }
}
