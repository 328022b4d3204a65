//! Synthetic worlds: walls (line segments) and object blobs, seen through a disc around the
//! map's reference pose, sampled exactly at cell centres (no resampling of a resampled map).

use tlo2m_core::{LocalGrid, Rng, Se2};

/// A floor world: occupancy walls plus blobs of a few classes.
pub struct World {
    pub walls: Vec<([f64; 2], [f64; 2])>,
    /// (centre, radius, class channel ≥ 1)
    pub blobs: Vec<([f64; 2], f64, usize)>,
    pub channels: usize,
}

impl World {
    pub fn random(rng: &mut Rng, channels: usize, extent_m: f64) -> Self {
        let mut walls = Vec::new();
        for _ in 0..8 {
            let a = [rng.uniform(-extent_m, extent_m), rng.uniform(-extent_m, extent_m)];
            let ang = rng.uniform(0.0, std::f64::consts::PI);
            let l = rng.uniform(0.5, 2.5);
            walls.push((a, [a[0] + l * ang.cos(), a[1] + l * ang.sin()]));
        }
        let mut blobs = Vec::new();
        for i in 0..12 {
            let c = [rng.uniform(-extent_m, extent_m), rng.uniform(-extent_m, extent_m)];
            blobs.push((c, rng.uniform(0.08, 0.3), 1 + i % (channels - 1).max(1)));
        }
        Self { walls, blobs, channels }
    }

    /// Feature vector at world point `p`.
    fn features(&self, p: [f64; 2], out: &mut [f32]) {
        out.fill(0.0);
        let mut d_wall = f64::INFINITY;
        for (a, b) in &self.walls {
            d_wall = d_wall.min(dist_to_segment(p, *a, *b));
        }
        // Walls 0.1 m thick with a soft edge; free space (negative) elsewhere.
        out[0] = if d_wall < 0.05 {
            1.0
        } else if d_wall < 0.1 {
            (1.0 - (d_wall - 0.05) / 0.05) as f32
        } else {
            -0.3
        };
        for (c, r, ch) in &self.blobs {
            if *ch < self.channels {
                let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
                out[*ch] += (-(d2 / (r * r))).exp() as f32;
            }
        }
    }

    /// The local map seen from `world_from_body` (visible within `view_m` of the pose).
    pub fn map(&self, grid: LocalGrid, world_from_body: Se2, view_m: f64) -> Vec<Vec<f32>> {
        let mut planes = vec![vec![0.0f32; grid.len()]; self.channels];
        let mut f = vec![0.0f32; self.channels];
        for r in 0..grid.height {
            for c in 0..grid.width {
                let b = grid.center(c, r);
                if b.0.hypot(b.1) > view_m {
                    continue;
                }
                self.features(world_from_body.transform_point([b.0, b.1]), &mut f);
                for (plane, &v) in planes.iter_mut().zip(&f) {
                    plane[r * grid.width + c] = v;
                }
            }
        }
        planes
    }
}

fn dist_to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dz) / (dx * dx + dz * dz)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dz)
}

pub fn refs(planes: &[Vec<f32>]) -> Vec<&[f32]> {
    planes.iter().map(|p| p.as_slice()).collect()
}

pub fn random_planes(rng: &mut Rng, channels: usize, len: usize) -> Vec<Vec<f32>> {
    (0..channels).map(|_| (0..len).map(|_| rng.uniform(-1.0, 1.0) as f32).collect()).collect()
}
