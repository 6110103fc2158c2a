//! The filament plume's time-averaged concentration in closed form: what a
//! traversing system's long average at a point measures, cheap enough to
//! evaluate over a whole scan grid many times in a fit.
//!
//! # The derivation
//! A filament born at the source at time 0 sits, at age tau, at
//! p = p0 + (U tau, d U tau, 0) + W(tau): p0 uniform on the source disc of
//! radius R (z = 0), U the wind's x speed, d the centre line's sideways
//! drift per metre (the wind's and the plume's own), and W the random walk,
//! each axis a sum of tau / dt independent N(0, (sigma_p dt)^2) steps, so
//! W(tau) ~ N(0, D tau) per axis with D = sigma_p^2 dt. It adds
//! `s / w^3 exp(-|u - p|^2 / w^2)` at u, w^2 = w0^2 + gamma tau.
//!
//! 1. Over the walk: `exp(-r^2 / w^2)` is, per axis, a Gaussian of variance
//!    w^2 / 2 (up to its normalisation); its expectation over a Gaussian
//!    displacement of variance D tau is the convolution of the two, a
//!    Gaussian of variance S^2 = w^2 / 2 + D tau whose peak is lower by
//!    sqrt(w^2 / (2 S^2)) per axis. The three axes give
//!    `E[c] = s / (2 sqrt 2 S^3) exp(-|u - p0 - (U tau, d U tau, 0)|^2 / (2 S^2))`
//!    with S^2(tau) = w0^2 / 2 + (gamma / 2 + D) tau: a Gaussian puff of
//!    constant mass s pi^(3/2), whose variance grows linearly in time.
//!    Filament growth gamma and walk sigma_p enter only through
//!    gamma / 2 + sigma_p^2 dt: the mean plume cannot tell them apart
//!    (the fit refuses to free both).
//! 2. Over the source disc: across the wind, p0's y offset has the disc's
//!    marginal, the semicircle density 2 sqrt(R^2 - y0^2) / (pi R^2),
//!    integrated exactly by Gauss-Chebyshev quadrature of the second kind
//!    (whose weight is that semicircle); along the wind, p0's x offset only
//!    shifts a puff's birth by at most R / U, and is taken as Gaussian of
//!    the disc's variance R^2 / 4 (S_x^2 = S^2 + R^2 / 4), which only
//!    matters within a few R of the source. (A Gaussian across as well
//!    makes the profile a few per cent too peaked: the long simulation's
//!    test sees it.)
//! 3. Over birth times: filaments are born at `rate` per second, so the
//!    mean concentration at (x, y, 0) is
//!    `C(x, y) = rate int_0^inf E_y0[ s / (2 sqrt 2 S_x S S)
//!      exp(-(x - x_s - U tau)^2 / (2 S_x^2) - (y - y_s - y0 - d U tau)^2 / (2 S^2)) ] dtau`.
//!    The x Gaussian confines tau to within a few S_x / U of
//!    tau_0 = (x - x_s) / U; far downwind (S_x << x - x_s) this is
//!    `rate s sqrt(pi) / (2 U S_y S_z) exp(-(y - y_c)^2 / (2 S_y^2))`, the
//!    Gaussian plume, evaluated at tau_0. Near the source that slender-plume
//!    form is off, so the integral is taken numerically (Simpson's rule
//!    over the window where the x Gaussian is not negligible).
//!
//! The cross-wind spread of the filaments' centres (what `sim plume`
//! measures) is sqrt(R^2 / 4 + D tau): the walk and the source, not the
//! filaments' own width. The plume's width as the thesis gives it (Table
//! 3.2's w, "measured in cross-wind direction" on the robot's thresholded
//! signal, Figure 3.10) is the band where the mean concentration is above
//! the robots' threshold ([`MeanPlume::width_m`]): for the shipped plume
//! 35.4 cm at 14 m, where 4 sd of the filaments' centres are 36 cm and 4 sd
//! of the mean concentration's own section about 46 cm.

use crate::config::{PlumeConfig, SimConfig};

/// Simpson intervals across the window of birth times.
const SIMPSON_INTERVALS: usize = 48;
/// The window reaches this many x spreads either side of tau_0.
const WINDOW_SDS: f64 = 7.0;
/// Gauss-Chebyshev nodes across the source disc.
const DISC_NODES: usize = 10;

/// The filament plume's time-averaged concentration and spread in a
/// uniform wind (see the module's derivation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanPlume {
    /// The source disc's centre, x and y, metres.
    pub source_xy: [f64; 2],
    /// The source disc's radius, metres.
    pub source_radius_m: f64,
    /// The wind's speed along x, m/s.
    pub wind_speed_m_s: f64,
    /// The centre line's sideways drift per metre downwind (the wind's and
    /// the plume's own).
    pub drift_per_m: f64,
    /// Filaments per second.
    pub rate_hz: f64,
    /// A new filament's width, metres.
    pub initial_width_m: f64,
    /// The filaments' random-walk velocity, m/s.
    pub sigma_p_m_s: f64,
    /// The growth of a filament's squared width, m^2/s.
    pub gamma_m2_s: f64,
    /// Particles per filament.
    pub particles: f64,
    /// The simulation step the walk is drawn at, seconds.
    pub dt_s: f64,
}

impl MeanPlume {
    /// The mean plume of a configuration with the filament plume; `None`
    /// for the straight plume (whose mean is itself).
    pub fn of(config: &SimConfig) -> Option<Self> {
        let source = config.source_disc();
        let mut mean = Self::of_model(
            &config.plume,
            [source.x, source.y],
            source.radius_m,
            config.wind.speed_m_s,
            config.dt_s,
        )?;
        mean.drift_per_m = config.drift_per_m();
        Some(mean)
    }

    /// The mean plume of the filament model `plume` (its own drift the
    /// centre line's) from a source disc at `source_xy` in a wind of
    /// `wind_speed_m_s`, stepped every `dt_s`; `None` for the straight plume.
    pub fn of_model(
        plume: &PlumeConfig,
        source_xy: [f64; 2],
        source_radius_m: f64,
        wind_speed_m_s: f64,
        dt_s: f64,
    ) -> Option<Self> {
        let PlumeConfig::Filament {
            rate_hz,
            initial_width_m,
            sigma_p_m_s,
            gamma_m2_s,
            particles,
            drift_per_m,
        } = *plume
        else {
            return None;
        };
        Some(MeanPlume {
            source_xy,
            source_radius_m,
            wind_speed_m_s,
            drift_per_m,
            rate_hz,
            initial_width_m,
            sigma_p_m_s,
            gamma_m2_s,
            particles,
            dt_s,
        })
    }

    /// S^2(tau): the variance of a mean puff of age `tau_s` along z (add
    /// the source's R^2 / 4 across), never below a micrometre squared (a
    /// fit's trial of a negative growth).
    fn puff_variance(&self, tau_s: f64) -> f64 {
        let d = self.sigma_p_m_s.powi(2) * self.dt_s;
        (self.initial_width_m.powi(2) / 2.0 + (self.gamma_m2_s / 2.0 + d) * tau_s).max(1e-12)
    }

    fn source_variance(&self) -> f64 {
        self.source_radius_m.powi(2) / 4.0
    }

    /// The time-averaged concentration at (x, y) at the sensors' height, in
    /// the model's units.
    pub fn concentration(&self, x: f64, y: f64) -> f64 {
        let u = self.wind_speed_m_s;
        let [xs, ys] = self.source_xy;
        let tau0 = (x - xs) / u;
        let sx0 = (self.puff_variance(tau0.max(0.0)) + self.source_variance()).sqrt();
        // The window of birth times whose puffs are near x now; the spread at
        // its far end bounds the spread inside it.
        let far = tau0.max(0.0) + 2.0 * WINDOW_SDS * sx0 / u;
        let sx_far = (self.puff_variance(far) + self.source_variance()).sqrt();
        let half = WINDOW_SDS * sx_far / u;
        let (lo, hi) = ((tau0 - half).max(0.0), tau0 + half);
        if hi <= lo {
            return 0.0;
        }
        let h = (hi - lo) / SIMPSON_INTERVALS as f64;
        let mass = self.rate_hz * self.particles / (2.0 * std::f64::consts::SQRT_2);
        // Gauss-Chebyshev (second kind) on [-R, R]: nodes R cos(j pi / (n + 1)),
        // weights sin^2 over the semicircle's normalisation, summing to 1.
        let disc: Vec<(f64, f64)> = (1..=DISC_NODES)
            .map(|j| {
                let t = j as f64 * std::f64::consts::PI / (DISC_NODES + 1) as f64;
                (
                    self.source_radius_m * t.cos(),
                    2.0 / (DISC_NODES + 1) as f64 * t.sin().powi(2),
                )
            })
            .collect();
        let mut sum = 0.0;
        for k in 0..=SIMPSON_INTERVALS {
            let tau = lo + k as f64 * h;
            let s2 = self.puff_variance(tau);
            let s2x = s2 + self.source_variance();
            let dx = x - xs - u * tau;
            let centre = y - ys - self.drift_per_m * u * tau;
            let across: f64 = disc
                .iter()
                .map(|(y0, w)| w * (-(centre - y0).powi(2) / (2.0 * s2)).exp())
                .sum();
            let f = (-dx * dx / (2.0 * s2x)).exp() / (s2x.sqrt() * s2) * across;
            let weight = match k {
                0 => 1.0,
                k if k == SIMPSON_INTERVALS => 1.0,
                k if k % 2 == 1 => 4.0,
                _ => 2.0,
            };
            sum += weight * f;
        }
        mass * sum * h / 3.0
    }

    /// The centre line's y at `x`.
    pub fn centre_y(&self, x: f64) -> f64 {
        self.source_xy[1] + self.drift_per_m * (x - self.source_xy[0])
    }

    /// The cross-wind standard deviation of the filaments' centres
    /// `downwind_m` from the source (the walk and the source disc).
    pub fn lateral_sd_m(&self, downwind_m: f64) -> f64 {
        let tau = downwind_m.max(0.0) / self.wind_speed_m_s;
        (self.source_variance() + self.sigma_p_m_s.powi(2) * self.dt_s * tau).sqrt()
    }

    /// The filaments' spread: 4 standard deviations of their centres'
    /// cross-wind positions (what `sim plume` reports as its `width_m`).
    pub fn filament_spread_m(&self, downwind_m: f64) -> f64 {
        4.0 * self.lateral_sd_m(downwind_m)
    }

    /// The plume's width as the thesis gives it (Table 3.2's w, 35 cm at
    /// 14 m): the cross-wind band `downwind_m` from the source where the
    /// mean concentration is above `threshold` (the robots' "in plume"
    /// concentration, [`crate::FilamentPlume::DEFAULT_THRESHOLD`] on the
    /// default board); 0 where the centre line is below it.
    pub fn width_m(&self, downwind_m: f64, threshold: f64) -> f64 {
        let x = self.source_xy[0] + downwind_m;
        let yc = self.centre_y(x);
        let above = |d: f64| self.concentration(x, yc + d) > threshold;
        if !above(0.0) {
            return 0.0;
        }
        // The section falls away from its centre either side alike.
        let (mut inside, mut outside) = (0.0, 0.1);
        while above(outside) && outside < 100.0 {
            (inside, outside) = (outside, outside * 2.0);
        }
        for _ in 0..60 {
            let mid = 0.5 * (inside + outside);
            if above(mid) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside + outside
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn thesis() -> MeanPlume {
        let config: SimConfig = toml::from_str(
            "label = \"t\"\nalgorithm = { kind = \"casting\", beta_deg = 10.0, d_lost_m = 0.5 }",
        )
        .unwrap();
        MeanPlume::of(&config).unwrap()
    }

    /// Far downwind the integral is the slender Gaussian plume (an
    /// independent closed form of the same derivation's step 3).
    #[test]
    fn far_downwind_it_is_the_gaussian_plume() {
        let p = thesis();
        for (dx, dy) in [(14.0, 0.0), (14.0, 0.1), (8.0, -0.05)] {
            let (x, y) = (p.source_xy[0] + dx, p.source_xy[1] + dy);
            let tau = dx / p.wind_speed_m_s;
            let s2 = p.puff_variance(tau);
            // The disc's semicircle across, by a fine midpoint rule.
            let (r, n) = (p.source_radius_m, 4000);
            let across: f64 = (0..n)
                .map(|k| {
                    let y0 = -r + (k as f64 + 0.5) * 2.0 * r / n as f64;
                    let density = 2.0 * (r * r - y0 * y0).sqrt() / (std::f64::consts::PI * r * r);
                    density * (-(dy - y0).powi(2) / (2.0 * s2)).exp() * 2.0 * r / n as f64
                })
                .sum();
            let slender = p.rate_hz * p.particles * std::f64::consts::PI.sqrt()
                / (2.0 * p.wind_speed_m_s * s2)
                * across;
            let c = p.concentration(x, y);
            assert!((c / slender - 1.0).abs() < 2e-3, "{c} vs {slender}");
        }
    }

    /// The shipped plume's width 14 m downwind (above the default "in
    /// plume" concentration) is the thesis's 35 cm; its filaments' spread
    /// is close, the mean section's own 4 sd far wider.
    #[test]
    fn the_shipped_plume_is_35_cm_wide_at_14_m() {
        let p = thesis();
        let w = p.width_m(14.0, crate::FilamentPlume::DEFAULT_THRESHOLD);
        assert!((w - 0.354).abs() < 0.01, "{w}");
        // The band's edge is where the concentration crosses the threshold.
        let x = p.source_xy[0] + 14.0;
        let edge = p.concentration(x, p.centre_y(x) + w / 2.0);
        assert!((edge / crate::FilamentPlume::DEFAULT_THRESHOLD - 1.0).abs() < 1e-9);
        let spread = p.filament_spread_m(14.0);
        assert!((spread - 0.36).abs() < 0.01, "{spread}");
    }
}
