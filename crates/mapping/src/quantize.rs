//! Compact storage of an O2M: one byte per channel and cell.
//!
//! Code 128 is exactly log-odds 0, so unknown stays unknown. Codes 0..=127 cover
//! `[min_log_odds, 0)` in steps of `−min_log_odds / 128` and codes 129..=255 cover
//! `(0, max_log_odds]` in steps of `max_log_odds / 127`; with the default clamp (−2, 3.5) the steps
//! are 0.0156 and 0.0276 log-odds. A value rounds to its nearest code (error ≤ half a step), except
//! that a known value nearer to 0 than half a step takes the first code of its sign (error < one
//! step), so that a known cell never decodes as unknown and free never decodes as occupied.

use crate::config::O2mConfig;
use crate::error::{MappingError, Result};
use crate::o2m::O2m;
use serde::{Deserialize, Serialize};

/// The code of log-odds 0 (unknown).
pub const UNKNOWN_CODE: u8 = 128;

/// Magic bytes and version of [`QuantizedO2m::to_bytes`].
const MAGIC: &[u8; 4] = b"O2MQ";
const VERSION: u8 = 1;

/// An O2M quantised to `u8` codes, with the config (grid and sensor model) it was built with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuantizedO2m {
    config: O2mConfig,
    codes: Vec<u8>,
}

fn steps(config: &O2mConfig) -> (f32, f32) {
    (-config.min_log_odds / 128.0, config.max_log_odds / 127.0)
}

fn encode(l: f32, neg_step: f32, pos_step: f32) -> u8 {
    if l > 0.0 {
        (128.0 + (l / pos_step).round().clamp(1.0, 127.0)) as u8
    } else if l < 0.0 {
        (128.0 - (-l / neg_step).round().clamp(1.0, 128.0)) as u8
    } else {
        UNKNOWN_CODE
    }
}

fn decode(code: u8, neg_step: f32, pos_step: f32) -> f32 {
    let k = code as i32 - UNKNOWN_CODE as i32;
    match k.signum() {
        1 => k as f32 * pos_step,
        -1 => k as f32 * neg_step,
        _ => 0.0,
    }
}

impl QuantizedO2m {
    /// Quantises a map.
    pub fn from_o2m(map: &O2m) -> Self {
        let (neg, pos) = steps(map.config());
        Self { config: *map.config(), codes: map.log_odds().iter().map(|&l| encode(l, neg, pos)).collect() }
    }

    /// The map back, each value within [`QuantizedO2m::max_error`] of the original.
    pub fn to_o2m(&self) -> Result<O2m> {
        let (neg, pos) = steps(&self.config);
        O2m::from_log_odds(self.config, self.codes.iter().map(|&c| decode(c, neg, pos)).collect())
    }

    /// The largest round-trip error of a value at least half a step from 0, log-odds (half the
    /// larger step); values nearer to 0 are off by less than twice this.
    pub fn max_error(&self) -> f32 {
        let (neg, pos) = steps(&self.config);
        neg.max(pos) / 2.0
    }

    /// The config of the quantised map.
    pub fn config(&self) -> &O2mConfig {
        &self.config
    }

    /// The codes, in the layout of [`O2m::log_odds`].
    pub fn codes(&self) -> &[u8] {
        &self.codes
    }

    /// Size in memory: the codes and the config, bytes.
    pub fn bytes(&self) -> usize {
        self.codes.len() + std::mem::size_of::<O2mConfig>()
    }

    /// A self-describing binary form: `O2MQ`, a version byte, the config as JSON prefixed by
    /// its length (u32, little-endian), then the codes.
    pub fn to_bytes(&self) -> Vec<u8> {
        // Serialising a plain struct of numbers cannot fail; an empty config would be refused on read.
        let config = serde_json::to_vec(&self.config).unwrap_or_default();
        let mut out = Vec::with_capacity(9 + config.len() + self.codes.len());
        out.extend_from_slice(MAGIC);
        out.push(VERSION);
        out.extend_from_slice(&(config.len() as u32).to_le_bytes());
        out.extend_from_slice(&config);
        out.extend_from_slice(&self.codes);
        out
    }

    /// Reads [`QuantizedO2m::to_bytes`]'s form, checking the magic, version, config and size.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let bad = |m: String| MappingError::Decode(m);
        let header = bytes.get(..9).ok_or_else(|| bad(format!("{} bytes is too short", bytes.len())))?;
        if &header[..4] != MAGIC {
            return Err(bad("not a quantised O2M (bad magic)".into()));
        }
        if header[4] != VERSION {
            return Err(bad(format!("version {} (this build reads {VERSION})", header[4])));
        }
        let len = u32::from_le_bytes([header[5], header[6], header[7], header[8]]) as usize;
        let config_bytes = bytes.get(9..9 + len).ok_or_else(|| bad("truncated config".into()))?;
        let config: O2mConfig =
            serde_json::from_slice(config_bytes).map_err(|e| bad(format!("config: {e}")))?;
        Self::from_codes(config, bytes[9 + len..].to_vec())
    }

    /// A quantised map from its config and codes (in the layout of [`O2m::log_odds`]), checking
    /// the config and the number of codes.
    pub fn from_codes(config: O2mConfig, codes: Vec<u8>) -> Result<Self> {
        config.validate()?;
        let expected = crate::o2m::NUM_CHANNELS * config.grid.len();
        if codes.len() != expected {
            return Err(MappingError::SizeMismatch {
                what: "quantised O2M codes",
                expected,
                found: codes.len(),
            });
        }
        Ok(Self { config, codes })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::Rng;

    #[test]
    fn codes_keep_zero_and_sign() {
        let (neg, pos) = steps(&O2mConfig::default());
        assert_eq!(encode(0.0, neg, pos), UNKNOWN_CODE);
        assert_eq!(decode(UNKNOWN_CODE, neg, pos), 0.0);
        assert_eq!(encode(1e-6, neg, pos), 129);
        assert_eq!(encode(-1e-6, neg, pos), 127);
        assert_eq!(encode(3.5, neg, pos), 255);
        assert_eq!(encode(-2.0, neg, pos), 0);
        assert!((decode(255, neg, pos) - 3.5).abs() < 1e-6);
        assert!((decode(0, neg, pos) + 2.0).abs() < 1e-6);
    }

    #[test]
    fn seeded_round_trip_is_within_the_bound() {
        let cfg = O2mConfig::default();
        let mut rng = Rng::new(31);
        let n = crate::o2m::NUM_CHANNELS * cfg.grid.len();
        let values: Vec<f32> = (0..n)
            .map(|_| match rng.below(4) {
                0 => 0.0,
                1 => rng.uniform(-0.01, 0.01) as f32,
                _ => rng.uniform(-2.0, 3.5) as f32,
            })
            .collect();
        let map = O2m::from_log_odds(cfg, values).unwrap();
        let q = QuantizedO2m::from_o2m(&map);
        assert_eq!(q.bytes(), n + std::mem::size_of::<O2mConfig>());
        let back = QuantizedO2m::from_bytes(&q.to_bytes()).unwrap();
        assert_eq!(back, q);
        let json: QuantizedO2m = serde_json::from_str(&serde_json::to_string(&q).unwrap()).unwrap();
        assert_eq!(json, q);
        let m2 = back.to_o2m().unwrap();
        let bound = q.max_error();
        for (&a, &b) in map.log_odds().iter().zip(m2.log_odds()) {
            assert_eq!(a == 0.0, b == 0.0, "known-ness changed: {a} -> {b}");
            assert_eq!(a > 0.0, b > 0.0, "sign changed: {a} -> {b}");
            let tol = if a.abs() >= bound { bound } else { 2.0 * bound };
            assert!((a - b).abs() <= tol + 1e-6, "{a} -> {b}");
        }
    }

    #[test]
    fn corrupt_bytes_are_refused() {
        let q = QuantizedO2m::from_o2m(&O2m::new(O2mConfig::default()).unwrap());
        let b = q.to_bytes();
        assert!(QuantizedO2m::from_bytes(&b[..5]).is_err());
        assert!(QuantizedO2m::from_bytes(&b[..b.len() - 1]).is_err());
        let mut m = b.clone();
        m[0] = b'X';
        assert!(QuantizedO2m::from_bytes(&m).is_err());
        let mut v = b.clone();
        v[4] = 9;
        assert!(QuantizedO2m::from_bytes(&v).is_err());
        let mut l = b;
        l[5] = 0xff;
        assert!(QuantizedO2m::from_bytes(&l).is_err());
    }
}
