//! The table for the firmware: a small binary file and a C header, both of
//! the [`FixedTable`] (means in Q24, standard deviations in Q28).
//!
//! Binary layout (little-endian, 3 088 bytes):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `PWND` |
//! | 4 | 2 | format version, 1 |
//! | 6 | 2 | table angles, 64 (angle k is k x 360/64 degrees, binary angle k << 10) |
//! | 8 | 2 | sensors, 6 |
//! | 10 | 2 | reserved, 0 |
//! | 12 | 1536 | mu, `u32` Q24 (2^24 = 1.0), angle-major: `mu[k][i]` at 12 + 4 (6 k + i) |
//! | 1548 | 1536 | sigma, `u32` Q28 (2^28 = 1.0; at least 1), the same order |
//! | 3084 | 4 | CRC-32 (IEEE 802.3, as zlib) of bytes 0..3084 |
//!
//! The C header declares the same numbers as `static const uint32_t
//! plumelab_wind_mu_q24[64][6]` and `plumelab_wind_sigma_q28[64][6]`.

use super::fixed::FixedTable;
use super::table::TABLE_ANGLES;

/// The file's magic bytes.
pub const MAGIC: &[u8; 4] = b"PWND";
/// The layout's version.
pub const VERSION: u16 = 1;
/// Size of the binary table.
pub const BINARY_LEN: usize = 12 + 2 * 4 * TABLE_ANGLES * 6 + 4;

/// Why bytes are not a firmware table.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("not a plumelab wind table: {0}")]
pub struct BinaryTableError(pub String);

/// The binary table.
pub fn to_binary(table: &FixedTable) -> Vec<u8> {
    let mut out = Vec::with_capacity(BINARY_LEN);
    out.extend_from_slice(MAGIC);
    for v in [VERSION, TABLE_ANGLES as u16, 6, 0] {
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
    if bytes.len() != BINARY_LEN {
        return bad(format!("{} bytes, expected {BINARY_LEN}", bytes.len()));
    }
    if &bytes[..4] != MAGIC {
        return bad("the magic bytes are not PWND".into());
    }
    let word = |at: usize| u16::from_le_bytes([bytes[at], bytes[at + 1]]);
    let header = [word(4), word(6), word(8)];
    if header != [VERSION, TABLE_ANGLES as u16, 6] {
        return bad(format!(
            "version {}, {} angles, {} sensors; expected {VERSION}, {TABLE_ANGLES}, 6",
            header[0], header[1], header[2]
        ));
    }
    let stored = u32::from_le_bytes(bytes[BINARY_LEN - 4..].try_into().expect("4 bytes"));
    let crc = crc32fast::hash(&bytes[..BINARY_LEN - 4]);
    if stored != crc {
        return bad(format!("checksum {stored:08x}, the content's is {crc:08x}"));
    }
    let long = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    let block = |start: usize| -> [[u32; 6]; TABLE_ANGLES] {
        std::array::from_fn(|k| std::array::from_fn(|i| long(start + 4 * (6 * k + i))))
    };
    let table = FixedTable {
        mu: block(12),
        sigma: block(12 + 4 * 6 * TABLE_ANGLES),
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
    out.push_str(" * sensors 1..6 in tube order. See calib/README.md (wind sensor). */\n");
    out.push_str(
        "#ifndef PLUMELAB_WIND_TABLE_H\n#define PLUMELAB_WIND_TABLE_H\n\n#include <stdint.h>\n\n",
    );
    out.push_str(&format!(
        "#define PLUMELAB_WIND_ANGLES {TABLE_ANGLES}\n#define PLUMELAB_WIND_SENSORS 6\n\n"
    ));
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
