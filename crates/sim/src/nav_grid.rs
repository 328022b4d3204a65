//! Navigability: where the agent's cylinder can stand, connected regions, geodesic distances.
//!
//! The floor plane is rasterised on a fine grid (2.5 cm by default). A cell is **blocked** when
//! any geometry between the step height (0.1 m) and the agent's height (0.88 m) overlaps it
//! (conservative triangle-cell overlap by the separating-axis test) or when no walkable floor lies
//! under it (a downward ray from the step height finds no near-horizontal surface). The exact
//! Euclidean distance transform (Felzenszwalb & Huttenlocher 2012) gives each cell's clearance;
//! the agent's centre may be where the clearance is at least its radius. The **navigable** region
//! is the largest 8-connected set of such cells (as Habitat keeps the largest navmesh island).
//! Collision geometry is thus the rasterised obstacles: positions are exact to about half a cell.

use crate::bvh::{Bvh, Ray};
use crate::error::{Result, SimError};
use crate::scene::Scene;
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use tlo2m_core::{GridSpec, Rng, Se2};

/// Navigability settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NavGridConfig {
    /// Cell edge, metres.
    pub cell_m: f64,
    /// Agent cylinder radius, metres (docs/protocol.md, "Agent and actions": 0.18).
    pub agent_radius_m: f64,
    /// Agent height, metres (0.88): geometry above it does not block.
    pub agent_height_m: f64,
    /// Geometry below this height does not block (thresholds, rugs), metres (0.1).
    pub step_height_m: f64,
    /// How far below y = 0 a surface still counts as floor, metres.
    pub floor_tolerance_m: f64,
}

impl Default for NavGridConfig {
    fn default() -> Self {
        Self {
            cell_m: 0.025,
            agent_radius_m: 0.18,
            agent_height_m: 0.88,
            step_height_m: 0.1,
            floor_tolerance_m: 0.05,
        }
    }
}

/// The navigability of one scene.
#[derive(Clone, Debug)]
pub struct NavGrid {
    spec: GridSpec,
    config: NavGridConfig,
    scene_name: String,
    blocked: Vec<bool>,
    clearance_m: Vec<f32>,
    navigable: Vec<bool>,
    navigable_cells: Vec<u32>,
    /// The navigable cells outside the scene's outdoor floors: where episodes start and end.
    episode_cells: Vec<u32>,
    /// Free region of each cell (1-based; 0: the agent's centre cannot be there).
    component: Vec<u32>,
    /// Cells per free region (index = label − 1).
    component_sizes: Vec<usize>,
    /// Label of the navigable region.
    main_component: u32,
}

/// Geodesic distances (metres) from one source over the navigable region; `f32::INFINITY` where
/// unreachable.
#[derive(Clone, Debug)]
pub struct DistanceField {
    spec: GridSpec,
    dist: Vec<f32>,
}

impl DistanceField {
    /// Distance at the cell holding (x, z); `None` outside the grid or unreachable.
    pub fn at(&self, x: f64, z: f64) -> Option<f64> {
        let (c, r) = self.spec.cell_of(x, z)?;
        let d = self.dist[self.spec.index(c, r)];
        d.is_finite().then_some(d as f64)
    }

    /// Distance of a flat cell index.
    pub fn at_index(&self, i: usize) -> f32 {
        self.dist[i]
    }

    /// The grid.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// The path of steepest descent from (x, z) towards the source, as cell centres, at most
    /// `max_len_m` long.
    pub fn descent_path(&self, x: f64, z: f64, max_len_m: f64) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let Some((mut c, mut r)) = self.spec.cell_of(x, z) else {
            return out;
        };
        let mut len = 0.0;
        loop {
            let here = self.dist[self.spec.index(c, r)];
            if !here.is_finite() {
                break;
            }
            let mut best = (here, c, r);
            for (dc, dr) in NEIGHBOURS {
                let (nc, nr) = (c as i64 + dc, r as i64 + dr);
                if nc < 0 || nr < 0 || nc as usize >= self.spec.width || nr as usize >= self.spec.height {
                    continue;
                }
                let d = self.dist[self.spec.index(nc as usize, nr as usize)];
                if d < best.0 {
                    best = (d, nc as usize, nr as usize);
                }
            }
            if best.1 == c && best.2 == r {
                break;
            }
            len += ((best.1 as f64 - c as f64).hypot(best.2 as f64 - r as f64)) * self.spec.cell_m;
            c = best.1;
            r = best.2;
            out.push(self.spec.center(c, r));
            if len >= max_len_m {
                break;
            }
        }
        out
    }
}

const NEIGHBOURS: [(i64, i64); 8] = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)];

impl NavGrid {
    /// The most cells a navigability grid may have (a floor of 200 m × 200 m at the default
    /// 2.5 cm); a larger extent is refused as a scene whose units are not metres.
    pub const MAX_CELLS: f64 = 64e6;

    /// Computes the navigability of `scene` (with its `bvh`). Fails when nothing is navigable,
    /// or when the floor would need more than [`NavGrid::MAX_CELLS`] cells.
    pub fn build(scene: &Scene, bvh: &Bvh, config: NavGridConfig) -> Result<Self> {
        let (lo, hi) = scene.bounds();
        let pad = 2.0 * config.cell_m;
        let invalid = |message: String| SimError::InvalidScene { scene: scene.name.clone(), message };
        // The size in floating point first: a huge or non-finite extent must not reach the
        // integer cell counts, whose casts saturate.
        let cells_along = |extent: f32| ((extent as f64 + 2.0 * pad) / config.cell_m).ceil();
        let cells = cells_along(hi.x - lo.x) * cells_along(hi.z - lo.z);
        if !(cells.is_finite() && cells <= Self::MAX_CELLS) {
            return Err(invalid(format!(
                "floor extent {:.0} m × {:.0} m is too large for a {} m navigability grid (units not metres?)",
                hi.x - lo.x,
                hi.z - lo.z,
                config.cell_m
            )));
        }
        let spec = GridSpec::covering(
            lo.x as f64 - pad,
            lo.z as f64 - pad,
            hi.x as f64 + pad,
            hi.z as f64 + pad,
            config.cell_m,
        );
        let mut blocked = floorless_cells(bvh, &spec, &config);
        rasterise_obstacles(scene, &spec, &config, &mut blocked);
        let clearance_m = clearance(&spec, &blocked);
        let radius = config.agent_radius_m as f32;
        let free: Vec<bool> = clearance_m.iter().map(|&c| c >= radius).collect();
        let (labels, sizes) = components(&spec, &free);
        let Some((main, _)) = sizes.iter().enumerate().max_by_key(|(i, s)| (**s, Reverse(*i))) else {
            return Err(invalid(
                "no navigable floor: no horizontal surface near y = 0 with room for the agent (is the floor at y = 0, Y up, in metres?)"
                    .into(),
            ));
        };
        let navigable: Vec<bool> = labels.iter().map(|&l| l == main as u32 + 1).collect();
        let navigable_cells: Vec<u32> =
            (0..navigable.len()).filter(|&i| navigable[i]).map(|i| i as u32).collect();
        let episode_cells: Vec<u32> = if scene.outdoor.is_empty() {
            navigable_cells.clone()
        } else {
            navigable_cells
                .iter()
                .copied()
                .filter(|&i| {
                    let (c, r) = spec.cell_from_index(i as usize);
                    let (x, z) = spec.center(c, r);
                    !scene.outdoor.iter().any(|poly| point_in_polygon(poly, x as f32, z as f32))
                })
                .collect()
        };
        if episode_cells.is_empty() {
            return Err(invalid(
                "every navigable cell lies on an outdoor floor: nowhere to start an episode".into(),
            ));
        }
        Ok(Self {
            spec,
            config,
            scene_name: scene.name.clone(),
            blocked,
            clearance_m,
            navigable,
            navigable_cells,
            episode_cells,
            component: labels,
            component_sizes: sizes,
            main_component: main as u32 + 1,
        })
    }

    /// The grid placement.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// The settings.
    pub fn config(&self) -> &NavGridConfig {
        &self.config
    }

    /// Area of the navigable region (where the agent's centre can be), m².
    pub fn navigable_area_m2(&self) -> f64 {
        self.navigable_cells.len() as f64 * self.spec.cell_m * self.spec.cell_m
    }

    /// Number of separate regions where the agent could stand (1 for a connected scene; the extra
    /// ones are pockets such as the inside of a closed wardrobe, or rooms without a door).
    pub fn free_component_count(&self) -> usize {
        self.component_sizes.len()
    }

    /// The free region of cell `i` (flat index): `Some(k)` with `k` in
    /// `0..free_component_count()`, in scan order (rows of growing Z, then X); `None` where the
    /// agent's centre cannot be.
    pub fn component_at_index(&self, i: usize) -> Option<usize> {
        self.component.get(i).and_then(|&l| l.checked_sub(1)).map(|l| l as usize)
    }

    /// The navigable region's index among the free regions (see [`NavGrid::component_at_index`]).
    pub fn main_component(&self) -> usize {
        self.main_component as usize - 1
    }

    /// Area of each free region, m², indexed as by [`NavGrid::component_at_index`].
    pub fn component_areas_m2(&self) -> Vec<f64> {
        let a = self.spec.cell_m * self.spec.cell_m;
        self.component_sizes.iter().map(|&n| n as f64 * a).collect()
    }

    /// Whether cell `i` (flat index) is navigable.
    pub fn is_navigable_index(&self, i: usize) -> bool {
        self.navigable[i]
    }

    /// Whether a cell is blocked (obstacle in the agent's height band, or no floor).
    pub fn is_blocked_index(&self, i: usize) -> bool {
        self.blocked[i]
    }

    /// Clearance of cell `i` (flat index), metres.
    pub fn clearance_at_index(&self, i: usize) -> f64 {
        self.clearance_m[i] as f64
    }

    /// Clearance at (x, z): distance to the nearest blocked cell, metres; 0 outside the grid.
    pub fn clearance_at(&self, x: f64, z: f64) -> f64 {
        self.spec.cell_of(x, z).map_or(0.0, |(c, r)| self.clearance_m[self.spec.index(c, r)] as f64)
    }

    /// Whether the agent's cylinder fits at (x, z).
    pub fn is_free(&self, x: f64, z: f64) -> bool {
        self.clearance_at(x, z) >= self.config.agent_radius_m
    }

    /// Whether (x, z) is in the navigable region.
    pub fn is_navigable(&self, x: f64, z: f64) -> bool {
        self.spec.cell_of(x, z).is_some_and(|(c, r)| self.navigable[self.spec.index(c, r)])
    }

    /// Checks that a pose can be stood at, with a reason when it cannot.
    pub fn check_pose(&self, pose: &Se2) -> Result<()> {
        let fail = |reason: &str| {
            Err(SimError::NotNavigable {
                scene: self.scene_name.clone(),
                x_m: pose.x,
                z_m: pose.z,
                reason: reason.into(),
            })
        };
        if !pose.is_finite() {
            return fail("the pose is not finite");
        }
        let Some((c, r)) = self.spec.cell_of(pose.x, pose.z) else {
            return fail("outside the scene");
        };
        let i = self.spec.index(c, r);
        // Thick walls are rasterised by their faces, so their insides are not all blocked cells:
        // a pose very close to blocked cells is inside something too.
        if self.blocked[i] || self.clearance_m[i] < (0.5 * self.config.agent_radius_m) as f32 {
            return fail("inside an obstacle or off the floor");
        }
        if !self.is_free(pose.x, pose.z) {
            return fail("the agent's cylinder would overlap an obstacle");
        }
        if !self.navigable[i] {
            return fail("in a pocket not connected to the main navigable region");
        }
        Ok(())
    }

    /// A uniformly drawn navigable point, then a heading drawn uniformly in [−π, π).
    pub fn random_navigable_pose(&self, rng: &mut Rng) -> Se2 {
        let (x, z) = self.random_navigable_point(rng);
        Se2::new(x, z, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
    }

    /// A uniformly drawn navigable point (a cell centre).
    pub fn random_navigable_point(&self, rng: &mut Rng) -> (f64, f64) {
        let i = self.navigable_cells[rng.below(self.navigable_cells.len())] as usize;
        let (c, r) = self.spec.cell_from_index(i);
        self.spec.center(c, r)
    }

    /// Flat indices of all navigable cells.
    pub fn navigable_cells(&self) -> &[u32] {
        &self.navigable_cells
    }

    /// Flat indices of the navigable cells where episodes may start and end: all of them but
    /// those on the scene's outdoor floors ([`Scene::outdoor`]; the same as
    /// [`NavGrid::navigable_cells`] when it has none).
    pub fn episode_cells(&self) -> &[u32] {
        &self.episode_cells
    }

    /// A uniformly drawn cell centre of [`NavGrid::episode_cells`].
    pub fn random_episode_point(&self, rng: &mut Rng) -> (f64, f64) {
        let i = self.episode_cells[rng.below(self.episode_cells.len())] as usize;
        let (c, r) = self.spec.cell_from_index(i);
        self.spec.center(c, r)
    }

    /// Area of the navigable cells on outdoor floors, m².
    pub fn outdoor_area_m2(&self) -> f64 {
        (self.navigable_cells.len() - self.episode_cells.len()) as f64 * self.spec.cell_m * self.spec.cell_m
    }

    /// Whether the straight segment between two points keeps the agent free of obstacles
    /// (sampled every half cell).
    pub fn segment_is_free(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        self.segment_has_clearance(a, b, self.config.agent_radius_m)
    }

    /// Whether every point of the segment (sampled every half cell) keeps at least `clearance_m`
    /// from obstacles, or, where the start is already closer than that, at least the start's
    /// clearance (never less than the agent's radius).
    pub fn segment_has_clearance(&self, a: (f64, f64), b: (f64, f64), clearance_m: f64) -> bool {
        let need = clearance_m.min(self.clearance_at(a.0, a.1)).max(self.config.agent_radius_m);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let n = (len / (0.5 * self.spec.cell_m)).ceil().max(1.0) as usize;
        (0..=n).all(|k| {
            let t = k as f64 / n as f64;
            self.clearance_at(a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)) >= need
        })
    }

    /// Geodesic distances from (x, z) over the navigable region (8-connected Dijkstra).
    pub fn distances_from(&self, x: f64, z: f64) -> Result<DistanceField> {
        self.weighted_distances_from(x, z, 0.0, 0.0)
    }

    /// Like [`NavGrid::distances_from`], but a step into a cell whose clearance is below
    /// `radius + margin_m` costs up to `1 + penalty` times its length (linearly more the closer
    /// the cell is to an obstacle), so that descending the field keeps off walls and corners.
    /// Every weight is at least 1: the result never underestimates the geodesic distance.
    pub fn weighted_distances_from(
        &self,
        x: f64,
        z: f64,
        margin_m: f64,
        penalty: f64,
    ) -> Result<DistanceField> {
        let fail = || SimError::NotNavigable {
            scene: self.scene_name.clone(),
            x_m: x,
            z_m: z,
            reason: "not in the navigable region".into(),
        };
        let (c, r) = self.spec.cell_of(x, z).ok_or_else(fail)?;
        let source = self.spec.index(c, r);
        if !self.navigable[source] {
            return Err(fail());
        }
        let mut dist = vec![f32::INFINITY; self.spec.len()];
        dist[source] = 0.0;
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((0u32, source as u32)));
        let (w, h) = (self.spec.width as i64, self.spec.height as i64);
        let cell = self.spec.cell_m as f32;
        let diag = cell * std::f32::consts::SQRT_2;
        let radius = self.config.agent_radius_m as f32;
        let (margin, penalty) = (margin_m.max(0.0) as f32, penalty.max(0.0) as f32);
        let weight = |j: usize| {
            if margin > 0.0 && penalty > 0.0 {
                let short = (radius + margin - self.clearance_m[j]).clamp(0.0, margin);
                1.0 + penalty * short / margin
            } else {
                1.0
            }
        };
        while let Some(Reverse((bits, i))) = heap.pop() {
            let d = f32::from_bits(bits);
            let i = i as usize;
            if d > dist[i] {
                continue;
            }
            let (ci, ri) = ((i as i64) % w, (i as i64) / w);
            for (dc, dr) in NEIGHBOURS {
                let (nc, nr) = (ci + dc, ri + dr);
                if nc < 0 || nr < 0 || nc >= w || nr >= h {
                    continue;
                }
                let j = (nr * w + nc) as usize;
                if !self.navigable[j] {
                    continue;
                }
                let nd = d + weight(j) * if dc != 0 && dr != 0 { diag } else { cell };
                if nd < dist[j] {
                    dist[j] = nd;
                    // Non-negative floats order like their bit patterns.
                    heap.push(Reverse((nd.to_bits(), j as u32)));
                }
            }
        }
        Ok(DistanceField { spec: self.spec, dist })
    }
}

/// Cells with no walkable floor under them: a downward ray from the step height finds no
/// near-horizontal surface within `floor_tolerance_m` below y = 0.
fn floorless_cells(bvh: &Bvh, spec: &GridSpec, cfg: &NavGridConfig) -> Vec<bool> {
    use rayon::prelude::*;
    let top = cfg.step_height_m as f32;
    let reach = top + cfg.floor_tolerance_m as f32;
    (0..spec.len())
        .into_par_iter()
        .map(|i| {
            let (c, r) = spec.cell_from_index(i);
            let (x, z) = spec.center(c, r);
            let ray = Ray { origin: Vec3::new(x as f32, top, z as f32), dir: Vec3::NEG_Y };
            bvh.cast(&ray, 0.0, reach).is_none()
        })
        .collect()
}

/// Marks the cells overlapped by geometry between the step height and the agent's height.
fn rasterise_obstacles(scene: &Scene, spec: &GridSpec, cfg: &NavGridConfig, blocked: &mut [bool]) {
    let (lo_y, hi_y) = (cfg.step_height_m as f32, cfg.agent_height_m as f32);
    for t in 0..scene.triangles.len() {
        let tri = scene.triangle(t);
        if tri.iter().all(|p| p.y < lo_y) || tri.iter().all(|p| p.y > hi_y) {
            continue;
        }
        let poly = clip_below(&clip_above(&tri, lo_y), hi_y);
        if poly.is_empty() {
            continue;
        }
        let pts: Vec<Vec2> = poly.iter().map(|p| Vec2::new(p.x, p.z)).collect();
        let (mut mn, mut mx) = (pts[0], pts[0]);
        for p in &pts {
            mn = mn.min(*p);
            mx = mx.max(*p);
        }
        let cell = spec.cell_m as f32;
        let c0 = (((mn.x as f64 - spec.min_x) / spec.cell_m).floor().max(0.0)) as usize;
        let r0 = (((mn.y as f64 - spec.min_z) / spec.cell_m).floor().max(0.0)) as usize;
        let c1 = (((mx.x as f64 - spec.min_x) / spec.cell_m).floor() as usize).min(spec.width - 1);
        let r1 = (((mx.y as f64 - spec.min_z) / spec.cell_m).floor() as usize).min(spec.height - 1);
        let axes = separating_axes(&pts);
        for r in r0..=r1 {
            for c in c0..=c1 {
                let i = spec.index(c, r);
                if blocked[i] {
                    continue;
                }
                let x0 = (spec.min_x + c as f64 * spec.cell_m) as f32;
                let z0 = (spec.min_z + r as f64 * spec.cell_m) as f32;
                if polygon_overlaps_square(&pts, &axes, Vec2::new(x0, z0), cell) {
                    blocked[i] = true;
                }
            }
        }
    }
}

fn clip_above(poly: &[Vec3], y: f32) -> Vec<Vec3> {
    clip(poly, |p| p.y - y)
}

fn clip_below(poly: &[Vec3], y: f32) -> Vec<Vec3> {
    clip(poly, |p| y - p.y)
}

/// Sutherland–Hodgman against one plane: keeps where `side(p) >= 0`.
fn clip(poly: &[Vec3], side: impl Fn(&Vec3) -> f32) -> Vec<Vec3> {
    let mut out = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (sa, sb) = (side(&a), side(&b));
        if sa >= 0.0 {
            out.push(a);
        }
        if (sa >= 0.0) != (sb >= 0.0) {
            let t = sa / (sa - sb);
            out.push(a + (b - a) * t);
        }
    }
    out
}

/// Edge normals of a convex polygon (possibly degenerate: a segment or a point).
fn separating_axes(pts: &[Vec2]) -> Vec<Vec2> {
    let mut axes = Vec::with_capacity(pts.len());
    for i in 0..pts.len() {
        let e = pts[(i + 1) % pts.len()] - pts[i];
        if e.length_squared() > 1e-12 {
            axes.push(Vec2::new(-e.y, e.x));
        }
    }
    axes
}

/// Separating-axis test of a convex polygon against the square `[origin, origin + size]²`
/// (the square's own axes are covered by the caller's bounding-box loop).
fn polygon_overlaps_square(pts: &[Vec2], axes: &[Vec2], origin: Vec2, size: f32) -> bool {
    let corners =
        [origin, origin + Vec2::new(size, 0.0), origin + Vec2::new(0.0, size), origin + Vec2::splat(size)];
    axes.iter().all(|a| {
        let (mut p0, mut p1) = (f32::INFINITY, f32::NEG_INFINITY);
        for p in pts {
            let d = a.dot(*p);
            p0 = p0.min(d);
            p1 = p1.max(d);
        }
        let (mut s0, mut s1) = (f32::INFINITY, f32::NEG_INFINITY);
        for q in &corners {
            let d = a.dot(*q);
            s0 = s0.min(d);
            s1 = s1.max(d);
        }
        p0 <= s1 && s0 <= p1
    })
}

/// Euclidean distance (metres) from each cell centre to the nearest blocked cell centre; the grid
/// edge counts as blocked.
fn clearance(spec: &GridSpec, blocked: &[bool]) -> Vec<f32> {
    let (w, h) = (spec.width, spec.height);
    const INF: f32 = 1e20;
    // Pad by one blocked ring so that the edge of the grid is an obstacle.
    let (pw, ph) = (w + 2, h + 2);
    let mut f = vec![0f32; pw * ph];
    for r in 0..h {
        for c in 0..w {
            if !blocked[r * w + c] {
                f[(r + 1) * pw + c + 1] = INF;
            }
        }
    }
    let mut buf = vec![0f32; pw.max(ph)];
    let mut col = vec![0f32; ph];
    let mut scratch = Edt1d::new(pw.max(ph));
    for r in 0..ph {
        scratch.run(&f[r * pw..(r + 1) * pw], &mut buf[..pw]);
        f[r * pw..(r + 1) * pw].copy_from_slice(&buf[..pw]);
    }
    for c in 0..pw {
        for r in 0..ph {
            col[r] = f[r * pw + c];
        }
        scratch.run(&col, &mut buf[..ph]);
        for r in 0..ph {
            f[r * pw + c] = buf[r];
        }
    }
    let cell = spec.cell_m as f32;
    let mut out = vec![0f32; w * h];
    for r in 0..h {
        for c in 0..w {
            out[r * w + c] = f[(r + 1) * pw + c + 1].sqrt() * cell;
        }
    }
    out
}

/// Scratch of the 1D squared distance transform (lower envelope of parabolas).
struct Edt1d {
    v: Vec<usize>,
    z: Vec<f32>,
}

impl Edt1d {
    fn new(n: usize) -> Self {
        Self { v: vec![0; n], z: vec![0.0; n + 1] }
    }

    fn run(&mut self, f: &[f32], d: &mut [f32]) {
        let n = f.len();
        let (v, z) = (&mut self.v, &mut self.z);
        let mut k = 0usize;
        v[0] = 0;
        z[0] = f32::NEG_INFINITY;
        z[1] = f32::INFINITY;
        for q in 1..n {
            loop {
                let p = v[k];
                let s = ((f[q] + (q * q) as f32) - (f[p] + (p * p) as f32)) / (2.0 * (q as f32 - p as f32));
                if s <= z[k] && k > 0 {
                    k -= 1;
                    continue;
                }
                if s <= z[k] {
                    // k == 0: the new parabola replaces the first.
                    v[0] = q;
                    z[0] = f32::NEG_INFINITY;
                    z[1] = f32::INFINITY;
                } else {
                    k += 1;
                    v[k] = q;
                    z[k] = s;
                    z[k + 1] = f32::INFINITY;
                }
                break;
            }
        }
        k = 0;
        for (q, out) in d.iter_mut().enumerate().take(n) {
            while z[k + 1] < q as f32 {
                k += 1;
            }
            let p = v[k];
            let dq = q as f32 - p as f32;
            *out = dq * dq + f[p];
        }
    }
}

/// 8-connected components of `free`: a label per cell (0 = not free) and each label's size.
fn components(spec: &GridSpec, free: &[bool]) -> (Vec<u32>, Vec<usize>) {
    let (w, h) = (spec.width as i64, spec.height as i64);
    let mut label = vec![0u32; free.len()];
    let mut sizes = Vec::new();
    let mut stack = Vec::new();
    for start in 0..free.len() {
        if !free[start] || label[start] != 0 {
            continue;
        }
        let id = sizes.len() as u32 + 1;
        let mut size = 0;
        label[start] = id;
        stack.push(start);
        while let Some(i) = stack.pop() {
            size += 1;
            let (c, r) = ((i as i64) % w, (i as i64) / w);
            for (dc, dr) in NEIGHBOURS {
                let (nc, nr) = (c + dc, r + dr);
                if nc < 0 || nr < 0 || nc >= w || nr >= h {
                    continue;
                }
                let j = (nr * w + nc) as usize;
                if free[j] && label[j] == 0 {
                    label[j] = id;
                    stack.push(j);
                }
            }
        }
        sizes.push(size);
    }
    (label, sizes)
}

/// Whether (x, z) lies inside `polygon` (even–odd rule; either orientation).
fn point_in_polygon(polygon: &[[f32; 2]], x: f32, z: f32) -> bool {
    let mut inside = false;
    let n = polygon.len();
    for i in 0..n {
        let [xi, zi] = polygon[i];
        let [xj, zj] = polygon[(i + n - 1) % n];
        if (zi > z) != (zj > z) && x < xi + (z - zi) * (xj - xi) / (zj - zi) {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    pub(crate) use crate::scenes::two_rooms;

    #[test]
    fn episodes_neither_start_nor_end_on_outdoor_floors() {
        let mut scene = two_rooms(0.9);
        let bvh = Bvh::build(&scene);
        let indoor = NavGrid::build(&scene, &bvh, NavGridConfig::default()).unwrap();
        assert_eq!(indoor.episode_cells(), indoor.navigable_cells());
        assert_eq!(indoor.outdoor_area_m2(), 0.0);
        // The room at x > 3 becomes a terrace.
        scene.outdoor.push(vec![[3.0, 0.0], [3.0, 3.0], [6.0, 3.0], [6.0, 0.0]]);
        let g = NavGrid::build(&scene, &bvh, NavGridConfig::default()).unwrap();
        assert_eq!(g.navigable_cells(), indoor.navigable_cells(), "still walkable");
        assert!(g.outdoor_area_m2() > 5.0 && g.outdoor_area_m2() < 7.5, "{}", g.outdoor_area_m2());
        for &i in g.episode_cells() {
            let (c, r) = g.spec().cell_from_index(i as usize);
            let (x, z) = g.spec().center(c, r);
            assert!(x < 3.0, "episode cell at ({x:.2}, {z:.2})");
        }
        // Walks that fit one 3 m room.
        let config =
            crate::EpisodeConfig { min_actions: 4, mean_actions: 8, max_actions: 16, ..Default::default() };
        for seed in 0..6 {
            let ep = crate::generate_episode(&g, "terrace", &config, seed).unwrap();
            for p in [(ep.start.x, ep.start.z), (ep.goal[0], ep.goal[1])] {
                assert!(p.0 < 3.0, "{p:?}");
            }
        }
        // The even–odd test on a concave outline (a U open towards +z), either orientation.
        let u =
            [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [2.0, 3.0], [2.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]];
        let mut rev = u;
        rev.reverse();
        for poly in [&u[..], &rev[..]] {
            assert!(point_in_polygon(poly, 0.5, 2.5) && point_in_polygon(poly, 2.5, 2.5));
            assert!(point_in_polygon(poly, 1.5, 0.5) && !point_in_polygon(poly, 1.5, 2.0));
            assert!(!point_in_polygon(poly, -0.5, 1.0) && !point_in_polygon(poly, 3.5, 1.0));
        }
    }

    #[test]
    fn door_connects_rooms_and_wall_separates_them() {
        let scene = two_rooms(0.9);
        let bvh = Bvh::build(&scene);
        let g = NavGrid::build(&scene, &bvh, NavGridConfig::default()).unwrap();
        assert!(g.is_navigable(0.5, 0.5) && g.is_navigable(5.5, 2.5));
        let d = g.distances_from(2.5, 1.5).unwrap();
        let across = d.at(5.5, 1.5).unwrap();
        assert!((across - 3.0).abs() < 0.05, "straight through the door: {across}");
        // Area: two rooms of 2.95 m × 3 m shrunk by the radius (2.59 × 2.64 each), less the
        // table's footprint grown by the radius (1.36 m square), plus the doorway.
        let area = g.navigable_area_m2();
        let expected = 2.0 * 2.59 * 2.64 - 1.36 * 1.36;
        assert!((area - expected).abs() < 0.3, "{area} vs {expected}");
        // Under the table top (0.75 m) it is blocked: it is inside the agent's height band.
        assert!(!g.is_free(1.5, 1.5));
        // A wall in between and no door: two regions, only one navigable.
        let closed = two_rooms(0.0);
        let bvh = Bvh::build(&closed);
        let g = NavGrid::build(&closed, &bvh, NavGridConfig::default()).unwrap();
        assert_eq!(g.free_component_count(), 2);
        assert!(g.is_navigable(0.5, 0.5) != g.is_navigable(5.5, 0.5));
        // A narrow door (0.3 m) does not let the 0.36 m agent through.
        let narrow = two_rooms(0.3);
        let bvh = Bvh::build(&narrow);
        let g = NavGrid::build(&narrow, &bvh, NavGridConfig::default()).unwrap();
        assert_eq!(g.free_component_count(), 2);
    }

    #[test]
    fn clearance_matches_brute_force() {
        let scene = two_rooms(0.9);
        let bvh = Bvh::build(&scene);
        let cfg = NavGridConfig { cell_m: 0.1, ..Default::default() };
        let g = NavGrid::build(&scene, &bvh, cfg).unwrap();
        let spec = *g.spec();
        let blocked: Vec<usize> = (0..spec.len()).filter(|&i| g.blocked[i]).collect();
        let mut rng = Rng::new(4);
        for _ in 0..300 {
            let i = rng.below(spec.len());
            let (c, r) = spec.cell_from_index(i);
            let mut best = f64::INFINITY;
            for &j in &blocked {
                let (cj, rj) = spec.cell_from_index(j);
                best = best.min((c as f64 - cj as f64).hypot(r as f64 - rj as f64));
            }
            // The grid edge counts as blocked.
            let edge = [c as f64 + 1.0, r as f64 + 1.0, (spec.width - c) as f64, (spec.height - r) as f64];
            best = edge.iter().fold(best, |a, &b| a.min(b));
            assert!((g.clearance_m[i] as f64 - best * spec.cell_m).abs() < 1e-4, "cell {c},{r}");
        }
    }

    #[test]
    fn bad_poses_are_refused_with_a_reason() {
        let scene = two_rooms(0.9);
        let bvh = Bvh::build(&scene);
        let g = NavGrid::build(&scene, &bvh, NavGridConfig::default()).unwrap();
        let wall = g.check_pose(&Se2::new(3.0, 0.5, 0.0)).unwrap_err().to_string();
        assert!(wall.contains("obstacle"), "{wall}");
        let near = g.check_pose(&Se2::new(0.1, 1.5, 0.0)).unwrap_err().to_string();
        assert!(near.contains("overlap"), "{near}");
        assert!(g.check_pose(&Se2::new(50.0, 0.0, 0.0)).unwrap_err().to_string().contains("outside"));
        assert!(g.check_pose(&Se2::new(f64::NAN, 0.0, 0.0)).is_err());
        assert!(g.check_pose(&Se2::new(0.5, 0.5, 1.0)).is_ok());
    }
}
