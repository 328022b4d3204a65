//! Map files (`.tlo2m`): the envelope as it is on disk, and bodies sealed in a valid envelope
//! so that mutations get past the checksum to the decoder and the checks after it. A map that
//! reads is summarised and drawn, as `tlo2m map show` does.

use crate::bundle::Scratch;
use crate::checked;
use tlo2m_nav::{MAP_FORMAT_VERSION, Memory, envelope};

/// Pixels per cell of the drawing (the command's default).
const PX_PER_CELL: usize = 4;

fn use_map(memory: Memory) {
    let summary = memory.summary("actions");
    assert!(!summary.contains('\n'), "{summary}");
    checked(memory.image(PX_PER_CELL));
}

/// `map`.
pub(crate) fn file(data: &[u8]) {
    let s = Scratch::new("map");
    if let Some(memory) = checked(Memory::read_file(&s.write("map.tlo2m", data))) {
        use_map(memory);
    }
}

/// `body` in an envelope of the current format version with its true length and CRC-32.
pub fn seal(body: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(24 + body.len());
    out.extend_from_slice(&envelope::MAGIC);
    out.extend_from_slice(&MAP_FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(body).to_le_bytes());
    out.extend_from_slice(body);
    out
}

/// `map_body`.
pub(crate) fn body(data: &[u8]) {
    file(&seal(data));
}
