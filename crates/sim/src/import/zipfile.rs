//! A small, bounds-checked reader of zip archives (PKWARE APPNOTE 6.3, the subset Sweet Home 3D
//! and Java's `jar` write): the end-of-central-directory record, the central directory, local
//! headers, and entries that are stored (method 0) or deflated (method 8, inflated by
//! `miniz_oxide`), each checked against its CRC-32. Zip64, multi-disk archives and encryption are
//! reported as unsupported rather than misread.
//!
//! Why not the `zip` crate: it brings a dozen dependencies (several compression formats, crypto)
//! for what is here a few hundred lines over `miniz_oxide`, which the workspace already has.
//! Every offset and length read from the file is checked before it is used, so a truncated or
//! corrupt archive is an error naming the file, never a panic or an unbounded allocation.

use crate::error::{Result, SimError};
use crc32fast::hash as crc32;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Signature of the end-of-central-directory record.
const EOCD_SIGNATURE: u32 = 0x0605_4b50;
/// Signature of a central-directory file header.
const CENTRAL_SIGNATURE: u32 = 0x0201_4b50;
/// Signature of a local file header.
const LOCAL_SIGNATURE: u32 = 0x0403_4b50;
/// Fixed size of the end-of-central-directory record (without its comment).
const EOCD_BYTES: usize = 22;
/// The longest archive comment (its length is a u16), bounding the backwards search for the EOCD.
const MAX_COMMENT_BYTES: usize = u16::MAX as usize;
/// Fixed size of a central-directory file header (without name, extra field and comment).
const CENTRAL_BYTES: usize = 46;
/// Fixed size of a local file header (without name and extra field).
const LOCAL_BYTES: usize = 30;
/// Compression method: stored.
const METHOD_STORED: u16 = 0;
/// Compression method: deflated.
const METHOD_DEFLATED: u16 = 8;
/// General-purpose flag bit 0: the entry is encrypted.
const FLAG_ENCRYPTED: u16 = 1;
/// A 32-bit field of this value means "see the zip64 extra field".
const ZIP64_MARKER: u32 = u32::MAX;

/// A zip reading failure inside this module: what is wrong, without the path (added on the way out).
#[derive(Debug, Clone, PartialEq, Eq)]
struct ZipError(String);

/// One file of the central directory.
#[derive(Clone, Debug)]
struct Entry {
    method: u16,
    flags: u16,
    crc32: u32,
    compressed_size: usize,
    uncompressed_size: usize,
    local_header_offset: usize,
}

/// A zip archive held in memory, with its central directory indexed by entry name.
#[derive(Clone, Debug)]
pub(crate) struct ZipArchive {
    path: PathBuf,
    bytes: Vec<u8>,
    entries: HashMap<String, Entry>,
}

/// Little-endian field reads that fail instead of panicking past the end.
fn u16_at(bytes: &[u8], at: usize) -> Result<u16, ZipError> {
    bytes
        .get(at..at.saturating_add(2))
        .map(|b| u16::from_le_bytes([b[0], b[1]]))
        .ok_or_else(|| ZipError(format!("truncated archive: 2-byte field at offset {at} is past the end")))
}

fn u32_at(bytes: &[u8], at: usize) -> Result<u32, ZipError> {
    bytes
        .get(at..at.saturating_add(4))
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .ok_or_else(|| ZipError(format!("truncated archive: 4-byte field at offset {at} is past the end")))
}

fn slice(bytes: &[u8], at: usize, len: usize) -> Result<&[u8], ZipError> {
    at.checked_add(len).and_then(|end| bytes.get(at..end)).ok_or_else(|| {
        ZipError(format!(
            "truncated archive: {len} bytes at offset {at} are past the end ({} bytes)",
            bytes.len()
        ))
    })
}

impl ZipArchive {
    /// Reads and indexes the archive at `path`: [`SimError::Io`] when it cannot be read,
    /// [`SimError::Parse`] when it is not a valid zip.
    pub(crate) fn open(path: &Path) -> Result<Self> {
        let bytes = tlo2m_sequence::read_input(path)
            .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
        Self::from_bytes(path, bytes)
    }

    /// An archive from bytes in memory (named `path` in messages).
    pub(crate) fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Self> {
        let entries = parse_central_directory(&bytes)
            .map_err(|e| SimError::Parse { path: path.to_path_buf(), message: e.0 })?;
        Ok(Self { path: path.to_path_buf(), bytes, entries })
    }

    /// The file the archive was read from.
    pub(crate) fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the archive has an entry of this exact name.
    #[cfg(test)]
    pub(crate) fn contains(&self, name: &str) -> bool {
        self.entries.contains_key(name)
    }

    /// Entry names, in no particular order.
    #[cfg(test)]
    pub(crate) fn names(&self) -> impl Iterator<Item = &str> {
        self.entries.keys().map(String::as_str)
    }

    /// The uncompressed contents of entry `name`; `Ok(None)` when there is no such entry, and
    /// [`SimError::Parse`] naming the archive and the entry when it cannot be extracted.
    pub(crate) fn read(&self, name: &str) -> Result<Option<Vec<u8>>> {
        self.read_entry(name).map_err(|e| SimError::Parse { path: self.path.clone(), message: e.0 })
    }

    fn read_entry(&self, name: &str) -> Result<Option<Vec<u8>>, ZipError> {
        let Some(entry) = self.entries.get(name) else { return Ok(None) };
        let err = |message: String| ZipError(format!("entry {name:?}: {message}"));
        if entry.flags & FLAG_ENCRYPTED != 0 {
            return Err(err("encrypted entries are not supported".into()));
        }
        let at = entry.local_header_offset;
        if u32_at(&self.bytes, at).map_err(|e| err(e.0))? != LOCAL_SIGNATURE {
            return Err(err(format!("no local file header at offset {at} (corrupt archive)")));
        }
        let name_len = u16_at(&self.bytes, at + 26).map_err(|e| err(e.0))? as usize;
        let extra_len = u16_at(&self.bytes, at + 28).map_err(|e| err(e.0))? as usize;
        let data_at = at + LOCAL_BYTES + name_len + extra_len;
        let data = slice(&self.bytes, data_at, entry.compressed_size).map_err(|e| err(e.0))?;
        if entry.uncompressed_size as u64 > tlo2m_sequence::MAX_INPUT_BYTES {
            return Err(err(format!(
                "{} bytes inflated, more than the {} an input may have",
                entry.uncompressed_size,
                tlo2m_sequence::MAX_INPUT_BYTES
            )));
        }
        let out = match entry.method {
            METHOD_STORED => {
                if entry.compressed_size != entry.uncompressed_size {
                    return Err(err("stored entry whose sizes differ (corrupt archive)".into()));
                }
                data.to_vec()
            }
            METHOD_DEFLATED => {
                // The limit bounds the allocation by the size the directory declares.
                let out =
                    miniz_oxide::inflate::decompress_to_vec_with_limit(data, entry.uncompressed_size.max(1))
                        .map_err(|e| err(format!("corrupt deflate data ({:?})", e.status)))?;
                if out.len() != entry.uncompressed_size {
                    return Err(err(format!(
                        "inflated to {} bytes, the directory says {} (corrupt archive)",
                        out.len(),
                        entry.uncompressed_size
                    )));
                }
                out
            }
            m => {
                return Err(err(format!(
                    "compression method {m} is not supported (only stored and deflated)"
                )));
            }
        };
        let crc = crc32(&out);
        if crc != entry.crc32 {
            return Err(err(format!(
                "CRC-32 {crc:08x} does not match the directory's {:08x} (corrupt archive)",
                entry.crc32
            )));
        }
        Ok(Some(out))
    }
}

/// Finds the end-of-central-directory record (searching backwards over a possible comment) and
/// reads every central-directory header.
fn parse_central_directory(bytes: &[u8]) -> Result<HashMap<String, Entry>, ZipError> {
    if bytes.len() < EOCD_BYTES {
        return Err(ZipError(format!("not a zip archive: {} bytes, too short", bytes.len())));
    }
    let last = bytes.len() - EOCD_BYTES;
    let first = last.saturating_sub(MAX_COMMENT_BYTES);
    let eocd = (first..=last)
        .rev()
        .find(|&at| u32_at(bytes, at).is_ok_and(|s| s == EOCD_SIGNATURE))
        .ok_or_else(|| ZipError("not a zip archive: no end-of-central-directory record".into()))?;
    let disk = u16_at(bytes, eocd + 4)?;
    let cd_disk = u16_at(bytes, eocd + 6)?;
    let count = u16_at(bytes, eocd + 10)? as usize;
    let cd_size = u32_at(bytes, eocd + 12)?;
    let cd_offset = u32_at(bytes, eocd + 16)?;
    if disk != 0 || cd_disk != 0 {
        return Err(ZipError("multi-disk archives are not supported".into()));
    }
    if cd_size == ZIP64_MARKER || cd_offset == ZIP64_MARKER || count == u16::MAX as usize {
        return Err(ZipError("zip64 archives are not supported".into()));
    }
    let (cd_offset, cd_size) = (cd_offset as usize, cd_size as usize);
    if cd_offset.checked_add(cd_size).is_none_or(|end| end > eocd) {
        return Err(ZipError(format!(
            "central directory ({cd_size} bytes at offset {cd_offset}) overlaps the end record at {eocd} (corrupt archive)"
        )));
    }
    let mut entries = HashMap::with_capacity(count);
    let mut at = cd_offset;
    for i in 0..count {
        if u32_at(bytes, at)? != CENTRAL_SIGNATURE {
            return Err(ZipError(format!(
                "central directory entry {i} of {count}: bad signature at offset {at} (corrupt archive)"
            )));
        }
        let flags = u16_at(bytes, at + 8)?;
        let method = u16_at(bytes, at + 10)?;
        let crc32 = u32_at(bytes, at + 16)?;
        let compressed = u32_at(bytes, at + 20)?;
        let uncompressed = u32_at(bytes, at + 24)?;
        let name_len = u16_at(bytes, at + 28)? as usize;
        let extra_len = u16_at(bytes, at + 30)? as usize;
        let comment_len = u16_at(bytes, at + 32)? as usize;
        let local = u32_at(bytes, at + 42)?;
        let name_bytes = slice(bytes, at + CENTRAL_BYTES, name_len)?;
        if [compressed, uncompressed, local].contains(&ZIP64_MARKER) {
            return Err(ZipError("zip64 entries are not supported".into()));
        }
        // Names are UTF-8 (flag bit 11) or, in old archives, CP437: lossy decoding keeps ASCII
        // names, which is what model paths are, exact.
        let name = String::from_utf8_lossy(name_bytes).into_owned();
        entries.insert(
            name,
            Entry {
                method,
                flags,
                crc32,
                compressed_size: compressed as usize,
                uncompressed_size: uncompressed as usize,
                local_header_offset: local as usize,
            },
        );
        at += CENTRAL_BYTES + name_len + extra_len + comment_len;
    }
    Ok(entries)
}

/// Writes a zip archive of `(name, contents, deflate?)` entries: the tests' way to build
/// `.sh3d` files (and broken ones) without shipping binary fixtures.
#[cfg(test)]
pub(crate) fn write_zip(entries: &[(&str, &[u8], bool)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data, deflate) in entries {
        let offset = out.len() as u32;
        let (method, stored) = if *deflate {
            (METHOD_DEFLATED, miniz_oxide::deflate::compress_to_vec(data, 6))
        } else {
            (METHOD_STORED, data.to_vec())
        };
        let crc = crc32(data);
        let header = |sig: u32, central: bool| {
            let mut h = Vec::new();
            h.extend_from_slice(&sig.to_le_bytes());
            if central {
                h.extend_from_slice(&20u16.to_le_bytes()); // version made by
            }
            h.extend_from_slice(&20u16.to_le_bytes()); // version needed
            h.extend_from_slice(&0u16.to_le_bytes()); // flags
            h.extend_from_slice(&method.to_le_bytes());
            h.extend_from_slice(&[0; 4]); // time, date
            h.extend_from_slice(&crc.to_le_bytes());
            h.extend_from_slice(&(stored.len() as u32).to_le_bytes());
            h.extend_from_slice(&(data.len() as u32).to_le_bytes());
            h.extend_from_slice(&(name.len() as u16).to_le_bytes());
            h.extend_from_slice(&0u16.to_le_bytes()); // extra
            if central {
                h.extend_from_slice(&[0; 6]); // comment len, disk, internal attrs
                h.extend_from_slice(&[0; 4]); // external attrs
                h.extend_from_slice(&offset.to_le_bytes());
            }
            h.extend_from_slice(name.as_bytes());
            h
        };
        out.extend(header(LOCAL_SIGNATURE, false));
        out.extend_from_slice(&stored);
        central.extend(header(CENTRAL_SIGNATURE, true));
    }
    let cd_offset = out.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&EOCD_SIGNATURE.to_le_bytes());
    out.extend_from_slice(&[0; 4]); // disks
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    out.extend_from_slice(&(central.len() as u32).to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn archive(bytes: Vec<u8>) -> Result<ZipArchive, String> {
        ZipArchive::from_bytes(Path::new("test.zip"), bytes).map_err(|e| e.to_string())
    }

    #[test]
    fn stored_and_deflated_round_trip() {
        let long = "Home.xml ".repeat(500);
        let zip = write_zip(&[("a.txt", b"hello", false), ("dir/b.xml", long.as_bytes(), true)]);
        let z = archive(zip).unwrap();
        assert_eq!(z.read("a.txt").unwrap().unwrap(), b"hello");
        assert_eq!(z.read("dir/b.xml").unwrap().unwrap(), long.as_bytes());
        assert_eq!(z.read("missing").unwrap(), None);
        assert!(z.contains("a.txt") && !z.contains("b.xml"));
        assert_eq!(z.names().count(), 2);
    }

    #[test]
    fn corrupt_archives_are_errors_not_panics() {
        assert!(archive(Vec::new()).unwrap_err().contains("too short"));
        assert!(archive(vec![0x55; 1000]).unwrap_err().contains("no end-of-central-directory"));
        let good = write_zip(&[("a.txt", b"hello hello hello hello", true), ("b", b"x", false)]);
        // Every truncation and every single-byte corruption either fails cleanly or reads.
        for cut in 0..good.len() {
            if let Ok(z) = archive(good[..cut].to_vec()) {
                let _ = z.read("a.txt");
                let _ = z.read("b");
            }
        }
        for i in 0..good.len() {
            for v in [0x00, 0xff, 0x7f] {
                let mut bad = good.clone();
                bad[i] = v;
                if let Ok(z) = archive(bad) {
                    let _ = z.read("a.txt");
                    let _ = z.read("b");
                }
            }
        }
        // Flipping a data byte is caught by the CRC.
        let mut bad = write_zip(&[("a.txt", b"hello", false)]);
        bad[LOCAL_BYTES + 5] ^= 1;
        let err = archive(bad).unwrap().read("a.txt").unwrap_err().to_string();
        assert!(err.contains("CRC-32") && err.contains("a.txt") && err.contains("test.zip"), "{err}");
    }
}
