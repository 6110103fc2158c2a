//! Importers of legacy formats into runs.

pub mod swistrack;

pub use swistrack::{
    import_swistrack_files, parse_swistrack, FileLayout, HeadingSource, ImportError, ImportReport,
    NmeaLayout, SwisTrackOptions,
};
