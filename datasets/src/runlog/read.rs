//! Reading a run file back, including files cut short by a crash.
//!
//! The mcap crate's readers do the record parsing and decompression; the walk
//! over the file's records is done here because a damage report needs the
//! byte offset of every record, which those readers do not expose.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use mcap::records::Record;
use serde::Deserialize;

use super::METADATA_NAME;
use crate::model::{Outcome, Run, RunMetadata, Stream};

/// How to treat damage in the middle of a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadMode {
    /// A file cut short still reads (with a [`Damage`] report); corrupt
    /// content (a bad checksum, undecodable data) is an error.
    Strict,
    /// Keep everything before the first damage of any kind and report it.
    /// This is what `plumelab datasets recover` uses.
    Salvage,
}

/// A run read from a file, and what (if anything) could not be read.
#[derive(Debug, Clone)]
pub struct RunFile {
    pub path: PathBuf,
    pub run: Run,
    /// Where reading stopped before the end of the data, and why.
    pub damage: Option<Damage>,
    /// Whether the recording was finished by the writer's `finish` and the
    /// file reached its regular end. An unfinished run keeps the metadata
    /// written when recording started, with outcome `aborted` ("recording
    /// did not finish") and its duration set to its last sample's time.
    pub finished: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DamageKind {
    /// The file ends inside a record: a crash or a copy cut short.
    Truncated,
    /// A record's content is invalid (checksum mismatch, bad compression,
    /// undecodable sample).
    Corrupt,
}

/// What was lost, in words a user can act on.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Damage {
    pub kind: DamageKind,
    /// Byte offset of the first record that could not be read.
    pub offset: u64,
    pub file_len: u64,
    /// What was found at `offset`.
    pub detail: String,
    /// Time of the last sample recovered, seconds since the run's start.
    pub last_sample_t: Option<f64>,
    /// Samples recovered before the damage.
    pub samples_recovered: u64,
}

impl Damage {
    pub fn bytes_unread(&self) -> u64 {
        self.file_len.saturating_sub(self.offset)
    }
}

impl fmt::Display for Damage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            DamageKind::Truncated => "file is cut short",
            DamageKind::Corrupt => "file is corrupt",
        };
        write!(
            f,
            "{what} at byte {} of {}: {}; ",
            self.offset, self.file_len, self.detail
        )?;
        write!(f, "{} samples recovered", self.samples_recovered)?;
        match self.last_sample_t {
            Some(t) => write!(f, " up to t = {t:.3} s")?,
            None => write!(f, " (none)")?,
        }
        write!(f, ", the last {} bytes are lost", self.bytes_unread())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RunReadError {
    #[error("cannot read run file {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("run file {path} is empty (zero bytes)")]
    Empty { path: PathBuf },
    #[error("{path} is not an MCAP file: it does not start with the MCAP magic bytes")]
    NotMcap { path: PathBuf },
    #[error("{path} is an MCAP file but not a plumelab run: it has no '{METADATA_NAME}' metadata record{}", damage_suffix(.damage))]
    NoRunMetadata {
        path: PathBuf,
        damage: Option<Damage>,
    },
    #[error("run file {path}: the run metadata at byte {offset} is invalid: {reason}")]
    BadMetadata {
        path: PathBuf,
        offset: u64,
        reason: String,
    },
    #[error("run file {path}: {damage} (plumelab datasets recover keeps what is readable)")]
    Corrupt { path: PathBuf, damage: Damage },
}

fn damage_suffix(damage: &Option<Damage>) -> String {
    damage
        .as_ref()
        .map(|d| format!(" ({d})"))
        .unwrap_or_default()
}

/// Reads the run file at `path`.
pub fn read_run(path: impl AsRef<Path>, mode: ReadMode) -> Result<RunFile, RunReadError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| RunReadError::Io {
        path: path.into(),
        source,
    })?;
    read_run_bytes(&bytes, path, mode)
}

/// Reads a run file held in memory; `path` names it in errors.
pub fn read_run_bytes(
    bytes: &[u8],
    path: impl AsRef<Path>,
    mode: ReadMode,
) -> Result<RunFile, RunReadError> {
    let path = path.as_ref().to_path_buf();
    if bytes.is_empty() {
        return Err(RunReadError::Empty { path });
    }
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(RunReadError::NotMcap { path });
    }
    let mut state = ReadState::default();
    let outcome = state.walk(bytes);
    let file_len = bytes.len() as u64;
    let damage = outcome.err().map(|(kind, offset, detail)| Damage {
        kind,
        offset,
        file_len,
        detail,
        last_sample_t: state.last_t,
        samples_recovered: state.samples,
    });
    if let (Some(d), ReadMode::Strict) = (&damage, mode) {
        if d.kind == DamageKind::Corrupt {
            return Err(RunReadError::Corrupt {
                path,
                damage: d.clone(),
            });
        }
    }
    let Some((offset, json)) = state.metadata_json.take() else {
        return Err(RunReadError::NoRunMetadata { path, damage });
    };
    let mut metadata: RunMetadata =
        serde_json::from_str(&json).map_err(|e| RunReadError::BadMetadata {
            path: path.clone(),
            offset,
            reason: e.to_string(),
        })?;
    // Only the metadata written when recording started: the writer's
    // `finish` never ran (a crash, or the writer was dropped on an error).
    let only_initial = state.metadata_records == 1 && metadata.outcome == Outcome::unfinished();
    if only_initial {
        metadata.duration_s = state.last_t.unwrap_or(0.0).max(0.0);
    }
    let finished = state.data_end_seen && !only_initial;
    tracing::debug!(
        path = %path.display(),
        samples = state.samples,
        finished,
        damaged = damage.is_some(),
        "read run file"
    );
    let mut run = Run::new(metadata);
    run.poses = state.poses;
    run.odor = state.odor;
    run.wind = state.wind;
    run.device_events = state.device_events;
    Ok(RunFile {
        path,
        run,
        damage,
        finished,
    })
}

#[derive(Default)]
struct ReadState {
    channels: HashMap<u16, Stream>,
    metadata_json: Option<(u64, String)>,
    metadata_records: usize,
    data_end_seen: bool,
    poses: Vec<crate::Pose>,
    odor: Vec<crate::OdorReading>,
    wind: Vec<crate::WindReading>,
    device_events: Vec<crate::DeviceEvent>,
    samples: u64,
    last_t: Option<f64>,
}

type Stop = (DamageKind, u64, String);

/// Largest chunk we are willing to decompress; a larger declared size is
/// taken as corruption rather than an allocation request.
const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// One record's framing: opcode (1 byte), body length (u64 LE), body.
struct RawRecord<'a> {
    offset: u64,
    opcode: u8,
    body: &'a [u8],
}

/// Walks the records in `buf` (which starts at file offset `base`).
/// Returns the records and, if the buffer ends inside a record, where.
fn next_record<'a>(
    buf: &'a [u8],
    pos: &mut usize,
    base: u64,
) -> Option<Result<RawRecord<'a>, Stop>> {
    let rest = &buf[*pos..];
    if rest.is_empty() {
        return None;
    }
    let offset = base + *pos as u64;
    if rest.len() < 9 {
        return Some(Err((
            DamageKind::Truncated,
            offset,
            format!("only {} bytes of a 9-byte record header remain", rest.len()),
        )));
    }
    let opcode = rest[0];
    let len = u64::from_le_bytes(rest[1..9].try_into().expect("8 bytes"));
    let available = (rest.len() - 9) as u64;
    if len > available {
        return Some(Err((
            DamageKind::Truncated,
            offset,
            format!(
                "a {} record declares {len} bytes but only {available} remain",
                opcode_name(opcode)
            ),
        )));
    }
    let body = &rest[9..9 + len as usize];
    *pos += 9 + len as usize;
    Some(Ok(RawRecord {
        offset,
        opcode,
        body,
    }))
}

fn opcode_name(op: u8) -> &'static str {
    use mcap::records::op;
    match op {
        op::HEADER => "header",
        op::FOOTER => "footer",
        op::SCHEMA => "schema",
        op::CHANNEL => "channel",
        op::MESSAGE => "message",
        op::CHUNK => "chunk",
        op::MESSAGE_INDEX => "message index",
        op::CHUNK_INDEX => "chunk index",
        op::ATTACHMENT => "attachment",
        op::METADATA => "metadata",
        op::DATA_END => "data end",
        _ => "unknown",
    }
}

impl ReadState {
    fn walk(&mut self, bytes: &[u8]) -> Result<(), Stop> {
        let base = mcap::MAGIC.len();
        let data = &bytes[base..];
        let mut pos = 0;
        while let Some(record) = next_record(data, &mut pos, base as u64) {
            let record = record?;
            let parsed = parse(&record)?;
            match parsed {
                Record::Chunk { header, data } => self.read_chunk(&record, &header, &data)?,
                Record::DataEnd(_) => {
                    // The summary after this point only indexes what we
                    // already read; it only matters whether it is whole.
                    self.data_end_seen = true;
                    if bytes.len() < 2 * base || !bytes.ends_with(mcap::MAGIC) {
                        return Err((
                            DamageKind::Truncated,
                            (base + pos) as u64,
                            "the summary section after the data is cut (all samples are intact; tools that need the index may fail)".into(),
                        ));
                    }
                    return Ok(());
                }
                other => self.take(other, record.offset)?,
            }
        }
        Err((
            DamageKind::Truncated,
            bytes.len() as u64,
            "the file ends before its data-end record (recording did not finish)".to_string(),
        ))
    }

    fn read_chunk(
        &mut self,
        record: &RawRecord,
        header: &mcap::records::ChunkHeader,
        data: &[u8],
    ) -> Result<(), Stop> {
        let corrupt = |detail: String| (DamageKind::Corrupt, record.offset, detail);
        if header.uncompressed_size > MAX_CHUNK_BYTES {
            return Err(corrupt(format!(
                "chunk declares {} uncompressed bytes",
                header.uncompressed_size
            )));
        }
        let inner: std::borrow::Cow<[u8]> = match header.compression.as_str() {
            "" => data.into(),
            "zstd" => zstd::bulk::decompress(data, header.uncompressed_size as usize)
                .map_err(|e| corrupt(format!("chunk does not decompress: {e}")))?
                .into(),
            other => {
                return Err(corrupt(format!(
                    "chunk uses compression '{other}', which plumelab cannot read"
                )))
            }
        };
        if inner.len() as u64 != header.uncompressed_size {
            return Err(corrupt(format!(
                "chunk decompresses to {} bytes, its header says {}",
                inner.len(),
                header.uncompressed_size
            )));
        }
        if header.uncompressed_crc != 0 {
            let crc = crc32fast::hash(&inner);
            if crc != header.uncompressed_crc {
                return Err(corrupt(format!(
                    "chunk checksum mismatch (stored {:08x}, computed {crc:08x})",
                    header.uncompressed_crc
                )));
            }
        }
        let mut pos = 0;
        while let Some(inner_record) = next_record(&inner, &mut pos, 0) {
            let inner_record =
                inner_record.map_err(|(_, _, d)| corrupt(format!("inside chunk: {d}")))?;
            let parsed =
                parse(&inner_record).map_err(|(_, _, d)| corrupt(format!("inside chunk: {d}")))?;
            self.take(parsed, record.offset)?;
        }
        Ok(())
    }

    fn take(&mut self, record: Record, offset: u64) -> Result<(), Stop> {
        match record {
            Record::Channel(channel) => {
                if let Some(stream) = Stream::from_topic(&channel.topic) {
                    self.channels.insert(channel.id, stream);
                }
            }
            Record::Metadata(m) if m.name == METADATA_NAME => {
                let json = m.metadata.get("json").cloned().ok_or_else(|| {
                    (
                        DamageKind::Corrupt,
                        offset,
                        format!("'{METADATA_NAME}' metadata has no 'json' key"),
                    )
                })?;
                self.metadata_json = Some((offset, json));
                self.metadata_records += 1;
            }
            Record::Message { header, data } => {
                if let Some(&stream) = self.channels.get(&header.channel_id) {
                    self.decode(stream, &data, offset)?;
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn decode(&mut self, stream: Stream, data: &[u8], offset: u64) -> Result<(), Stop> {
        fn parse_sample<'a, T: Deserialize<'a>>(
            data: &'a [u8],
            stream: Stream,
            index: usize,
            offset: u64,
        ) -> Result<T, Stop> {
            serde_json::from_slice(data).map_err(|e| {
                (
                    DamageKind::Corrupt,
                    offset,
                    format!(
                        "{stream} sample {index} (in the chunk at this byte) is not valid: {e}"
                    ),
                )
            })
        }
        let t = match stream {
            Stream::Poses => {
                let s: crate::Pose = parse_sample(data, stream, self.poses.len(), offset)?;
                self.poses.push(s);
                s.t
            }
            Stream::Odor => {
                let s: crate::OdorReading = parse_sample(data, stream, self.odor.len(), offset)?;
                self.odor.push(s);
                s.t
            }
            Stream::Wind => {
                let s: crate::WindReading = parse_sample(data, stream, self.wind.len(), offset)?;
                self.wind.push(s);
                s.t
            }
            Stream::DeviceEvents => {
                let s: crate::DeviceEvent =
                    parse_sample(data, stream, self.device_events.len(), offset)?;
                let t = s.t;
                self.device_events.push(s);
                t
            }
        };
        self.samples += 1;
        if t.is_finite() {
            self.last_t = Some(self.last_t.map_or(t, |l: f64| l.max(t)));
        }
        Ok(())
    }
}

fn parse<'a>(record: &RawRecord<'a>) -> Result<Record<'a>, Stop> {
    mcap::parse_record(record.opcode, record.body).map_err(|e| {
        (
            DamageKind::Corrupt,
            record.offset,
            format!("{} record does not parse: {e}", opcode_name(record.opcode)),
        )
    })
}
