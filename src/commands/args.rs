//! Argument types and parsers that more than one command takes.

use calib::tsai::Distortion;
use clap::ValueEnum;

/// The lens model.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum DistortionArg {
    /// Tsai's single radial term (the thesis's and SwisTrack's model).
    K1,
    /// Two radial terms, kappa1 r^2 + kappa2 r^4: for wide-angle lenses that
    /// one term cannot describe (SwisTrack's XML cannot hold it).
    K1k2,
}

impl From<DistortionArg> for Distortion {
    fn from(d: DistortionArg) -> Self {
        match d {
            DistortionArg::K1 => Distortion::K1,
            DistortionArg::K1k2 => Distortion::K1k2,
        }
    }
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT"))?;
    let parse = |v: &str| v.trim().parse::<u32>().ok().filter(|v| *v > 0);
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!("'{s}' is not WIDTHxHEIGHT with positive integers")),
    }
}
