//! The reference side kept across matches: [`PreparedMap`], a reference map's scaled, padded
//! planes and its base rotations' spectra, made by [`Matcher::prepare`]; and [`check_map`], the
//! checks of a map's channel count, plane sizes and finiteness that every match starts with.

use tlo2m_core::LocalGrid;

use super::{MAX_LANES, Matcher};
use crate::error::MatchError;
use crate::rotate::{Bbox, pad_plane, padded_len};

/// A reference map with its rotation stack's spectra precomputed by [`Matcher::prepare`], to be
/// matched against many query maps with [`Matcher::match_prepared`]. Only channels with a
/// non-zero weight and a non-zero value are kept (the others contribute exactly nothing).
#[derive(Clone, Debug, Default)]
pub struct PreparedMap {
    pub(super) grid: Option<LocalGrid>,
    pub(super) rotations: usize,
    pub(super) fft: (usize, usize),
    pub(super) channels: usize,
    pub(super) active: Vec<usize>,
    /// Active planes scaled by `w_c / (nx · nz)` (the FFT normalisation folded in), padded
    /// ([`padded_len`] cells each) for the resampler.
    planes: Vec<f32>,
    /// Boxes covering the non-zero cells of the active planes, plane after plane.
    boxes: Vec<Bbox>,
    /// The range of `boxes` of each active plane.
    box_ranges: Vec<(usize, usize)>,
    /// Spectra of the base rotations: `[j][a][i]`, split real and imaginary planes.
    pub(super) re: Vec<f32>,
    pub(super) im: Vec<f32>,
}

impl PreparedMap {
    /// Active plane `a` (padded, `plen` cells) and its boxes, for the resampler.
    pub(super) fn plane(&self, a: usize, plen: usize) -> (&[f32], &[Bbox]) {
        let (b0, b1) = self.box_ranges[a];
        (&self.planes[a * plen..(a + 1) * plen], &self.boxes[b0..b1])
    }

    /// Number of channels of the map it was made from.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// The channels kept (non-zero weight and content), in increasing order.
    pub fn active_channels(&self) -> &[usize] {
        &self.active
    }

    /// Bytes held by the precomputed spectra and planes.
    pub fn bytes(&self) -> usize {
        (self.planes.len() + self.re.len() + self.im.len()) * std::mem::size_of::<f32>()
    }
}

impl Matcher {
    /// The scaled, padded planes of `reference` and their boxes into `out`, without spectra.
    pub(super) fn prepare_planes(
        &mut self,
        reference: &[&[f32]],
        weights: &[f32],
        out: &mut PreparedMap,
    ) -> Result<(), MatchError> {
        for (channel, &value) in weights.iter().enumerate() {
            if !value.is_finite() {
                return Err(MatchError::NonFiniteWeight { channel, value });
            }
        }
        check_map(reference, "reference", weights.len(), self.grid, &mut self.nonzero)?;
        let (w, h) = (self.grid.width, self.grid.height);
        out.grid = Some(self.grid);
        out.rotations = self.config.rotations;
        out.fft = (self.nx, self.nz);
        out.channels = weights.len();
        out.active.clear();
        out.active.extend((0..weights.len()).filter(|&c| self.nonzero[c] && weights[c] != 0.0));
        let n_active = out.active.len();
        let norm = 1.0 / (self.nx * self.nz) as f32;
        let plen = padded_len(w, h);
        out.planes.resize(n_active * plen, 0.0);
        out.boxes.clear();
        out.box_ranges.clear();
        for (a, &c) in out.active.iter().enumerate() {
            let dst = &mut out.planes[a * plen..(a + 1) * plen];
            let b0 = out.boxes.len();
            pad_plane(reference[c], w, h, weights[c] * norm, dst, &mut out.boxes);
            out.box_ranges.push((b0, out.boxes.len()));
        }
        Ok(())
    }
}

/// Checks channel count, plane sizes and finiteness; records which channels are non-zero.
#[inline(never)]
pub(crate) fn check_map(
    map: &[&[f32]],
    name: &'static str,
    channels: usize,
    grid: LocalGrid,
    nonzero: &mut Vec<bool>,
) -> Result<(), MatchError> {
    if map.len() != channels {
        return Err(MatchError::ChannelCount { map: name, expected: channels, found: map.len() });
    }
    nonzero.clear();
    for (channel, plane) in map.iter().enumerate() {
        if plane.len() != grid.len() {
            return Err(MatchError::PlaneSize {
                map: name,
                channel,
                expected: grid.len(),
                found: plane.len(),
                width: grid.width,
                height: grid.height,
            });
        }
        // One vectorised pass for both questions, on the magnitude bits `m` (all but the sign):
        // a value is non-zero when `m` is, and non-finite when its exponent is all ones, i.e.
        // `m ≥ 0x7F80_0000`, which is when `m + 0x0080_0000` (at most 0x807F_FFFF, no
        // overflow) has its top bit set. Two ORs and an add per value.
        const MAGNITUDE: u32 = 0x7FFF_FFFF;
        const TO_TOP_BIT: u32 = 0x0080_0000;
        let (mut nz, mut bad) = ([0u32; MAX_LANES], [0u32; MAX_LANES]);
        let chunks = plane.chunks_exact(MAX_LANES);
        let tail = chunks.remainder();
        for c in chunks {
            for l in 0..MAX_LANES {
                let m = c[l].to_bits() & MAGNITUDE;
                nz[l] |= m;
                bad[l] |= m + TO_TOP_BIT;
            }
        }
        for &v in tail {
            let m = v.to_bits() & MAGNITUDE;
            nz[0] |= m;
            bad[0] |= m + TO_TOP_BIT;
        }
        let any = nz.iter().any(|&x| x != 0);
        if bad.iter().any(|&x| x & !MAGNITUDE != 0)
            && let Some(i) = plane.iter().position(|v| !v.is_finite())
        {
            return Err(MatchError::NonFinite {
                map: name,
                channel,
                col: i % grid.width,
                row: i / grid.width,
                value: plane[i],
            });
        }
        nonzero.push(any);
    }
    Ok(())
}
