//! Scenes shared by the tests: an analytic round room and rendered house panoramas.

use tlo2m_core::{Equirect, LocalGrid, Rng, Se2};
use tlo2m_mapping::{Channel, O2m};
use tlo2m_sequence::{CameraInfo, Observation};
use tlo2m_sim::{Detector, Frame, Observer, RenderConfig, World};

/// Camera height of the protocol, metres.
pub const CAMERA_HEIGHT_M: f32 = 0.88;

/// What a ray of the round room hits.
pub struct RoomHit {
    /// Azimuth of the ray, radians to the left of ahead, in [0, 2π).
    pub azimuth_rad: f32,
    /// Height of the return above the floor, metres.
    pub y_m: f32,
    /// Whether the return is on the wall (not the floor or the ceiling).
    pub wall: bool,
}

/// A panorama taken at the centre of a round room: a cylindrical wall of `radius_m` around the
/// camera, a floor at 0 and a ceiling at `ceiling_m`; `label` gives each return's class id.
pub fn round_room(
    cam: &Equirect,
    radius_m: f32,
    ceiling_m: f32,
    label: impl Fn(&RoomHit) -> u8,
) -> Observation {
    let mut obs = Observation::blank(cam.width, cam.height);
    let h = CAMERA_HEIGHT_M;
    for v in 0..cam.height {
        for u in 0..cam.width {
            let d = cam.ray_at_pixel(u, v);
            let horiz = d.x.hypot(d.z);
            let t_wall = radius_m / horiz;
            let t_floor = if d.y < 0.0 { h / -d.y } else { f32::INFINITY };
            let t_ceil = if d.y > 0.0 { (ceiling_m - h) / d.y } else { f32::INFINITY };
            let t = t_wall.min(t_floor).min(t_ceil);
            let i = v * cam.width + u;
            obs.depth_m[i] = t;
            let hit = RoomHit { azimuth_rad: cam.azimuth_of(u as f32), y_m: h + d.y * t, wall: t == t_wall };
            obs.semantic[i] = label(&hit);
        }
    }
    obs
}

/// The camera description of a default panorama at the protocol's height.
pub fn camera_info(cam: Equirect) -> CameraInfo {
    CameraInfo {
        equirect: cam,
        height_m: CAMERA_HEIGHT_M,
        depth_units_per_m: 1000.0,
        min_depth_m: 0.1,
        max_depth_m: 10.0,
    }
}

/// Horizontal distance of a cell's centre from the grid's origin, metres.
pub fn centre_radius(grid: &LocalGrid, c: usize, r: usize) -> f64 {
    let (x, z) = grid.center(c, r);
    x.hypot(z)
}

/// Whether every channel of flat cell `i` is exactly 0.
pub fn is_unknown(map: &O2m, i: usize) -> bool {
    Channel::all().all(|ch| map.plane(ch)[i] == 0.0)
}

/// A rendered house with an oracle detector.
pub struct House {
    /// The world.
    pub world: World,
}

impl House {
    /// Loads `house:train/0`.
    pub fn load() -> Self {
        Self { world: World::load("house:train/0").unwrap() }
    }

    /// `n` seeded navigable poses.
    pub fn poses(&self, seed: u64, n: usize) -> Vec<Se2> {
        let mut rng = Rng::new(seed);
        (0..n)
            .map(|_| {
                let (x, z) = self.world.nav.random_navigable_point(&mut rng);
                Se2::new(x, z, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
            })
            .collect()
    }

    /// The observation at a pose and its ground truth.
    pub fn observe(&self, pose: &Se2, seed: u64) -> (Observation, Frame, CameraInfo) {
        let observer = Observer::new(&self.world, RenderConfig::default(), Detector::Oracle);
        let (obs, frame) = observer.observe(pose, seed);
        (obs, frame, observer.camera_info())
    }
}

/// Agreement of two maps over the cells of `a` whose centre `inside` accepts: (known IoU,
/// occupancy sign agreement on cells both know, share of the cells with a likely class in `a`
/// whose class is likely within one cell in `b`).
pub fn agreement(a: &O2m, b: &O2m, inside: impl Fn(usize, usize) -> bool) -> (f64, f64, f64) {
    let g = *a.grid();
    let (mut both, mut either, mut same, mut cls, mut cls_near) = (0, 0, 0, 0, 0);
    for r in 0..g.height {
        for c in 0..g.width {
            if !inside(c, r) {
                continue;
            }
            let (ka, kb) = (a.is_known(c, r), b.is_known(c, r));
            either += (ka || kb) as usize;
            if ka && kb {
                both += 1;
                same += (a.is_occupied(c, r) == b.is_occupied(c, r)) as usize;
            }
            if let Some(class) = a.most_likely_class(c, r) {
                cls += 1;
                let near = (r.saturating_sub(1)..=r + 1).any(|rr| {
                    (c.saturating_sub(1)..=c + 1).any(|cc| b.class_probability(class, cc, rr) > 0.5)
                });
                cls_near += near as usize;
            }
        }
    }
    (both as f64 / either as f64, same as f64 / both as f64, cls_near as f64 / cls.max(1) as f64)
}

/// Cells whose state (unknown / free / occupied, likely class) differs.
pub fn differing_states(a: &O2m, b: &O2m) -> usize {
    let g = *a.grid();
    (0..g.len())
        .filter(|&i| {
            let (c, r) = (i % g.width, i / g.width);
            (a.is_known(c, r), a.is_free(c, r), a.is_occupied(c, r), a.most_likely_class(c, r))
                != (b.is_known(c, r), b.is_free(c, r), b.is_occupied(c, r), b.most_likely_class(c, r))
        })
        .count()
}
