//! Importers of legacy formats into runs.

pub mod swistrack;

pub use swistrack::{
    import_swistrack, parse_swistrack, ImportError, ImportReport, NmeaLayout, SwisTrackOptions,
};
