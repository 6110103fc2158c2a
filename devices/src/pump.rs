//! The odor-source pump driver and its speed-to-flow calibration.

use serde::Deserialize;

use crate::client::{Client, Guarded, SafeState};
use crate::error::DeviceError;
use crate::link::{Link, LinkOptions, SentenceLog};
use crate::protocol::{speed_to_permille, Protocol, PumpCommand, PumpProtocol, PumpState};

/// Measured flow at some pump speeds; flows in between are interpolated
/// linearly. TOML: `points = [[0, 0.0], [25, 0.6], [50, 1.2], [100, 2.3]]`
/// (speed in percent, flow in l/min).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct FlowCalibration {
    /// `[speed_percent, flow_l_min]` pairs, increasing in both.
    pub points: Vec<[f64; 2]>,
}

impl FlowCalibration {
    /// Reads and checks a calibration (at least two points, increasing in
    /// speed and flow, speeds in 0..100 %); `path` names the file in errors.
    pub fn from_toml(text: &str, path: &str) -> Result<Self, DeviceError> {
        let bad = |reason: String| DeviceError::Calibration {
            path: path.to_string(),
            reason,
        };
        let cal: FlowCalibration = toml::from_str(text).map_err(|e| bad(e.to_string()))?;
        if cal.points.len() < 2 {
            return Err(bad(
                "needs at least two [speed_percent, flow_l_min] points".into()
            ));
        }
        for w in cal.points.windows(2) {
            if !(w[1][0] > w[0][0] && w[1][1] > w[0][1]) {
                return Err(bad(format!(
                    "points must increase in speed and flow: {:?} then {:?}",
                    w[0], w[1]
                )));
            }
        }
        if cal.points.iter().flatten().any(|v| !v.is_finite())
            || cal.points[0][0] < 0.0
            || cal.points.last().unwrap()[0] > 100.0
        {
            return Err(bad(
                "speeds must lie in 0..100 and all values be finite".into()
            ));
        }
        Ok(cal)
    }

    /// The pump speed (percent) that gives `flow_l_min`.
    pub fn speed_for_flow(&self, flow_l_min: f64) -> Result<f64, DeviceError> {
        let p = &self.points;
        let (lo, hi) = (p[0][1], p.last().expect("two points")[1]);
        if !(flow_l_min >= lo && flow_l_min <= hi) {
            return Err(DeviceError::Invalid(format!(
                "flow {flow_l_min} l/min is outside the calibrated {lo}..{hi} l/min"
            )));
        }
        let i = p
            .windows(2)
            .position(|w| flow_l_min <= w[1][1])
            .expect("inside the range");
        let ([s0, f0], [s1, f1]) = (p[i], p[i + 1]);
        Ok(s0 + (flow_l_min - f0) * (s1 - s0) / (f1 - f0))
    }
}

/// The pump. Until [`SafeState::keep_state`] is called, dropping the
/// driver stops the pump.
pub struct Pump {
    board: Guarded<PumpProtocol>,
}

impl Pump {
    /// Opens the pump on serial port `port` (e.g. `/dev/ttyACM1`); sends nothing yet.
    pub fn open(port: &str, options: LinkOptions) -> Result<Self, DeviceError> {
        let link = Link::open(port, PumpProtocol::DEVICE, options)?;
        Ok(Pump {
            board: Guarded::new(Client::new(link)),
        })
    }

    /// Logs every sentence sent and received.
    pub fn set_log(&mut self, log: Box<dyn SentenceLog>) {
        self.board.client.link.set_log(log);
    }

    /// The board's state: running, speed.
    pub fn status(&mut self) -> Result<PumpState, DeviceError> {
        self.board.status()
    }

    /// Runs the pump at `percent` of full speed (0..=100, one decimal; 0
    /// stops it), verified with a status query.
    pub fn set_speed(&mut self, percent: f64) -> Result<PumpState, DeviceError> {
        let permille = speed_to_permille(percent).ok_or_else(|| {
            DeviceError::Invalid(format!("pump speed {percent} % is outside 0..100 %"))
        })?;
        let expected = format!("speed {percent} %");
        self.board
            .set_verified(&PumpCommand::Speed(permille), &expected, |s| {
                s.speed_permille == permille && s.running == (permille > 0)
            })
    }

    /// Runs the pump at the speed that `calibration` gives for `flow_l_min`
    /// (litres per minute), verified with a status query.
    pub fn set_flow(
        &mut self,
        flow_l_min: f64,
        calibration: &FlowCalibration,
    ) -> Result<PumpState, DeviceError> {
        self.set_speed(calibration.speed_for_flow(flow_l_min)?)
    }

    /// Stops the pump, verified with a status query.
    pub fn stop(&mut self) -> Result<PumpState, DeviceError> {
        self.board
            .set_verified(&PumpCommand::Stop, "stopped", |s| !s.running)
    }
}

impl SafeState for Pump {
    fn safe_state(&mut self) -> Result<(), DeviceError> {
        self.board.safe_state()
    }

    fn keep_state(&mut self) {
        self.board.keep_state()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flow_interpolates_between_measured_points() {
        let cal =
            FlowCalibration::from_toml("points = [[0, 0.0], [50, 1.0], [100, 3.0]]", "cal.toml")
                .unwrap();
        assert_eq!(cal.speed_for_flow(0.5).unwrap(), 25.0);
        assert_eq!(cal.speed_for_flow(2.0).unwrap(), 75.0);
        assert!(cal.speed_for_flow(3.5).is_err());
        assert!(FlowCalibration::from_toml("points = [[0, 0.0], [50, 0.0]]", "c").is_err());
        let err = FlowCalibration::from_toml("points = 3", "c.toml")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("flow calibration c.toml:"), "{err}");
    }
}
