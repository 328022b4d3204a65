//! The binary envelope of `.tlo2m` map files: a fixed header that identifies the file, its
//! format version and a checksum of the body, then the body as MessagePack with named fields
//! (rmp-serde), which is the encoding that still reads back after fields are added
//! (docs/dependencies.md, "Map file format"). Files are written atomically.
//!
//! ```text
//! offset  size  field
//! 0       8     magic  b"TLO2MMAP"
//! 8       4     format version, u32 little-endian
//! 12      8     body length in bytes, u64 little-endian
//! 20      4     CRC-32 (IEEE) of the body, u32 little-endian
//! 24      …     body: MessagePack, named fields
//! ```

use crate::error::{MapFormatError, NavError, Result};
use crc32fast::hash as crc32;
use serde::{Serialize, de::DeserializeOwned};
use std::path::Path;

/// The first bytes of every map file.
pub const MAGIC: [u8; 8] = *b"TLO2MMAP";
/// Header length in bytes.
const HEADER_LEN: usize = 24;

/// Encodes `body` in the envelope of format `version`.
pub fn encode<T: Serialize>(version: u32, body: &T) -> Result<Vec<u8>, MapFormatError> {
    let payload = rmp_serde::to_vec_named(body).map_err(MapFormatError::Encode)?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// Decodes an envelope, accepting format versions up to `max_version`; returns the file's
/// version and its body.
pub fn decode<T: DeserializeOwned>(bytes: &[u8], max_version: u32) -> Result<(u32, T), MapFormatError> {
    if bytes.len() < HEADER_LEN || bytes[..8] != MAGIC {
        return Err(MapFormatError::NoHeader);
    }
    let word = |a: usize, b: usize| bytes[a..b].iter().rev().fold(0u64, |acc, &x| (acc << 8) | x as u64);
    let version = word(8, 12) as u32;
    if version == 0 || version > max_version {
        return Err(MapFormatError::Version { version, max_version });
    }
    let len = word(12, 20);
    let have = (bytes.len() - HEADER_LEN) as u64;
    if len != have {
        return Err(MapFormatError::Length { announced: len, have });
    }
    let payload = &bytes[HEADER_LEN..];
    let crc = word(20, 24) as u32;
    if crc32(payload) != crc {
        return Err(MapFormatError::Checksum);
    }
    let body = rmp_serde::from_slice(payload).map_err(MapFormatError::Body)?;
    Ok((version, body))
}

/// Writes `body` to `path` atomically (temporary file, fsync, rename).
pub fn write_file<T: Serialize>(path: &Path, version: u32, body: &T) -> Result<()> {
    let bytes =
        encode(version, body).map_err(|source| NavError::MapFile { path: path.to_path_buf(), source })?;
    // The write's own error names the file already: keep it, not a second prefix.
    tlo2m_sequence::write_atomically(path, &bytes).map_err(|e| match e {
        tlo2m_sequence::SequenceError::Io { path, source } => NavError::Io { path, source },
        e => NavError::Sequence(e),
    })
}

/// Reads a map file written by [`write_file`].
pub fn read_file<T: DeserializeOwned>(path: &Path, max_version: u32) -> Result<(u32, T)> {
    let bytes = tlo2m_sequence::read_input(path)
        .map_err(|source| NavError::Io { path: path.to_path_buf(), source })?;
    decode(&bytes, max_version).map_err(|source| NavError::MapFile { path: path.to_path_buf(), source })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct V1 {
        nodes: Vec<u32>,
        name: String,
    }

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct V2 {
        nodes: Vec<u32>,
        name: String,
        #[serde(default)]
        extra: Option<f32>,
    }

    #[test]
    fn round_trip_and_added_fields() {
        let v1 = V1 { nodes: vec![1, 2, 3], name: "house".into() };
        let bytes = encode(1, &v1).unwrap();
        let (ver, back): (u32, V1) = decode(&bytes, 1).unwrap();
        assert_eq!((ver, back), (1, V1 { nodes: vec![1, 2, 3], name: "house".into() }));
        // A newer reader with an added field reads the old body.
        let (_, v2): (u32, V2) = decode(&bytes, 2).unwrap();
        assert_eq!(v2.extra, None);
        assert_eq!(v2.nodes, vec![1, 2, 3]);
    }

    #[test]
    fn damaged_files_are_refused_with_a_reason() {
        let bytes = encode(1, &V1 { nodes: vec![7; 100], name: "x".into() }).unwrap();
        let err = |b: &[u8]| decode::<V1>(b, 1).unwrap_err().to_string();
        assert!(err(&bytes[..bytes.len() - 1]).contains("truncated"));
        assert!(err(&bytes[..10]).contains("not a tlo2m map"));
        assert!(err(b"PNG\x89 garbage garbage garbage").contains("not a tlo2m map"));
        let mut flipped = bytes.clone();
        let last = flipped.len() - 3;
        flipped[last] ^= 0x40;
        assert!(err(&flipped).contains("checksum"));
        let mut future = bytes.clone();
        future[8] = 9;
        assert!(err(&future).contains("version 9"));
        let path = std::env::temp_dir().join(format!("tlo2m-envelope-{}.tlo2m", std::process::id()));
        write_file(&path, 1, &V1 { nodes: vec![], name: "y".into() }).unwrap();
        let (_, back): (u32, V1) = read_file(&path, 1).unwrap();
        assert_eq!(back.name, "y");
        std::fs::write(&path, &bytes[..30]).unwrap();
        let e = read_file::<V1>(&path, 1).unwrap_err().to_string();
        assert!(e.contains("tlo2m-envelope") && e.contains("truncated"), "{e}");
        std::fs::remove_file(&path).unwrap();
        let e = read_file::<V1>(&path, 1).unwrap_err().to_string();
        assert!(e.contains("tlo2m-envelope"), "{e}");
    }
}
