//! The older wind board's direction-dependent error (thesis 2.1.4.2): a
//! reading off by an amount that depends on where the wind comes from in
//! the robot's frame, the same every time the wind comes from there
//! (unlike eq. 2.14's noise). Configured as `wind_sensor.bias`
//! ([`WindSensorBias`]).

use crate::angle::wrap_angle;
use crate::config::WindSensorBias;

/// The error of a reading of the wind from `from_robot_frame` (radians in
/// the robot's frame, counter-clockwise from its forward axis), radians.
pub(crate) fn bias_at(bias: &WindSensorBias, from_robot_frame: f64) -> f64 {
    bias.amplitude_deg.to_radians()
        * (bias.harmonic as f64 * from_robot_frame + bias.phase_deg.to_radians()).sin()
}

/// The reading with its error added, in (-pi, pi].
pub(crate) fn biased(bias: &WindSensorBias, from_robot_frame: f64) -> f64 {
    wrap_angle(from_robot_frame + bias_at(bias, from_robot_frame))
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIRST_BOARD: WindSensorBias = WindSensorBias {
        amplitude_deg: 10.0,
        harmonic: 4,
        phase_deg: 0.0,
    };

    #[test]
    fn the_error_repeats_with_the_boards_symmetry_and_peaks_at_the_amplitude() {
        // sin(4 a) peaks at a = 22.5 degrees and repeats every 90.
        for k in 0..4 {
            let a = (22.5 + 90.0 * k as f64).to_radians();
            assert!((bias_at(&FIRST_BOARD, a) - 10f64.to_radians()).abs() < 1e-12);
        }
        // No error where the thermistors face the wind square on.
        for a in [0.0, 45.0, 90.0, 180.0, -135.0] {
            assert!(
                bias_at(&FIRST_BOARD, f64::to_radians(a)).abs() < 1e-12,
                "{a}"
            );
        }
        // A phase shifts the curve: 90 degrees of phase is a cosine.
        let shifted = WindSensorBias {
            phase_deg: 90.0,
            ..FIRST_BOARD
        };
        assert!((bias_at(&shifted, 0.0) - 10f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn a_biased_reading_stays_an_angle() {
        let a = 179.0f64.to_radians();
        let b = biased(
            &WindSensorBias {
                amplitude_deg: 20.0,
                harmonic: 1,
                phase_deg: 90.0,
            },
            a,
        );
        // 179 + 20 cos(179 deg) ~ 159 degrees.
        assert!(
            (b.to_degrees() - (179.0 + 20.0 * a.cos())).abs() < 1e-9,
            "{}",
            b.to_degrees()
        );
        let wrapped = biased(
            &WindSensorBias {
                amplitude_deg: 20.0,
                harmonic: 1,
                phase_deg: -90.0,
            },
            a,
        );
        // 179 + 20 (-cos(179)) ~ 199 -> -161.
        assert!((wrapped.to_degrees() - (179.0 - 20.0 * a.cos() - 360.0)).abs() < 1e-9);
    }
}
