//! The drivers against the emulated boards over real pseudo-terminals.

use std::time::{Duration, Instant};

use devices::{
    Applied, DeviceError, EmulatedDevice, Emulator, Faults, LinkOptions, Pump, SafeState,
    TriggerBox,
};
use rand::{RngExt, SeedableRng};

fn fast() -> LinkOptions {
    LinkOptions {
        reply_timeout: Duration::from_millis(40),
        ..LinkOptions::default()
    }
}

fn port(e: &Emulator) -> String {
    e.path().to_str().unwrap().to_string()
}

#[test]
fn trigger_commands_reach_the_requested_state() {
    let emulator = Emulator::spawn(EmulatedDevice::TriggerBox, Faults::default()).unwrap();
    let mut trigger = TriggerBox::open(&port(&emulator), fast()).unwrap();
    let s = trigger.status().unwrap();
    assert_eq!((s.enabled, s.interval_ms), (false, 100));
    assert_eq!(trigger.set_interval(20).unwrap().interval_ms, 20);
    let before = Instant::now();
    assert!(trigger.enable().unwrap().enabled);
    std::thread::sleep(Duration::from_millis(210));
    let frames = trigger.status().unwrap().frames;
    let elapsed = before.elapsed().as_millis() as u32;
    // Pulses every 20 ms from the moment the board enabled, which lies
    // between `before` and the sleep.
    assert!(
        frames >= 210 / 20 && frames <= elapsed / 20,
        "{frames} pulses in {elapsed} ms"
    );
    assert!(matches!(
        trigger.set_interval(5),
        Err(DeviceError::Invalid(_))
    ));
    trigger.keep_state();
    drop(trigger);
    // keep_state: still enabled after the driver is gone.
    let mut again = TriggerBox::open(&port(&emulator), fast()).unwrap();
    assert!(again.status().unwrap().enabled);
}

#[test]
fn sync_disables_waits_for_the_cameras_then_enables() {
    let emulator = Emulator::spawn(EmulatedDevice::TriggerBox, Faults::default()).unwrap();
    let mut trigger = TriggerBox::open(&port(&emulator), fast()).unwrap();
    trigger.enable().unwrap();
    let state = trigger
        .sync(66, || {
            // While the cameras start, the last command the board executed
            // (besides status queries) must be DISABLE. The port is locked
            // by the driver, so look through the emulator's log.
            let log = emulator.log();
            let last = log.applied.iter().rev().find_map(|a| match a {
                Applied::Executed { command, .. } if command != "STATUS" => Some(command.clone()),
                _ => None,
            });
            if last.as_deref() == Some("DISABLE") {
                Ok(())
            } else {
                Err(format!("last command {last:?}"))
            }
        })
        .unwrap();
    assert!(state.enabled && state.interval_ms == 66);
    let err = trigger
        .sync(66, || Err("camera 3 did not start".into()))
        .unwrap_err();
    assert!(matches!(err, DeviceError::CamerasNotReady(_)), "{err}");
}

#[test]
fn dropping_a_driver_leaves_the_devices_safe() {
    let trigger_emu = Emulator::spawn(EmulatedDevice::TriggerBox, Faults::default()).unwrap();
    let pump_emu = Emulator::spawn(EmulatedDevice::Pump, Faults::default()).unwrap();
    {
        let mut trigger = TriggerBox::open(&port(&trigger_emu), fast()).unwrap();
        trigger.enable().unwrap();
        let mut pump = Pump::open(&port(&pump_emu), fast()).unwrap();
        assert!(pump.set_speed(42.5).unwrap().running);
        // An error elsewhere returns early: both drivers are dropped here.
    }
    let mut trigger = TriggerBox::open(&port(&trigger_emu), fast()).unwrap();
    assert!(!trigger.status().unwrap().enabled);
    let mut pump = Pump::open(&port(&pump_emu), fast()).unwrap();
    let s = pump.status().unwrap();
    assert!(!s.running && s.speed_permille == 0);
}

/// The acceptance test: 10 000 commands with 5 % of replies dropped and 5 %
/// corrupted all end in the requested state, and none acts twice.
#[test]
fn ten_thousand_commands_through_dropped_and_corrupted_replies() {
    let faults = Faults {
        drop: 0.05,
        corrupt: 0.05,
        seed: 42,
        ..Faults::default()
    };
    let emulator = Emulator::spawn(EmulatedDevice::TriggerBox, faults).unwrap();
    let mut trigger = TriggerBox::open(&port(&emulator), fast()).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut expected_changes = 0;
    let mut interval = 100;
    let mut enabled = false;
    let mut commands = 0;
    while commands < 10_000 {
        // Each driver call is a command plus its verifying STATUS query.
        match rng.random_range(0..3) {
            0 => {
                let ms = rng.random_range(10..=1000);
                let s = trigger.set_interval(ms).unwrap();
                assert_eq!(s.interval_ms, ms);
                if ms != interval {
                    expected_changes += 1;
                }
                interval = ms;
            }
            1 => {
                let s = if rng.random::<bool>() {
                    trigger.enable().unwrap()
                } else {
                    trigger.disable().unwrap()
                };
                if s.enabled != enabled {
                    expected_changes += 1;
                }
                enabled = s.enabled;
            }
            _ => {
                let s = trigger.status().unwrap();
                assert_eq!((s.enabled, s.interval_ms), (enabled, interval));
                commands -= 1;
            }
        }
        commands += 2;
    }
    trigger.keep_state();
    drop(trigger);
    let log = emulator.stop();
    assert!(
        log.dropped > 300 && log.corrupted > 300,
        "faults injected: {log:?}"
    );
    let executed: Vec<_> = log
        .applied
        .iter()
        .filter(|a| matches!(a, Applied::Executed { .. }))
        .collect();
    let changed = executed
        .iter()
        .filter(|a| matches!(a, Applied::Executed { changed: true, .. }))
        .count();
    // Each state change was executed exactly once; every retry was answered
    // from the board's memory of the last reply.
    assert_eq!(changed, expected_changes);
    let mut ids: Vec<u16> = executed
        .iter()
        .map(|a| match a {
            Applied::Executed { id, .. } => *id,
            _ => 0,
        })
        .collect();
    let n = ids.len();
    ids.dedup();
    assert_eq!(ids.len(), n, "an id was executed twice in a row");
    assert!(log
        .applied
        .iter()
        .any(|a| matches!(a, Applied::Repeated { .. })));
}

#[test]
fn unplugging_mid_command_gives_a_clear_error_fast() {
    let emulator = Emulator::spawn(
        EmulatedDevice::Pump,
        Faults {
            unplug_after: Some(3),
            ..Faults::default()
        },
    )
    .unwrap();
    let mut pump = Pump::open(&port(&emulator), fast()).unwrap();
    pump.set_speed(30.0).unwrap(); // SPEED and STATUS: two commands
    let err = pump.set_speed(50.0).unwrap_err(); // the third is answered, then the cable is pulled
    assert!(matches!(err, DeviceError::Unplugged { .. }), "{err}");
    assert!(err.to_string().contains("unplugged"), "{err}");
    // The driver attempts the safe state and fails just as clearly.
    let safe = pump.safe_state().unwrap_err();
    assert!(matches!(safe, DeviceError::Unplugged { .. }), "{safe}");
    // Detected at once, not after retries: the board saw exactly three commands.
    let log = emulator.log();
    assert!(log.unplugged);
    assert_eq!(log.commands, 3);
}

#[test]
fn garbage_on_the_line_is_survived_and_silence_times_out() {
    let faults = Faults {
        garbage: 0.5,
        seed: 3,
        ..Faults::default()
    };
    let emulator = Emulator::spawn(EmulatedDevice::Pump, faults).unwrap();
    let mut pump = Pump::open(&port(&emulator), fast()).unwrap();
    for i in 0..200 {
        let pct = (i % 100) as f64;
        assert_eq!(pump.set_speed(pct).unwrap().speed_percent(), pct);
    }
    assert!(emulator.log().garbage > 50);
    pump.keep_state();
    drop(pump);

    // A board that never answers: the command fails after its attempts.
    let mute = Emulator::spawn(
        EmulatedDevice::Pump,
        Faults {
            drop: 1.0,
            ..Faults::default()
        },
    )
    .unwrap();
    let options = LinkOptions {
        attempts: 4,
        backoff_max: Duration::from_millis(20),
        ..fast()
    };
    let mut pump = Pump::open(&port(&mute), options).unwrap();
    let err = pump.status().unwrap_err();
    assert!(
        matches!(err, DeviceError::NoReply { attempts: 4, .. }),
        "{err}"
    );
    // It gave up after exactly its attempts, one reply timeout each.
    assert_eq!(mute.log().commands, 4);
    pump.keep_state();
}

#[test]
fn every_sentence_is_logged() {
    use std::sync::{Arc, Mutex};
    let emulator = Emulator::spawn(EmulatedDevice::Pump, Faults::default()).unwrap();
    let mut pump = Pump::open(&port(&emulator), fast()).unwrap();
    let seen = Arc::new(Mutex::new(Vec::new()));
    let sink = seen.clone();
    pump.set_log(Box::new(
        move |device: &'static str, out: bool, text: &str| {
            sink.lock().unwrap().push((device, out, text.to_string()));
        },
    ));
    pump.stop().unwrap();
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), 4, "{seen:?}"); // STOP, its ACK, STATUS, its ACK
    assert!(seen[0].1 && seen[0].2.contains(",STOP*") && seen[0].0 == "pump");
    assert!(!seen[1].1 && seen[1].2.contains(",ACK,STOP,0,0.0*"));
}
