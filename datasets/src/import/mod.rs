//! Importers of legacy formats into runs.

/// SwisTrack's NMEA logs, per-track files (2009-2010) and particles files (2022).
mod swistrack;

pub use swistrack::{
    import_swistrack_files, parse_swistrack, FileLayout, HeadingSource, ImportError, ImportReport,
    NmeaLayout, SwisTrackOptions,
};
