//! Importers of legacy formats into runs.

/// SwisTrack's NMEA logs, per-track files (2009-2010), particles files
/// (2022) and simulation particle files.
mod swistrack;

pub use swistrack::{
    import_swistrack_files, parse_swistrack, FileLayout, HeadingSource, ImportError, ImportReport,
    NmeaLayout, NmeaParticle, NmeaStep, NmeaStepReader, SwisTrackOptions, ASSUMED_FRAME,
};
