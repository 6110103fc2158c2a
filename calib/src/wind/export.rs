//! The table for the firmware: a small binary file and a C header, both of
//! the [`FixedTable`] (means in Q24, standard deviations in Q28).
//!
//! Binary layout (little-endian, 12 + 512 n + 4 bytes for n sensors:
//! 3 088 for the second board's 6, 2 064 for the first board's 4):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `PWND` |
//! | 4 | 2 | format version, 1 |
//! | 6 | 2 | table angles, 64 (angle k is k x 360/64 degrees, binary angle k << 10) |
//! | 8 | 2 | sensors, n (3..8) |
//! | 10 | 2 | estimator: 0 for the second board's (prior term, 1024 search units a circle); otherwise bit 15 set without the prior term, bits 0..14 the search units a circle (36 for the first board's 10 degrees) |
//! | 12 | 256 n | mu, `u32` Q24 (2^24 = 1.0), angle-major: `mu[k][i]` at 12 + 4 (n k + i) |
//! | 12 + 256 n | 256 n | sigma, `u32` Q28 (2^28 = 1.0; at least 1), the same order |
//! | 12 + 512 n | 4 | CRC-32 (IEEE 802.3, as zlib) of the bytes before it |
//!
//! Field 10 was reserved (0) before boards other than the second were
//! written, so those older files read as the second board's.
//!
//! The C header declares the same numbers as `static const uint32_t
//! plumelab_wind_mu_q24[64][n]` and `plumelab_wind_sigma_q28[64][n]`, and
//! the estimator's options as `PLUMELAB_WIND_SEARCH_UNITS` and
//! `PLUMELAB_WIND_PRIOR`.

use super::board::TABLE_ANGLES;
use super::board::{check_sensors, EstimatorOptions, DEFAULT_SENSORS};
use super::fixed::FixedTable;

/// The file's magic bytes.
pub const MAGIC: &[u8; 4] = b"PWND";
/// The layout's version.
pub const VERSION: u16 = 1;
/// Size of the binary table of a six-sensor board.
pub const BINARY_LEN: usize = binary_len(DEFAULT_SENSORS);
/// Bit 15 of the estimator field: no prior term.
const NO_PRIOR: u16 = 0x8000;

/// Size of the binary table of a board of `sensors` sensors.
pub const fn binary_len(sensors: usize) -> usize {
    12 + 2 * 4 * TABLE_ANGLES * sensors + 4
}

/// The estimator field of `table`.
fn estimator_field(table: &FixedTable) -> u16 {
    let default = EstimatorOptions::default();
    if table.prior == default.prior && table.units_per_circle == default.units_per_circle() {
        0
    } else {
        (table.units_per_circle as u16 & !NO_PRIOR) | if table.prior { 0 } else { NO_PRIOR }
    }
}

/// Why bytes are not a firmware table.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("not a plumelab wind table: {0}")]
pub struct BinaryTableError(pub String);

/// The binary table.
pub fn to_binary(table: &FixedTable) -> Vec<u8> {
    let mut out = Vec::with_capacity(binary_len(table.sensors));
    out.extend_from_slice(MAGIC);
    for v in [
        VERSION,
        TABLE_ANGLES as u16,
        table.sensors as u16,
        estimator_field(table),
    ] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for rows in [&table.mu, &table.sigma] {
        for row in rows.iter() {
            for v in row {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    out
}

/// Reads a binary table back, checking its header and checksum.
pub fn from_binary(bytes: &[u8]) -> Result<FixedTable, BinaryTableError> {
    let bad = |s: String| Err(BinaryTableError(s));
    if bytes.len() < 12 {
        return bad(format!("{} bytes, too few for the header", bytes.len()));
    }
    if &bytes[..4] != MAGIC {
        return bad("the magic bytes are not PWND".into());
    }
    let word = |at: usize| u16::from_le_bytes([bytes[at], bytes[at + 1]]);
    let header = [word(4), word(6)];
    if header != [VERSION, TABLE_ANGLES as u16] {
        return bad(format!(
            "version {}, {} angles; expected {VERSION}, {TABLE_ANGLES}",
            header[0], header[1]
        ));
    }
    let sensors = word(8) as usize;
    if let Err(reason) = check_sensors(sensors) {
        return bad(reason);
    }
    let len = binary_len(sensors);
    if bytes.len() != len {
        return bad(format!(
            "{} bytes, expected {len} for {sensors} sensors",
            bytes.len()
        ));
    }
    let (units_per_circle, prior) = match word(10) {
        0 => (EstimatorOptions::default().units_per_circle(), true),
        v => ((v & !NO_PRIOR) as u32, v & NO_PRIOR == 0),
    };
    if !(4..=8192).contains(&units_per_circle) {
        return bad(format!(
            "{units_per_circle} search units a circle; expected 4..8192"
        ));
    }
    let stored = u32::from_le_bytes(bytes[len - 4..].try_into().expect("4 bytes"));
    let crc = crc32fast::hash(&bytes[..len - 4]);
    if stored != crc {
        return bad(format!("checksum {stored:08x}, the content's is {crc:08x}"));
    }
    let long = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    let block = |start: usize| -> Vec<Vec<u32>> {
        (0..TABLE_ANGLES)
            .map(|k| {
                (0..sensors)
                    .map(|i| long(start + 4 * (sensors * k + i)))
                    .collect()
            })
            .collect()
    };
    let table = FixedTable {
        sensors,
        units_per_circle,
        prior,
        mu: block(12),
        sigma: block(12 + 4 * sensors * TABLE_ANGLES),
    };
    if let Some(k) = table.sigma.iter().position(|r| r.contains(&0)) {
        return bad(format!("sigma of angle {k} is 0"));
    }
    Ok(table)
}

/// The C header.
pub fn to_c_header(table: &FixedTable) -> String {
    let mut out = String::new();
    out.push_str("/* Wind-direction board calibration table, written by plumelab.\n");
    out.push_str(" * mu: Q24 shares (2^24 = 1.0); sigma: Q28 (2^28 = 1.0);\n");
    out.push_str(" * angle k is k * 360/64 degrees (binary angle k << 10 of 65536);\n");
    out.push_str(&format!(
        " * sensors 1..{} in tube order. See calib/README.md (wind sensor). */\n",
        table.sensors
    ));
    out.push_str(
        "#ifndef PLUMELAB_WIND_TABLE_H\n#define PLUMELAB_WIND_TABLE_H\n\n#include <stdint.h>\n\n",
    );
    out.push_str(&format!(
        "#define PLUMELAB_WIND_ANGLES {TABLE_ANGLES}\n#define PLUMELAB_WIND_SENSORS {}\n",
        table.sensors
    ));
    if estimator_field(table) != 0 {
        // The second board's firmware knows its own search; others say theirs.
        out.push_str(&format!(
            "#define PLUMELAB_WIND_SEARCH_UNITS {}\n#define PLUMELAB_WIND_PRIOR {}\n",
            table.units_per_circle,
            u8::from(table.prior)
        ));
    }
    out.push('\n');
    for (name, rows) in [("mu_q24", &table.mu), ("sigma_q28", &table.sigma)] {
        out.push_str(&format!(
            "static const uint32_t plumelab_wind_{name}[PLUMELAB_WIND_ANGLES][PLUMELAB_WIND_SENSORS] = {{\n"
        ));
        for row in rows.iter() {
            let cells: Vec<String> = row.iter().map(|v| v.to_string()).collect();
            out.push_str(&format!("    {{{}}},\n", cells.join(", ")));
        }
        out.push_str("};\n\n");
    }
    out.push_str("#endif\n");
    out
}
