//! Reading a run file back, including files cut short by a crash.
//!
//! The mcap crate's readers do the record parsing and decompression; the walk
//! over the file's records is done here because a damage report needs the
//! byte offset of every record, which those readers do not expose.

use std::borrow::Cow;
use std::collections::HashMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use mcap::records::{op, Record};
use rayon::prelude::*;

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
    /// The file read (as named to the reader).
    pub path: PathBuf,
    /// Everything that could be read: the last metadata record and every sample before any damage.
    pub run: Run,
    /// Where reading stopped before the end of the data, and why.
    pub damage: Option<Damage>,
    /// Whether the recording was finished by the writer's `finish` and the
    /// file reached its regular end. An unfinished run keeps the metadata
    /// written when recording started, with outcome `aborted` ("recording
    /// did not finish") and its duration set to its last sample's time.
    pub finished: bool,
}

/// The kind of damage a run file has.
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
    /// Cut short or corrupt.
    pub kind: DamageKind,
    /// Byte offset of the first record that could not be read.
    pub offset: u64,
    /// Size of the file in bytes.
    pub file_len: u64,
    /// What was found at `offset`.
    pub detail: String,
    /// Time of the last sample recovered, seconds since the run's start.
    pub last_sample_t: Option<f64>,
    /// Samples recovered before the damage.
    pub samples_recovered: u64,
}

impl Damage {
    /// Bytes from the damage to the end of the file: what was lost.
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

/// A run file that cannot be read at all, or (in [`ReadMode::Strict`]) has corrupt content.
#[derive(Debug, thiserror::Error)]
pub enum RunReadError {
    /// The file could not be read from disk.
    #[error("cannot read run file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file has zero bytes: the recorder died before writing anything.
    #[error("run file {path} is empty (zero bytes)")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The file does not start with the MCAP magic bytes: not a run file.
    #[error("{path} is not an MCAP file: it does not start with the MCAP magic bytes")]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// A valid MCAP file without the `plumelab.run` metadata record (another
    /// program's recording, or a run cut before its first metadata).
    #[error("{path} is an MCAP file but not a plumelab run: it has no '{METADATA_NAME}' metadata record{}", damage_suffix(.damage))]
    NoRunMetadata {
        /// The file.
        path: PathBuf,
        /// The damage that may have cut the metadata off.
        damage: Option<Damage>,
    },
    /// The run metadata record is there but its JSON is not a [`RunMetadata`].
    #[error("run file {path}: the run metadata at byte {offset} is invalid: {reason}")]
    BadMetadata {
        /// The file.
        path: PathBuf,
        /// Byte offset of the metadata record.
        offset: u64,
        /// What the JSON decoder said.
        reason: String,
    },
    /// Corrupt content (checksum, compression, an undecodable sample) in
    /// [`ReadMode::Strict`]; [`ReadMode::Salvage`] would keep what precedes it.
    #[error("run file {path}: {damage} (plumelab datasets recover keeps what is readable)")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// Where and what.
        damage: Damage,
    },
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
    let file_len = bytes.len() as u64;
    let mut scan = Scan::default();
    let mut stop = scan.walk(bytes).err();
    // Decoding the JSON samples is most of the work: chunk by chunk, in parallel.
    let decoded: Vec<_> = scan.batches.par_iter().map(decode_batch).collect();
    let mut samples = Samples::default();
    for (batch, (part, error)) in scan.batches.iter().zip(decoded) {
        let bases = samples.counts();
        samples.append(part);
        if let Some((stream, index, reason)) = error {
            let index = bases[stream as usize] + index;
            stop = Some((
                DamageKind::Corrupt,
                batch.offset,
                format!(
                    "{stream} sample {index} (in the chunk at this byte) is not valid: {reason}"
                ),
            ));
            // Nothing after the damage counts, metadata included.
            scan.metadata.retain(|(offset, _)| *offset < batch.offset);
            scan.data_end_seen = false;
            break;
        }
    }
    let damage = stop.map(|(kind, offset, detail)| Damage {
        kind,
        offset,
        file_len,
        detail,
        last_sample_t: samples.last_t,
        samples_recovered: samples.total,
    });
    if let (Some(d), ReadMode::Strict) = (&damage, mode) {
        if d.kind == DamageKind::Corrupt {
            return Err(RunReadError::Corrupt {
                path,
                damage: d.clone(),
            });
        }
    }
    let metadata_records = scan.metadata.len();
    let Some((offset, json)) = scan.metadata.pop() else {
        return Err(RunReadError::NoRunMetadata { path, damage });
    };
    let mut metadata: RunMetadata =
        serde_json::from_str(&json).map_err(|e| RunReadError::BadMetadata {
            path: path.clone(),
            offset,
            reason: e.to_string(),
        })?;
    // Only the metadata written while recording (at its start, and any
    // update on the way): the writer's `finish` never ran (a crash, or the
    // writer was dropped on an error).
    let only_initial =
        metadata.outcome == Outcome::unfinished() && (metadata_records == 1 || !scan.data_end_seen);
    if only_initial {
        metadata.duration_s = samples.last_t.unwrap_or(0.0).max(0.0);
    }
    let finished = scan.data_end_seen && !only_initial;
    tracing::debug!(
        path = %path.display(),
        samples = samples.total,
        finished,
        damaged = damage.is_some(),
        "read run file"
    );
    let mut run = Run::new(metadata);
    run.poses = samples.poses;
    run.odor = samples.odor;
    run.wind = samples.wind;
    run.device_events = samples.device_events;
    run.behaviour = samples.behaviour;
    Ok(RunFile {
        path,
        run,
        damage,
        finished,
    })
}

/// The messages of one chunk (or one message outside chunks), located in
/// their buffer: found in order by [`Scan::walk`], decoded in parallel.
struct Batch<'a> {
    /// File offset of the record, for damage reports.
    offset: u64,
    buf: Cow<'a, [u8]>,
    messages: Vec<(Stream, Range<usize>)>,
}

/// What the walk over the records found, in file order.
#[derive(Default)]
struct Scan<'a> {
    channels: HashMap<u16, Stream>,
    /// Every `plumelab.run` metadata record: (offset, json). The last wins.
    metadata: Vec<(u64, String)>,
    data_end_seen: bool,
    batches: Vec<Batch<'a>>,
}

/// Decoded samples, stream by stream.
#[derive(Default)]
struct Samples {
    poses: Vec<crate::Pose>,
    odor: Vec<crate::OdorReading>,
    wind: Vec<crate::WindReading>,
    device_events: Vec<crate::DeviceEvent>,
    behaviour: Vec<crate::BehaviourChange>,
    total: u64,
    last_t: Option<f64>,
}

impl Samples {
    /// Samples so far per stream, in `Stream` order.
    fn counts(&self) -> [usize; Stream::ALL.len()] {
        [
            self.poses.len(),
            self.odor.len(),
            self.wind.len(),
            self.device_events.len(),
            self.behaviour.len(),
        ]
    }

    fn append(&mut self, mut other: Samples) {
        self.poses.append(&mut other.poses);
        self.odor.append(&mut other.odor);
        self.wind.append(&mut other.wind);
        self.device_events.append(&mut other.device_events);
        self.behaviour.append(&mut other.behaviour);
        self.total += other.total;
        self.last_t = match (self.last_t, other.last_t) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
    }

    fn note_time(&mut self, t: f64) {
        self.total += 1;
        if t.is_finite() {
            self.last_t = Some(self.last_t.map_or(t, |l| l.max(t)));
        }
    }
}

/// Decodes a batch's samples; on an undecodable one, returns those before
/// it and (stream, index within this batch, reason).
fn decode_batch(batch: &Batch) -> (Samples, Option<(Stream, usize, String)>) {
    let mut out = Samples::default();
    let mut local = [0usize; Stream::ALL.len()];
    for (stream, range) in &batch.messages {
        let data = &batch.buf[range.clone()];
        let result = match stream {
            Stream::Poses => serde_json::from_slice(data).map(|s: crate::Pose| {
                out.poses.push(s);
                s.t
            }),
            Stream::Odor => serde_json::from_slice(data).map(|s: crate::OdorReading| {
                out.odor.push(s);
                s.t
            }),
            Stream::Wind => serde_json::from_slice(data).map(|s: crate::WindReading| {
                let t = s.t;
                out.wind.push(s);
                t
            }),
            Stream::DeviceEvents => serde_json::from_slice(data).map(|s: crate::DeviceEvent| {
                let t = s.t;
                out.device_events.push(s);
                t
            }),
            Stream::Behaviour => serde_json::from_slice(data).map(|s: crate::BehaviourChange| {
                let t = s.t;
                out.behaviour.push(s);
                t
            }),
        };
        match result {
            Ok(t) => out.note_time(t),
            Err(e) => return (out, Some((*stream, local[*stream as usize], e.to_string()))),
        }
        local[*stream as usize] += 1;
    }
    (out, None)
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

fn opcode_name(opcode: u8) -> &'static str {
    match opcode {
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

impl<'a> Scan<'a> {
    fn walk(&mut self, bytes: &'a [u8]) -> Result<(), Stop> {
        let base = mcap::MAGIC.len();
        let data = &bytes[base..];
        let mut pos = 0;
        while let Some(record) = next_record(data, &mut pos, base as u64) {
            let record = record?;
            match record.opcode {
                // Messages outside chunks are allowed by MCAP; rare.
                op::MESSAGE => {
                    if let Some(message) = self.message(record.body, 0, record.offset)? {
                        self.batches.push(Batch {
                            offset: record.offset,
                            buf: Cow::Borrowed(record.body),
                            messages: vec![message],
                        });
                    }
                    continue;
                }
                op::CHUNK => {
                    if let Record::Chunk { header, data } = parse(&record)? {
                        self.chunk(&record, &header, data)?;
                    }
                    continue;
                }
                _ => {}
            }
            match parse(&record)? {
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

    fn chunk(
        &mut self,
        record: &RawRecord,
        header: &mcap::records::ChunkHeader,
        data: Cow<'a, [u8]>,
    ) -> Result<(), Stop> {
        let corrupt = |detail: String| (DamageKind::Corrupt, record.offset, detail);
        if header.uncompressed_size > MAX_CHUNK_BYTES {
            return Err(corrupt(format!(
                "chunk declares {} uncompressed bytes",
                header.uncompressed_size
            )));
        }
        let inner: Cow<'a, [u8]> = match header.compression.as_str() {
            "" => data,
            "zstd" => zstd::bulk::decompress(&data, header.uncompressed_size as usize)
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
        let mut messages = vec![];
        let mut pos = 0;
        loop {
            let body_start = pos + 9;
            let Some(inner_record) = next_record(&inner, &mut pos, 0) else {
                break;
            };
            let inner_record =
                inner_record.map_err(|(_, _, d)| corrupt(format!("inside chunk: {d}")))?;
            if inner_record.opcode == op::MESSAGE {
                if let Some((stream, range)) =
                    self.message(inner_record.body, body_start, record.offset)?
                {
                    messages.push((stream, range));
                }
            } else {
                let parsed = parse(&inner_record)
                    .map_err(|(_, _, d)| corrupt(format!("inside chunk: {d}")))?;
                self.take(parsed, record.offset)?;
            }
        }
        if !messages.is_empty() {
            self.batches.push(Batch {
                offset: record.offset,
                buf: inner,
                messages,
            });
        }
        Ok(())
    }

    /// A message record's stream and where its data lies (`body_start` is
    /// the body's position in its buffer); `None` for channels not ours.
    fn message(
        &self,
        body: &[u8],
        body_start: usize,
        offset: u64,
    ) -> Result<Option<(Stream, Range<usize>)>, Stop> {
        // channel id (2), sequence (4), log time (8), publish time (8), data.
        const HEADER: usize = 22;
        if body.len() < HEADER {
            return Err((
                DamageKind::Corrupt,
                offset,
                format!(
                    "a message record of {} bytes is shorter than its header",
                    body.len()
                ),
            ));
        }
        let channel = u16::from_le_bytes([body[0], body[1]]);
        Ok(self
            .channels
            .get(&channel)
            .map(|&stream| (stream, body_start + HEADER..body_start + body.len())))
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
                self.metadata.push((offset, json));
            }
            _ => {}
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
