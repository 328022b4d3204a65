//! The localizability dataset: its shards (panoramas and scores), read as they are and sealed
//! with a valid checksum so that mutations reach the header and payload checks, and its
//! manifest (`dataset.json`).

use crate::bundle::Scratch;
use crate::checked;
use tlo2m_learn::dataset::{Manifest, PanoramaShard, ScoreShard};

/// `data` with its checksum made right, when it has the current magic and room for one.
fn seal(data: &[u8]) -> Option<Vec<u8>> {
    if data.len() < 20 || &data[..8] != b"TLO2MDS2" {
        return None;
    }
    let mut out = data.to_vec();
    let crc = crc32fast::hash(&out[20..]);
    out[16..20].copy_from_slice(&crc.to_le_bytes());
    Some(out)
}

/// `shard`.
pub(crate) fn shard(data: &[u8]) {
    let s = Scratch::new("shard");
    let sealed = seal(data);
    for bytes in std::iter::once(data).chain(sealed.as_deref()) {
        let path = s.write("shard.bin", bytes);
        if let Some(p) = checked(PanoramaShard::read(&path)) {
            assert!(p.samples.iter().all(|x| x.observation.rgb.len() == 3 * x.observation.depth_m.len()));
        }
        if let Some(sc) = checked(ScoreShard::read(&path)) {
            assert_eq!(sc.indices.len(), sc.scores.len());
            for i in 0..sc.len() {
                assert_eq!(sc.row(i).len(), sc.refs);
            }
        }
    }
}

/// `manifest`.
pub(crate) fn manifest(data: &[u8]) {
    let s = Scratch::new("manifest");
    s.write("dataset.json", data);
    if let Some(m) = checked(Manifest::read(s.dir())) {
        let shards = m.shards();
        for k in 0..shards.min(4) {
            let r = m.shard_range(k);
            assert!(r.start <= r.end && r.end <= m.samples, "{r:?}");
        }
        if m.samples > 0 {
            assert!(m.scene_of(m.samples - 1) < m.scenes.len().max(1));
        }
    }
}
