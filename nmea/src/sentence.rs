use std::fmt;
use std::str::FromStr;

/// Longest line (without the line ending) accepted by default. NMEA-0183 itself
/// stops at 82 characters, but SwisTrack's particle sentences with eight
/// floating-point fields are longer.
pub const DEFAULT_MAX_LEN: usize = 512;

/// Whether a `*HH` checksum must be present on input. Output always carries one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChecksumPolicy {
    /// A sentence without `*HH` is an error.
    Required,
    /// `*HH` may be missing; when present it must match.
    Optional,
}

/// What was wrong with a sentence.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NmeaError {
    /// The line's first byte is not `$`: not a sentence, or its start was lost.
    #[error("sentence does not start with '$'")]
    MissingStart,
    /// The line is longer than the accepted limit: noise without a line
    /// ending, or a sender that does not follow the format.
    #[error("sentence is {len} bytes long, more than the limit of {limit}")]
    TooLong {
        /// Length of the line in bytes, without its line ending.
        len: usize,
        /// The limit in force ([`DEFAULT_MAX_LEN`] unless set otherwise).
        limit: usize,
    },
    /// Nothing between `$` and the first `,` or `*`.
    #[error("sentence has no name after '$'")]
    EmptyName,
    /// A control or non-ASCII byte inside the line, typically line noise.
    #[error("byte {byte:#04x} at position {position} is not printable ASCII")]
    InvalidByte {
        /// Offset of the byte in the line, the `$` being 0.
        position: usize,
        /// The offending byte.
        byte: u8,
    },
    /// No `*HH` at the end, and the policy is [`ChecksumPolicy::Required`].
    #[error("sentence has no '*HH' checksum, and this input requires one")]
    MissingChecksum,
    /// What follows the last `*` is not exactly two hex digits.
    #[error("checksum '{text}' is not two hex digits")]
    MalformedChecksum {
        /// The text after the `*`.
        text: String,
    },
    /// The sentence's stated checksum differs from the XOR of its bytes: the
    /// line was corrupted on the way.
    #[error("checksum mismatch: the sentence says {stated:02X}, its bytes give {computed:02X}")]
    ChecksumMismatch {
        /// The checksum written after `*`.
        stated: u8,
        /// The XOR of the bytes between `$` and `*`.
        computed: u8,
    },
    /// [`Sentence::field`] asked for a field past the sentence's last one.
    #[error("{name} sentence has no field {index} ({what})")]
    MissingField {
        /// The sentence's name, e.g. `PARTICLE`.
        name: String,
        /// The field's index, 0 being the first field after the name.
        index: usize,
        /// What the caller called the field, e.g. `id`.
        what: String,
    },
    /// [`Sentence::field`] could not parse a field as the type asked for.
    #[error(
        "{name} sentence field {index} ({what}) is '{value}', which is not a valid {expected}"
    )]
    BadField {
        /// The sentence's name, e.g. `PARTICLE`.
        name: String,
        /// The field's index, 0 being the first field after the name.
        index: usize,
        /// What the caller called the field, e.g. `id`.
        what: String,
        /// The field's text as received.
        value: String,
        /// What it should have been: "number", "integer", ...
        expected: &'static str,
    },
}

/// One sentence: its name (the first comma-separated word after `$`) and its fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sentence {
    /// The word after `$`, e.g. `PUMP` or `PARTICLE`.
    pub name: String,
    /// The comma-separated fields after the name, as text, without the checksum.
    pub fields: Vec<String>,
}

/// XOR of all bytes: the NMEA checksum of the text between `$` and `*`.
pub fn checksum(body: &[u8]) -> u8 {
    body.iter().fold(0, |acc, b| acc ^ b)
}

impl Sentence {
    /// A sentence from its name and fields, e.g. `Sentence::new("PUMP", ["SET", "1.20"])`.
    pub fn new<N, I, F>(name: N, fields: I) -> Self
    where
        N: Into<String>,
        I: IntoIterator<Item = F>,
        F: Into<String>,
    {
        Sentence {
            name: name.into(),
            fields: fields.into_iter().map(Into::into).collect(),
        }
    }

    /// The sentence as sent on the wire: `$NAME,f1,...*HH\r\n`. Names and
    /// fields must not contain the framing characters `$ * ,` or line breaks.
    pub fn encode(&self) -> String {
        debug_assert!(
            std::iter::once(&self.name)
                .chain(&self.fields)
                .all(|f| !f.contains(['$', '*', ',', '\r', '\n'])),
            "framing character inside a field: {self:?}"
        );
        let mut body = self.name.clone();
        for f in &self.fields {
            body.push(',');
            body.push_str(f);
        }
        format!("${body}*{:02X}\r\n", checksum(body.as_bytes()))
    }

    /// Parses one line (line ending already removed or left on: trailing CR/LF
    /// is ignored) with the default length limit.
    pub fn parse(line: &str, policy: ChecksumPolicy) -> Result<Self, NmeaError> {
        Self::parse_bytes(line.as_bytes(), policy, DEFAULT_MAX_LEN)
    }

    /// Parses one line given as bytes, with an explicit length limit.
    pub fn parse_bytes(
        line: &[u8],
        policy: ChecksumPolicy,
        max_len: usize,
    ) -> Result<Self, NmeaError> {
        let mut line = line;
        while let [rest @ .., b'\r' | b'\n'] = line {
            line = rest;
        }
        if line.len() > max_len {
            return Err(NmeaError::TooLong {
                len: line.len(),
                limit: max_len,
            });
        }
        let Some((&b'$', rest)) = line.split_first() else {
            return Err(NmeaError::MissingStart);
        };
        if let Some(position) = rest.iter().position(|b| !(0x20..0x7f).contains(b)) {
            return Err(NmeaError::InvalidByte {
                position: position + 1,
                byte: rest[position],
            });
        }
        // Printable ASCII only from here on, so the byte slices are valid UTF-8.
        let text = std::str::from_utf8(rest).expect("printable ASCII is UTF-8");
        let body = match text.rfind('*') {
            Some(star) => {
                let (body, stated) = (&text[..star], &text[star + 1..]);
                let stated =
                    parse_hex_byte(stated).ok_or_else(|| NmeaError::MalformedChecksum {
                        text: stated.to_string(),
                    })?;
                let computed = checksum(body.as_bytes());
                if stated != computed {
                    return Err(NmeaError::ChecksumMismatch { stated, computed });
                }
                body
            }
            None if policy == ChecksumPolicy::Required => return Err(NmeaError::MissingChecksum),
            None => text,
        };
        let mut parts = body.split(',');
        let name = parts.next().unwrap_or_default();
        if name.is_empty() {
            return Err(NmeaError::EmptyName);
        }
        Ok(Sentence {
            name: name.to_string(),
            fields: parts.map(str::to_string).collect(),
        })
    }

    /// Field `index` (0 is the first field after the name) parsed as `T`;
    /// `what` names the field in the error.
    pub fn field<T: FromStr>(&self, index: usize, what: &str) -> Result<T, NmeaError> {
        let value = self
            .fields
            .get(index)
            .ok_or_else(|| NmeaError::MissingField {
                name: self.name.clone(),
                index,
                what: what.to_string(),
            })?;
        value.trim().parse().map_err(|_| NmeaError::BadField {
            name: self.name.clone(),
            index,
            what: what.to_string(),
            value: value.clone(),
            expected: type_label::<T>(),
        })
    }
}

impl fmt::Display for Sentence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.encode().trim_end())
    }
}

fn parse_hex_byte(text: &str) -> Option<u8> {
    if text.len() != 2 || !text.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    u8::from_str_radix(text, 16).ok()
}

fn type_label<T>() -> &'static str {
    let name = std::any::type_name::<T>();
    match name {
        "f64" | "f32" => "number",
        "u8" | "u16" | "u32" | "u64" | "usize" => "non-negative integer",
        "i8" | "i16" | "i32" | "i64" | "isize" => "integer",
        "bool" => "boolean",
        _ => name,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_matches_a_published_gps_sentence() {
        // A sentence from the NMEA-0183 literature with its published checksum (47).
        let line = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
        let s = Sentence::parse(line, ChecksumPolicy::Required).unwrap();
        assert_eq!(s.name, "GPGGA");
        assert_eq!(s.fields.len(), 14);
        assert_eq!(s.fields[13], "");
    }

    #[test]
    fn lower_case_hex_and_lf_are_accepted() {
        let s = Sentence::new("PUMP", ["SET", "1.2"]);
        let line = s
            .encode()
            .to_lowercase()
            .replace("$pump", "$PUMP")
            .replace("set", "SET");
        let line = line.trim_end_matches("\r\n").to_string() + "\n";
        assert_eq!(Sentence::parse(&line, ChecksumPolicy::Required).unwrap(), s);
    }

    #[test]
    fn faults_have_their_own_errors() {
        use ChecksumPolicy::*;
        assert_eq!(
            Sentence::parse("PARTICLE,1", Optional),
            Err(NmeaError::MissingStart)
        );
        assert_eq!(
            Sentence::parse("$PARTICLE,1", Required),
            Err(NmeaError::MissingChecksum)
        );
        assert!(Sentence::parse("$PARTICLE,1", Optional).is_ok());
        assert!(matches!(
            Sentence::parse("$A,1*4", Optional),
            Err(NmeaError::MalformedChecksum { .. })
        ));
        assert!(matches!(
            Sentence::parse("$A,1*00", Optional),
            Err(NmeaError::ChecksumMismatch { .. })
        ));
        assert_eq!(Sentence::parse("$,1", Optional), Err(NmeaError::EmptyName));
        assert!(matches!(
            Sentence::parse("$A,\u{7}", Optional),
            Err(NmeaError::InvalidByte { position: 3, .. })
        ));
        let long = format!("${}", "A".repeat(DEFAULT_MAX_LEN));
        assert!(matches!(
            Sentence::parse(&long, Optional),
            Err(NmeaError::TooLong { .. })
        ));
    }

    #[test]
    fn field_errors_name_the_field() {
        let s = Sentence::parse("$PARTICLE,x,1.5", ChecksumPolicy::Optional).unwrap();
        let err = s.field::<u32>(0, "id").unwrap_err();
        assert_eq!(
            err.to_string(),
            "PARTICLE sentence field 0 (id) is 'x', which is not a valid non-negative integer"
        );
        assert_eq!(s.field::<f64>(1, "x").unwrap(), 1.5);
        assert!(matches!(
            s.field::<f64>(2, "y"),
            Err(NmeaError::MissingField { index: 2, .. })
        ));
    }
}
