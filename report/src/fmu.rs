//! The FMU archive: `modelDescription.xml`, the shared library under
//! `binaries/x86_64-linux/`, and `resources/`, as a ZIP file (stored entries, no compression:
//! the FMI standard accepts both, and stored entries need no compression library), written
//! atomically.

use crate::{write_atomic, ReportError};
use railcurve::fmu::FmuPackage;
use std::path::Path;

/// The FMI platform tuple of the shared library.
pub const PLATFORM: &str = "x86_64-linux";

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as ZIP requires.
fn crc32(data: &[u8]) -> u32 {
    let mut table = [0u32; 256];
    for (i, t) in table.iter_mut().enumerate() {
        let mut c = i as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
        *t = c;
    }
    !data.iter().fold(!0u32, |c, b| {
        table[((c ^ u32::from(*b)) & 0xff) as usize] ^ (c >> 8)
    })
}

/// A ZIP archive of stored entries (APPNOTE 6.3: local headers, central directory, end
/// record; no ZIP64, so every entry and the archive stay below 4 GiB).
fn zip(entries: &[(String, &[u8])]) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    // 1980-01-01 00:00, the DOS epoch: archives are reproducible.
    let (time, date) = (0u16, (1u16 << 5) | 1);
    for (name, data) in entries {
        let size = u32::try_from(data.len()).map_err(|_| format!("`{name}` is 4 GiB or larger"))?;
        let offset =
            u32::try_from(out.len()).map_err(|_| "the archive exceeds 4 GiB".to_string())?;
        let crc = crc32(data);
        let header = |sig: u32, central: bool| {
            let mut h = Vec::new();
            h.extend_from_slice(&sig.to_le_bytes());
            if central {
                h.extend_from_slice(&0x031eu16.to_le_bytes()); // made by: Unix, 3.0
            }
            h.extend_from_slice(&20u16.to_le_bytes()); // version needed
            h.extend_from_slice(&0x0800u16.to_le_bytes()); // UTF-8 names
            h.extend_from_slice(&0u16.to_le_bytes()); // stored
            h.extend_from_slice(&time.to_le_bytes());
            h.extend_from_slice(&date.to_le_bytes());
            h.extend_from_slice(&crc.to_le_bytes());
            h.extend_from_slice(&size.to_le_bytes());
            h.extend_from_slice(&size.to_le_bytes());
            h.extend_from_slice(&(name.len() as u16).to_le_bytes());
            h.extend_from_slice(&0u16.to_le_bytes()); // extra
            if central {
                h.extend_from_slice(&0u16.to_le_bytes()); // comment
                h.extend_from_slice(&0u16.to_le_bytes()); // disk
                h.extend_from_slice(&0u16.to_le_bytes()); // internal attributes
                let mode: u32 = if name.ends_with(".so") {
                    0o100755
                } else {
                    0o100644
                };
                h.extend_from_slice(&(mode << 16).to_le_bytes());
                h.extend_from_slice(&offset.to_le_bytes());
            }
            h.extend_from_slice(name.as_bytes());
            h
        };
        out.extend(header(0x0403_4b50, false));
        out.extend_from_slice(data);
        central.extend(header(0x0201_4b50, true));
    }
    let cd_offset =
        u32::try_from(out.len()).map_err(|_| "the archive exceeds 4 GiB".to_string())?;
    let cd_size = central.len() as u32;
    out.extend(central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&[0u8; 4]); // disk numbers
    let n = u16::try_from(entries.len()).map_err(|_| "too many entries".to_string())?;
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&cd_size.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    Ok(out)
}

/// The archive's bytes: the package and the shared library `library`.
pub fn archive(package: &FmuPackage, library: &[u8]) -> Result<Vec<u8>, String> {
    let lib_name = format!("binaries/{PLATFORM}/{}.so", package.model_identifier);
    let mut entries: Vec<(String, &[u8])> = vec![
        (
            "modelDescription.xml".into(),
            package.model_description.as_bytes(),
        ),
        (lib_name, library),
    ];
    for (name, data) in &package.resources {
        entries.push((format!("resources/{name}"), data));
    }
    zip(&entries)
}

/// Write the FMU to `path` atomically (temporary file, then rename: no partial archive).
pub fn write_fmu(path: &Path, package: &FmuPackage, library: &[u8]) -> Result<(), ReportError> {
    let bytes = archive(package, library).map_err(|message| ReportError::Io {
        path: path.display().to_string(),
        message,
    })?;
    write_atomic(path, &bytes)
}

/// Write an FMU input table as CSV (`time`, then the input names; full precision), atomically.
pub fn write_inputs(path: &Path, table: &railcurve::fmu::InputTable) -> Result<(), ReportError> {
    let mut s = String::from("time");
    for n in &table.names {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for (t, row) in table.times.iter().zip(&table.rows) {
        s.push_str(&format!("{t:e}"));
        for v in row {
            s.push_str(&format!(",{v:e}"));
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The CRC of the standard check string "123456789" is 0xCBF43926 (the CRC-32 catalogue).
    #[test]
    fn crc32_matches_the_check_value() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    /// A stored archive starts with a local header and ends with the end record.
    #[test]
    fn an_archive_has_its_records() {
        let z = zip(&[("a.txt".into(), b"hello".as_slice())]).unwrap();
        assert_eq!(&z[..4], &0x0403_4b50u32.to_le_bytes());
        assert_eq!(
            &z[z.len() - 22..z.len() - 18],
            &0x0605_4b50u32.to_le_bytes()
        );
    }
}
