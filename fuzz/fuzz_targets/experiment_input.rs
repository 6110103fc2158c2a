//! Any bytes as an experiment configuration (EXPERIMENT.toml) and as the
//! robots' telemetry datagrams (what arrives over UDP from the network).
#![no_main]

use std::path::Path;

use experiment::{ExperimentConfig, RobotSentence};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    for line in text.split(['\r', '\n']) {
        if let Ok(s) = RobotSentence::parse(line) {
            // What parses encodes to a sentence that reads back the same robot.
            let again = RobotSentence::parse(&s.encode()).expect("own sentence");
            assert_eq!(again.robot(), s.robot());
        }
    }
    if let Ok(config) = ExperimentConfig::parse(&text, Path::new("fuzz/EXPERIMENT.toml")) {
        let _ = config.resolve(&config.cameras);
        assert!(!config.robot_ids().is_empty());
    }
});
