//! `plumelab devices ...`

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use clap::{Args, Subcommand, ValueEnum};
use devices::{
    list_ports, DeviceError, EmulatedDevice, Emulator, Faults, FlowCalibration, LinkOptions,
    PortFilter, Pump, SafeState, TriggerBox,
};
use serde::Serialize;

use crate::output::Output;

#[derive(Debug, Subcommand)]
pub enum DevicesCommand {
    /// List serial ports, with USB vendor/product ids and serial numbers.
    List(ListArgs),
    /// Drive the camera trigger box.
    Trigger(TriggerArgs),
    /// Drive the odor-source pump.
    Pump(PumpArgs),
    /// Emulate a board on a pseudo-terminal (prints its path) until Ctrl-C.
    Emulate(EmulateArgs),
}

#[derive(Debug, Args)]
pub struct ListArgs {
    /// Only ports with this USB vendor id (hex, for example 2341).
    #[arg(long, value_parser = parse_hex)]
    pub vid: Option<u16>,
    /// Only ports with this USB product id (hex).
    #[arg(long, value_parser = parse_hex)]
    pub pid: Option<u16>,
    /// Only the port with this USB serial number.
    #[arg(long)]
    pub serial: Option<String>,
}

fn parse_hex(text: &str) -> Result<u16, String> {
    u16::from_str_radix(text.trim_start_matches("0x"), 16)
        .map_err(|_| format!("'{text}' is not a 16-bit hex number"))
}

/// Serial settings shared by the device commands.
#[derive(Debug, Args)]
pub struct PortArgs {
    /// Serial port of the board (see `plumelab devices list`).
    #[arg(long)]
    pub port: String,
    #[arg(long, default_value_t = 115_200)]
    pub baud: u32,
    /// Wait for the first byte of a reply, ms.
    #[arg(long, default_value_t = 100)]
    pub reply_timeout_ms: u64,
    /// Pause after opening the port, ms (boards that reset on open need about 2000).
    #[arg(long, default_value_t = 0)]
    pub settle_ms: u64,
    /// Attempts per command before giving up.
    #[arg(long, default_value_t = 8)]
    pub attempts: u32,
}

impl PortArgs {
    fn options(&self) -> LinkOptions {
        LinkOptions {
            baud_rate: self.baud,
            reply_timeout: Duration::from_millis(self.reply_timeout_ms),
            settle_delay: Duration::from_millis(self.settle_ms),
            attempts: self.attempts,
            ..LinkOptions::default()
        }
    }
}

#[derive(Debug, Args)]
pub struct TriggerArgs {
    #[command(flatten)]
    pub port: PortArgs,
    #[command(subcommand)]
    pub action: TriggerAction,
}

#[derive(Debug, Subcommand)]
pub enum TriggerAction {
    /// Start the trigger pulses.
    Enable,
    /// Stop the trigger pulses.
    Disable,
    /// Set the interval between pulses, ms (10..60000).
    Interval { ms: u32 },
    /// Show enabled, interval and frame counter.
    Status,
    /// Synchronise the cameras: disable, wait for the cameras, set the interval, enable, verify.
    Sync {
        /// Interval between pulses, ms.
        #[arg(long)]
        interval: u32,
        /// How long to wait for the cameras to start after disabling, seconds
        /// (until the tracker reports camera readiness itself).
        #[arg(long, default_value_t = 2.0)]
        wait_ready: f64,
    },
}

#[derive(Debug, Args)]
pub struct PumpArgs {
    #[command(flatten)]
    pub port: PortArgs,
    #[command(subcommand)]
    pub action: PumpAction,
}

#[derive(Debug, Subcommand)]
pub enum PumpAction {
    /// Set the air flow through the source, l/min (needs --calibration).
    Set {
        flow_l_per_min: f64,
        /// TOML file: points = [[speed_percent, flow_l_min], ...] as measured.
        #[arg(long)]
        calibration: std::path::PathBuf,
    },
    /// Set the pump speed in percent of full speed (0 stops).
    SetSpeed { percent: f64 },
    /// Stop the pump.
    Stop,
    /// Show running and speed.
    Status,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum DeviceKind {
    TriggerBox,
    Pump,
}

#[derive(Debug, Args)]
pub struct EmulateArgs {
    pub device: DeviceKind,
    /// Faults to inject: drop=P,corrupt=P,garbage=P,delay-ms=N,unplug-after=N,seed=N.
    #[arg(long, default_value = "")]
    pub faults: Faults,
}

/// Set by Ctrl-C; long operations check it and leave the devices safe.
fn interrupt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let _ = ctrlc::set_handler(move || f.store(true, Ordering::SeqCst));
    flag
}

pub fn run(cmd: DevicesCommand, out: &Output) -> anyhow::Result<ExitCode> {
    match cmd {
        DevicesCommand::List(a) => list(a, out),
        DevicesCommand::Trigger(a) => trigger(a, out),
        DevicesCommand::Pump(a) => pump(a, out),
        DevicesCommand::Emulate(a) => emulate(a, out),
    }
}

fn list(args: ListArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let ports = list_ports(&PortFilter {
        vid: args.vid,
        pid: args.pid,
        serial_number: args.serial,
    })?;
    out.result(&ports, || {
        if ports.is_empty() {
            eprintln!("no serial ports found");
        }
        for p in &ports {
            match (p.vid, p.pid) {
                (Some(v), Some(d)) => println!(
                    "{}  usb {v:04x}:{d:04x}  serial {}  {} {}",
                    p.path,
                    p.serial_number.as_deref().unwrap_or("-"),
                    p.manufacturer.as_deref().unwrap_or(""),
                    p.product.as_deref().unwrap_or("")
                ),
                _ => println!("{}  {}", p.path, p.kind),
            }
        }
    })?;
    Ok(ExitCode::SUCCESS)
}

/// Ends a device command: on success leave the board as commanded, on
/// error or Ctrl-C put it in its safe state and say whether that worked.
fn finish<T: Serialize>(
    result: Result<T, DeviceError>,
    interrupted: &AtomicBool,
    device: &mut impl SafeState,
    out: &Output,
    human: impl FnOnce(&T),
) -> anyhow::Result<ExitCode> {
    let stop_reason = match result {
        Ok(_) if interrupted.load(Ordering::SeqCst) => "interrupted".to_string(),
        Ok(value) => {
            device.keep_state();
            out.result(&value, || human(&value))?;
            return Ok(ExitCode::SUCCESS);
        }
        Err(e) => e.to_string(),
    };
    match device.safe_state() {
        Ok(()) => eprintln!("device left in its safe state"),
        Err(e) => eprintln!("error: could not put the device in its safe state: {e}"),
    }
    if interrupted.load(Ordering::SeqCst) {
        eprintln!("interrupted");
        return Ok(ExitCode::from(130));
    }
    bail!(stop_reason)
}

fn trigger(args: TriggerArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let interrupted = interrupt_flag();
    let mut t = TriggerBox::open(&args.port.port, args.port.options())?;
    let result = match args.action {
        TriggerAction::Enable => t.enable(),
        TriggerAction::Disable => t.disable(),
        TriggerAction::Interval { ms } => t.set_interval(ms),
        TriggerAction::Status => t.status(),
        TriggerAction::Sync {
            interval,
            wait_ready,
        } => {
            let flag = interrupted.clone();
            t.sync(interval, move || {
                eprintln!("trigger disabled; waiting {wait_ready} s for the cameras to start");
                let until = Instant::now() + Duration::from_secs_f64(wait_ready.max(0.0));
                while Instant::now() < until {
                    if flag.load(Ordering::SeqCst) {
                        return Err("interrupted while waiting for the cameras".into());
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
                Ok(())
            })
        }
    };
    finish(result, &interrupted, &mut t, out, |s| {
        println!(
            "trigger: {} interval {} ms, {} frames",
            if s.enabled { "enabled" } else { "disabled" },
            s.interval_ms,
            s.frames
        )
    })
}

fn pump(args: PumpArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let interrupted = interrupt_flag();
    let calibration = match &args.action {
        PumpAction::Set { calibration, .. } => {
            let text = std::fs::read_to_string(calibration).with_context(|| {
                format!("cannot read flow calibration {}", calibration.display())
            })?;
            Some(FlowCalibration::from_toml(
                &text,
                &calibration.display().to_string(),
            )?)
        }
        _ => None,
    };
    let mut p = Pump::open(&args.port.port, args.port.options())?;
    let result = match args.action {
        PumpAction::Set { flow_l_per_min, .. } => {
            p.set_flow(flow_l_per_min, calibration.as_ref().expect("read above"))
        }
        PumpAction::SetSpeed { percent } => p.set_speed(percent),
        PumpAction::Stop => p.stop(),
        PumpAction::Status => p.status(),
    };
    finish(result, &interrupted, &mut p, out, |s| {
        println!(
            "pump: {} at {:.1} %",
            if s.running { "running" } else { "stopped" },
            s.speed_percent()
        )
    })
}

#[derive(Serialize)]
struct EmulatorStarted<'a> {
    device: &'a str,
    path: String,
}

fn emulate(args: EmulateArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let interrupted = interrupt_flag();
    let (device, name) = match args.device {
        DeviceKind::TriggerBox => (EmulatedDevice::TriggerBox, "trigger-box"),
        DeviceKind::Pump => (EmulatedDevice::Pump, "pump"),
    };
    let emulator = Emulator::spawn(device, args.faults)?;
    let started = EmulatorStarted {
        device: name,
        path: emulator.path().display().to_string(),
    };
    if out.json {
        println!("{}", serde_json::to_string(&started)?);
    } else {
        println!("{}", started.path);
        eprintln!("{name} emulated on {}; Ctrl-C stops", started.path);
    }
    use std::io::Write;
    std::io::stdout().flush()?;
    while !interrupted.load(Ordering::SeqCst) && !emulator.is_finished() {
        std::thread::sleep(Duration::from_millis(50));
    }
    let log = emulator.stop();
    eprintln!(
        "{} commands, {} replies sent, {} dropped, {} corrupted{}",
        log.commands,
        log.replies_sent,
        log.dropped,
        log.corrupted,
        if log.unplugged {
            ", then unplugged"
        } else {
            ""
        }
    );
    Ok(ExitCode::SUCCESS)
}
