//! The coarse score volume S(θ_k, s) over every rotation and searched shift.

use tlo2m_core::Se2;

/// Scores of every coarse rotation `k` and integer shift `s = (sx, sz)` (cells), as defined in
/// the crate docs: `S(k, s) = Σ_c w_c Σ_p Q_c(p) · Ref_c(R_θk (p + s))` (circular over the FFT
/// size). Stored rotation-major, then row `sz + fft_height/2`, then column `sx + fft_width/2`, so
/// shifts run over `[−n/2, n − n/2)` on each axis. Shifts that were not searched (outside
/// `max_translation_m`, or beyond the padding) hold `f32::NEG_INFINITY`, so that a softmax over
/// the volume gives them no mass.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScoreVolume {
    pub(crate) rotations: usize,
    pub(crate) nx: usize,
    pub(crate) nz: usize,
    pub(crate) cell_m: f64,
    pub(crate) data: Vec<f32>,
}

impl ScoreVolume {
    pub(crate) fn new(rotations: usize, nx: usize, nz: usize, cell_m: f64) -> Self {
        Self { rotations, nx, nz, cell_m, data: vec![f32::NEG_INFINITY; rotations * nx * nz] }
    }

    /// Number of rotations.
    pub fn rotations(&self) -> usize {
        self.rotations
    }

    /// Number of shifts along x (the FFT width).
    pub fn shifts_x(&self) -> usize {
        self.nx
    }

    /// Number of shifts along z (the FFT height).
    pub fn shifts_z(&self) -> usize {
        self.nz
    }

    /// The smallest shift `(sx, sz)`, i.e. the shift stored at column 0, row 0: `(−nx/2, −nz/2)`.
    pub fn min_shift(&self) -> [i32; 2] {
        [-((self.nx / 2) as i32), -((self.nz / 2) as i32)]
    }

    /// Yaw of rotation `k`, radians.
    pub fn yaw_rad(&self, k: usize) -> f64 {
        std::f64::consts::TAU * k as f64 / self.rotations.max(1) as f64
    }

    /// All scores, in the documented layout.
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }

    /// The scores of rotation `k` (row `sz + nz/2`, column `sx + nx/2`); empty when out of range.
    pub fn plane(&self, k: usize) -> &[f32] {
        let n = self.nx * self.nz;
        self.data.get(k * n..(k + 1) * n).unwrap_or(&[])
    }

    /// The score of rotation `k` at shift `(sx, sz)`, `None` outside the volume.
    pub fn get(&self, k: usize, sx: i32, sz: i32) -> Option<f32> {
        let [mx, mz] = self.min_shift();
        let (ix, iz) = (sx - mx, sz - mz);
        if k >= self.rotations || ix < 0 || iz < 0 || ix as usize >= self.nx || iz as usize >= self.nz {
            return None;
        }
        self.data.get((k * self.nz + iz as usize) * self.nx + ix as usize).copied()
    }

    /// The `reference_from_query` transform that entry `(k, sx, sz)` scores: yaw `θ_k` and
    /// translation `R_θk · s · cell_m`.
    pub fn reference_from_query(&self, k: usize, sx: i32, sz: i32) -> Se2 {
        pose_from_shift(self.yaw_rad(k), [sx as f64, sz as f64], self.cell_m)
    }

    /// The largest score (`NEG_INFINITY` for an empty volume).
    pub fn max(&self) -> f32 {
        self.data.iter().copied().fold(f32::NEG_INFINITY, f32::max)
    }

    /// `log Σ exp(S / temperature)` over the searched entries, for softmax normalisations such
    /// as the paper's eq. 1 (computed stably around the maximum).
    pub fn log_sum_exp(&self, temperature: f32) -> f32 {
        let m = self.max();
        if !m.is_finite() || temperature <= 0.0 {
            return m;
        }
        let sum: f64 = self.data.iter().map(|&v| (((v - m) / temperature) as f64).exp()).sum();
        m / temperature + sum.ln() as f32
    }
}

/// The pose an integer or sub-cell shift `s` (cells) at yaw `yaw_rad` stands for.
pub(crate) fn pose_from_shift(yaw_rad: f64, s: [f64; 2], cell_m: f64) -> Se2 {
    let r = Se2::new(0.0, 0.0, yaw_rad).rotate(s);
    Se2::new(r[0] * cell_m, r[1] * cell_m, tlo2m_core::wrap_angle(yaw_rad))
}
