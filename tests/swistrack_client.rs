//! The live stream as SwisTrack's own clients read it: a client that frames
//! by `$STEP_START` / `$STEP_STOP` exactly as SwisTrack's C example does
//! (`Examples/OutputProcessing/NMEAParserC` in SwisTrack's repository: the
//! parser states of `nmea_parser.c`, the frame count of `example-stdin.c`),
//! written again here in Rust, fed by `plumelab track --nmea-tcp` tracking
//! the five-robot video of `tests/tracking.rs`. Every frame must arrive
//! whole: the particles between its `$STEP_START` and `$STEP_STOP` are the
//! poses the same run wrote into its run file for that frame.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};

use lab::CaptureManifest;

mod common;
use common::s;
#[path = "common/scripted.rs"]
mod scripted;
use scripted::{scripted_video, truth};

/// `nmea_parser.h`: the receive buffer (a message's characters, and a NUL
/// ending each of its parts) and the most arguments. The C parser checks
/// neither: a longer message overruns them.
const RECEIVE_BUFFER_SIZE: usize = 128;
const ARGUMENTS_MAX: usize = 16;

const HEX: &[u8; 16] = b"0123456789ABCDEF";

/// What the C parser calls its hooks with.
#[derive(Debug, Clone, PartialEq)]
enum Hook {
    /// `hook_process_message`: the command, the arguments, whether the
    /// message carried its checksum.
    Message {
        command: String,
        arguments: Vec<String>,
        with_checksum: bool,
    },
    /// `hook_process_message_checksum_error`.
    ChecksumError { command: String },
    /// `hook_process_unrecognized_char`: a byte outside any message.
    Unrecognized(u8),
}

/// `enum eNMEAParserState`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    None,
    Argument,
    Checksum1,
    Checksum2,
    Checksum2Discard,
}

/// `nmea_parser_process_data`'s state machine, byte by byte.
struct NmeaParser {
    state: State,
    /// The message's parts: its command, then its arguments.
    parts: Vec<Vec<u8>>,
    /// `receive_buffer_cur`.
    buffer_cur: usize,
    /// C's `int checksum`, XOR of the bytes between `$` and `*`.
    checksum: i32,
    /// Messages that would have overrun the C parser's buffers.
    overruns: Vec<String>,
}

impl NmeaParser {
    fn new() -> Self {
        NmeaParser {
            state: State::None,
            parts: Vec::new(),
            buffer_cur: 0,
            checksum: 0,
            overruns: Vec::new(),
        }
    }

    /// One more byte into `receive_buffer` (a character or a NUL).
    fn store(&mut self) {
        if self.buffer_cur >= RECEIVE_BUFFER_SIZE {
            let command = String::from_utf8_lossy(&self.parts[0]).into_owned();
            if self.overruns.last() != Some(&command) {
                self.overruns.push(command);
            }
        }
        self.buffer_cur += 1;
    }

    fn message(&self, with_checksum: bool) -> Hook {
        let text = |p: &Vec<u8>| String::from_utf8_lossy(p).into_owned();
        Hook::Message {
            command: text(&self.parts[0]),
            arguments: self.parts[1..].iter().map(text).collect(),
            with_checksum,
        }
    }

    fn checksum_error(&self) -> Hook {
        Hook::ChecksumError {
            command: String::from_utf8_lossy(&self.parts[0]).into_owned(),
        }
    }

    fn process_data(&mut self, buffer: &[u8], hooks: &mut Vec<Hook>) {
        for &byte in buffer {
            // C's `char inchar` is signed on the lab's PCs: a byte above
            // 0x7F enters the checksum sign-extended.
            let inchar = byte as i8 as i32;
            match self.state {
                State::None => {
                    if byte == b'$' {
                        self.buffer_cur = 0;
                        self.parts = vec![Vec::new()];
                        self.checksum = 0;
                        self.state = State::Argument;
                    } else {
                        hooks.push(Hook::Unrecognized(byte));
                    }
                }
                State::Argument => match byte {
                    b',' => {
                        self.checksum ^= inchar;
                        self.store();
                        if self.parts.len() > ARGUMENTS_MAX {
                            self.overruns.push(format!(
                                "{} with more than {ARGUMENTS_MAX} arguments",
                                String::from_utf8_lossy(&self.parts[0])
                            ));
                        }
                        self.parts.push(Vec::new());
                    }
                    b'*' => {
                        self.store();
                        self.state = State::Checksum1;
                    }
                    b'\n' | b'\r' => {
                        self.store();
                        hooks.push(self.message(false));
                        self.state = State::None;
                    }
                    _ => {
                        self.store();
                        self.parts.last_mut().expect("a part").push(byte);
                        self.checksum ^= inchar;
                    }
                },
                State::Checksum1 => {
                    let expected = HEX[((self.checksum >> 4) & 0xF) as usize];
                    if byte == b'\n' {
                        hooks.push(self.checksum_error());
                        self.state = State::None;
                    } else if byte == expected {
                        self.state = State::Checksum2;
                    } else {
                        hooks.push(self.checksum_error());
                        self.state = State::Checksum2Discard;
                    }
                }
                State::Checksum2 => {
                    let expected = HEX[(self.checksum & 0xF) as usize];
                    if byte == expected {
                        hooks.push(self.message(true));
                    } else {
                        hooks.push(self.checksum_error());
                    }
                    self.state = State::None;
                }
                State::Checksum2Discard => self.state = State::None,
            }
        }
    }
}

/// C's `atoi`: leading blanks, a sign, digits up to the first other byte.
fn atoi(text: &str) -> i64 {
    let text = text.trim_start();
    let (sign, digits) = match text.as_bytes().first() {
        Some(b'-') => (-1, &text[1..]),
        Some(b'+') => (1, &text[1..]),
        _ => (1, text),
    };
    sign * digits
        .bytes()
        .take_while(u8::is_ascii_digit)
        .fold(0i64, |n, d| n * 10 + i64::from(d - b'0'))
}

/// What `example-stdin.c` makes of the messages, in the order it would
/// print them.
#[derive(Debug, Clone, PartialEq)]
enum Printed {
    /// `Got %d particle(s) for frame %d` at a `$STEP_STOP`; here with the
    /// particles' ids (`argument[0]`) too.
    Frame {
        number: i64,
        particles: usize,
        ids: Vec<u32>,
    },
    /// `Unknown message '%s' received!`; here with its arguments.
    Unknown {
        command: String,
        arguments: Vec<String>,
    },
}

/// `example-stdin.c`'s `nmea_process_message`.
#[derive(Default)]
struct ExampleClient {
    framenumber: i64,
    particle_messages_count: usize,
    ids: Vec<u32>,
    printed: Vec<Printed>,
}

impl ExampleClient {
    fn process_message(&mut self, command: &str, arguments: &[String]) {
        match command {
            "STEP_START" => {
                self.framenumber = 0;
                self.particle_messages_count = 0;
                self.ids.clear();
            }
            "FRAMENUMBER" => self.framenumber = arguments.first().map_or(0, |a| atoi(a)),
            "PARTICLE" => {
                self.particle_messages_count += 1;
                self.ids.extend(arguments.first().map(|a| atoi(a) as u32));
            }
            "STEP_STOP" => self.printed.push(Printed::Frame {
                number: self.framenumber,
                particles: self.particle_messages_count,
                ids: self.ids.clone(),
            }),
            _ => self.printed.push(Printed::Unknown {
                command: command.to_string(),
                arguments: arguments.to_vec(),
            }),
        }
    }
}

#[test]
fn swistracks_c_client_gets_every_frame_whole_from_track() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = scripted_video(tmp.path());
    let session_path = dir.join("session.toml");
    let frame_rate_hz = CaptureManifest::read(&session_path).unwrap().frame_rate_hz;
    let run = tmp.path().join("tracked.mcap");
    // Port 0: the tracker takes a free one and says which.
    let mut child = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args([
            "track",
            "--session",
            s(&session_path),
            "--out",
            s(&run),
            "--nmea-tcp",
            "0",
            "--nmea-wait-s",
            "120",
            "--json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut said = String::new();
    let port: u16 = loop {
        let mut line = String::new();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "track ended without serving NMEA: {said}"
        );
        said += &line;
        if let Some(port) = line.trim().strip_prefix("NMEA stream on TCP port ") {
            break port.parse().unwrap();
        }
    };
    let rest_of_stderr = std::thread::spawn(move || {
        let mut rest = String::new();
        stderr.read_to_string(&mut rest).unwrap();
        rest
    });

    // As example-stdin.c: read up to 128 bytes at a time, hand them to the
    // parser, until the stream ends (the tracker exits).
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    let mut parser = NmeaParser::new();
    let mut hooks = Vec::new();
    let mut buffer = [0u8; 128];
    let mut bytes = 0;
    loop {
        let len = stream.read(&mut buffer).unwrap();
        if len == 0 {
            break;
        }
        bytes += len;
        parser.process_data(&buffer[..len], &mut hooks);
    }
    let status = child.wait().unwrap();
    let mut stdout = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    let stderr = said + &rest_of_stderr.join().unwrap();
    assert!(status.success(), "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(&stdout).unwrap();

    // The parser's view: whole messages with right checksums, nothing in
    // between but line ends, nothing beyond the C buffers.
    assert_eq!(
        parser.state,
        State::None,
        "the stream ends inside a message"
    );
    assert!(parser.overruns.is_empty(), "{:?}", parser.overruns);
    let mut client = ExampleClient::default();
    let mut messages = 0;
    for hook in &hooks {
        match hook {
            Hook::Message {
                command,
                arguments,
                with_checksum,
            } => {
                assert!(with_checksum, "${command} without a checksum");
                client.process_message(command, arguments);
                messages += 1;
            }
            Hook::ChecksumError { command } => panic!("${command}: checksum error"),
            Hook::Unrecognized(byte) => assert!(
                matches!(byte, b'\r' | b'\n'),
                "byte {byte:#04x} outside a message"
            ),
        }
    }

    // The client's view: the run started, 80 frames, the run stopped.
    let printed = &client.printed;
    let unknown = |p: &Printed| match p {
        Printed::Unknown { command, arguments } => Some((command.clone(), arguments.clone())),
        Printed::Frame { .. } => None,
    };
    let frames: Vec<(i64, usize, Vec<u32>)> = printed
        .iter()
        .filter_map(|p| match p {
            Printed::Frame {
                number,
                particles,
                ids,
            } => Some((*number, *particles, ids.clone())),
            Printed::Unknown { .. } => None,
        })
        .collect();
    assert_eq!(summary["frames"], 80);
    assert_eq!(frames.len(), 80, "{printed:?}");
    assert_eq!(printed.len(), 84, "{printed:?}");
    let time = |arguments: &[String]| {
        assert_eq!(arguments.len(), 1, "{arguments:?}");
        chrono::NaiveDateTime::parse_from_str(&arguments[0], "%a %b %e %H:%M:%S %Y")
            .unwrap_or_else(|e| panic!("'{}' is not C's %c: {e}", arguments[0]))
    };
    let (command, arguments) = unknown(&printed[0]).expect("the run starts");
    assert_eq!(command, "START");
    time(&arguments);
    assert_eq!(unknown(&printed[1]), Some(("TRIGGER_START".into(), vec![])));
    assert_eq!(unknown(&printed[82]), Some(("TRIGGER_STOP".into(), vec![])));
    let (command, arguments) = unknown(&printed[83]).expect("the run stops");
    assert_eq!(command, "STOP");
    time(&arguments);

    // Each frame whole: the robots the run file has for that frame.
    let tracked = datasets::runlog::read_run(&run, datasets::runlog::ReadMode::Strict)
        .unwrap()
        .run;
    let mut in_run: BTreeMap<i64, Vec<u32>> = (0..80).map(|f| (f, Vec::new())).collect();
    for p in &tracked.poses {
        let frame = (p.t * frame_rate_hz).round() as i64;
        in_run
            .get_mut(&frame)
            .expect("a frame of the video")
            .push(p.robot);
    }
    let truth = truth(&dir.join("truth.csv"));
    for (k, (number, particles, ids)) in frames.iter().enumerate() {
        assert_eq!(*number, k as i64, "frames in order, none twice");
        let mut ids = ids.clone();
        ids.sort_unstable();
        let mut expected = in_run[number].clone();
        expected.sort_unstable();
        assert_eq!(*particles, expected.len(), "frame {number}");
        assert_eq!(ids, expected, "frame {number}: the particles' ids");
        let robots_in_truth = truth.keys().filter(|(f, _)| *f as i64 == *number).count();
        assert!(*particles <= robots_in_truth, "frame {number}");
    }
    let particles: usize = frames.iter().map(|f| f.1).sum();
    let fewest = frames.iter().map(|f| f.1).min().unwrap();
    assert_eq!(particles, tracked.poses.len());
    assert!(
        particles >= 380,
        "{particles} particles of 400 true positions"
    );
    eprintln!(
        "{bytes} bytes, {messages} messages: {} frames, {particles} particles (truth: {}), {fewest} to 5 per frame",
        frames.len(),
        truth.len()
    );
}
