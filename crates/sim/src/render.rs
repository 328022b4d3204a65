//! The panoramic RGB-D-semantic renderer: one BVH ray per pixel, flat shading with a fixed sky
//! light and a headlight, procedural textures, range depth, class and instance ids.

use crate::bvh::{Bvh, CastRay, FAN_PACKET, Hit, Ray};
use crate::error::{Result, SimError};
use crate::scene::{Scene, Texture, linear_to_srgb};
use glam::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use tlo2m_core::{Equirect, Pinhole, Rng, Se2};

/// Camera height above the floor, metres (docs/protocol.md, "Sensor": 0.88 m).
pub const CAMERA_HEIGHT_M: f32 = 0.88;

/// Renderer settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RenderConfig {
    /// The panorama: 64 × 256, ±45° by default.
    pub camera: Equirect,
    /// Camera height above the floor, metres.
    pub camera_height_m: f32,
    /// Nearest valid depth, metres; closer returns read 0.
    pub min_depth_m: f32,
    /// Farthest valid depth, metres; farther returns read 0 (RGB and masks still show the surface).
    pub max_depth_m: f32,
    /// Farthest surface the rays look for at all (RGB, masks), metres.
    pub far_m: f32,
    /// Standard deviation of multiplicative Gaussian depth noise (0 = exact), e.g. 0.01 for 1 %.
    pub depth_noise_rel: f32,
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            camera: Equirect::default(),
            camera_height_m: CAMERA_HEIGHT_M,
            min_depth_m: 0.1,
            max_depth_m: 10.0,
            far_m: 100.0,
            depth_noise_rel: 0.0,
        }
    }
}

impl RenderConfig {
    /// The camera these settings make, as the agent is told of it (depth in millimetres on
    /// disk).
    pub fn camera_info(&self) -> tlo2m_sequence::CameraInfo {
        tlo2m_sequence::CameraInfo {
            equirect: self.camera,
            height_m: self.camera_height_m,
            depth_units_per_m: 1000.0,
            min_depth_m: self.min_depth_m,
            max_depth_m: self.max_depth_m,
        }
    }

    /// Checks that a renderer can be made with these settings: a panorama of at least 8 × 2 and
    /// at most 16 Mpixel whose elevations lie strictly between −90° and 90°, depth limits with
    /// 0 < min < max ≤ far, and a depth noise in [0, 0.5).
    pub fn validate(&self) -> Result<()> {
        let fail = |name, value: String, message| Err(SimError::Setting { name, value, message });
        let c = &self.camera;
        if c.width < 8 || c.height < 2 || c.width.saturating_mul(c.height) > 16_000_000 {
            return fail(
                "panorama size",
                format!("{} × {}", c.width, c.height),
                "expected 8 × 2 to 16 Mpixel",
            );
        }
        let half = std::f32::consts::FRAC_PI_2;
        if !(c.elev_top_rad < half && c.elev_bottom_rad > -half && c.elev_top_rad > c.elev_bottom_rad) {
            let fov =
                format!("{:.1}° to {:.1}°", c.elev_bottom_rad.to_degrees(), c.elev_top_rad.to_degrees());
            return fail("panorama elevations", fov, "expected a range strictly between −90° and 90°");
        }
        let (near, max, far) = (self.min_depth_m, self.max_depth_m, self.far_m);
        if !(near > 0.0 && near < max && max <= far && far.is_finite()) {
            return fail("depth limits", format!("{near} / {max} / {far} m"), "expected 0 < min < max ≤ far");
        }
        if !(self.depth_noise_rel.is_finite() && (0.0..0.5).contains(&self.depth_noise_rel)) {
            return fail("depth noise", self.depth_noise_rel.to_string(), "expected a value in [0, 0.5)");
        }
        Ok(())
    }
}

/// One rendered panorama with its ground truth. Row-major, `height × width`.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// sRGB, 3 bytes per pixel.
    pub rgb: Vec<u8>,
    /// Range along the ray, metres; 0 = no valid return.
    pub depth_m: Vec<f32>,
    /// Ground-truth class id per pixel (0 none, 1..14).
    pub class_id: Vec<u8>,
    /// Ground-truth instance per pixel: object id + 1, 0 where nothing was hit.
    pub instance: Vec<u32>,
}

/// Colour of rays that hit nothing (an imported scene may be open).
const BACKGROUND_LINEAR: [f32; 3] = [0.55, 0.62, 0.72];
/// Direction towards the fixed sky light (world frame, normalised at use).
const LIGHT_DIR: Vec3 = Vec3::new(0.35, 0.85, 0.4);
/// Shading weights: ambient, sky light, headlight.
const AMBIENT: f32 = 0.32;
const SKY: f32 = 0.38;
const HEADLIGHT: f32 = 0.38;

/// Renders panoramas of one scene, casting through a [`Bvh`] (or, to compare traversals, any
/// other [`CastRay`], e.g. the [`BinaryBvh`](crate::BinaryBvh) it replaced).
pub struct Renderer<'a, B: CastRay = Bvh> {
    scene: &'a Scene,
    bvh: &'a B,
    config: RenderConfig,
    /// Per-pixel camera-frame rays, computed once.
    rays: Vec<Vec3>,
    /// Unit direction towards the sky light.
    light_dir: Vec3,
    /// Unit geometric normal of each triangle (borrowed from the [`crate::World`] where there
    /// is one: a scene's normals cost as much as a sixth of a panorama to make).
    normals: Cow<'a, [Vec3]>,
    /// Linear-to-sRGB table: `powf` per channel would cost as much as the ray cast.
    srgb: &'static SrgbTable,
}

/// The pixels a render casts: their body-frame rays, row-major, and the camera's height.
struct View<'r> {
    rays: &'r [Vec3],
    width: usize,
    height: usize,
    height_m: f32,
}

/// A pinhole camera on the agent: its intrinsics, its height above the floor, and how it is
/// turned from the body's forward axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PinholeMount {
    /// Intrinsics and image size.
    pub camera: Pinhole,
    /// Optical centre above the floor, metres.
    pub height_m: f32,
    /// Turned this far to the left of ahead, radians (0: the front camera, π: the back one).
    pub yaw_rad: f32,
    /// Tilted this far above the horizon, radians (negative looks down).
    pub pitch_rad: f32,
}

/// The body-frame rays of a pinhole camera turned `yaw_rad` left of ahead and tilted `pitch_rad`
/// up (yaw 0, pitch 0: looking along −Z), row-major.
pub fn pinhole_rays(camera: &Pinhole, yaw_rad: f32, pitch_rad: f32) -> Vec<Vec3> {
    let (sp, cp) = pitch_rad.sin_cos();
    let (sy, cy) = yaw_rad.sin_cos();
    (0..camera.height)
        .flat_map(|j| (0..camera.width).map(move |i| (i, j)))
        .map(|(i, j)| {
            let d = camera.ray_at_pixel(i, j);
            // Tilt about +X (positive looks up: −Z turns towards +Y), then turn about +Y
            // (positive turns left: −Z turns towards −X).
            let t = Vec3::new(d.x, d.y * cp - d.z * sp, d.y * sp + d.z * cp);
            Vec3::new(t.x * cy + t.z * sy, t.y, -t.x * sy + t.z * cy)
        })
        .collect()
}

/// The unit geometric normal of each of `scene`'s triangles, which the shading reads.
pub fn face_normals(scene: &Scene) -> Vec<Vec3> {
    (0..scene.triangles.len())
        .map(|t| {
            let [a, b, c] = scene.triangle(t);
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect()
}

/// Entries of the linear-to-sRGB table; fine enough that every output byte is exact to ±1.
const SRGB_TABLE_SIZE: usize = 8192;

struct SrgbTable(Vec<u8>);

/// The table, made once a process: its 8192 `powf`s cost as much as a quarter of a panorama,
/// which a renderer made for one view (the Python bindings' `Scene.observe`, each step of
/// their environment) would pay every time.
static SRGB: std::sync::LazyLock<SrgbTable> = std::sync::LazyLock::new(SrgbTable::new);

impl SrgbTable {
    fn new() -> Self {
        Self(
            (0..SRGB_TABLE_SIZE)
                .map(|i| linear_to_srgb([i as f32 / (SRGB_TABLE_SIZE - 1) as f32; 3])[0])
                .collect(),
        )
    }

    #[inline]
    fn encode(&self, linear: f32) -> u8 {
        let i = (linear.clamp(0.0, 1.0) * (SRGB_TABLE_SIZE - 1) as f32 + 0.5) as usize;
        self.0[i.min(SRGB_TABLE_SIZE - 1)]
    }
}

impl<'a, B: CastRay> Renderer<'a, B> {
    /// A renderer of `scene` through its `bvh` (built from the same scene).
    pub fn new(scene: &'a Scene, bvh: &'a B, config: RenderConfig) -> Self {
        Self::with_face_normals(scene, bvh, config, Cow::Owned(face_normals(scene)))
    }

    /// [`Renderer::new`] with the scene's [`face_normals`] made already (they are made again
    /// if they are not one per triangle).
    pub fn with_face_normals(
        scene: &'a Scene,
        bvh: &'a B,
        config: RenderConfig,
        normals: Cow<'a, [Vec3]>,
    ) -> Self {
        let normals =
            if normals.len() == scene.triangles.len() { normals } else { Cow::Owned(face_normals(scene)) };
        let rays = config.camera.rays();
        Self { scene, bvh, config, rays, light_dir: LIGHT_DIR.normalize(), normals, srgb: &SRGB }
    }

    /// The settings.
    pub fn config(&self) -> &RenderConfig {
        &self.config
    }

    /// Renders the panorama seen from floor pose `world_from_body`, rows in parallel on the
    /// current rayon pool. Depth noise, when configured, is drawn from `seed` (per row streams, so
    /// the image does not depend on the number of threads).
    pub fn render(&self, world_from_body: &Se2, seed: u64) -> Frame {
        self.render_impl(world_from_body, seed, true)
    }

    /// Renders on the calling thread only (for timing and for callers that parallelise outside).
    pub fn render_serial(&self, world_from_body: &Se2, seed: u64) -> Frame {
        self.render_impl(world_from_body, seed, false)
    }

    /// The view of a pinhole camera mounted on the agent at floor pose `world_from_body`: the same casts and shading as a panorama's pixels, through the camera's own rays
    /// (its resolution and field of view, not a cut-out of the panorama). `depth_m` holds the
    /// range along each pixel's ray, as for a panorama.
    pub fn render_pinhole(&self, world_from_body: &Se2, seed: u64, mount: &PinholeMount) -> Frame {
        let rays = pinhole_rays(&mount.camera, mount.yaw_rad, mount.pitch_rad);
        let view = View {
            rays: &rays,
            width: mount.camera.width,
            height: mount.camera.height,
            height_m: mount.height_m,
        };
        self.render_rays(world_from_body, seed, true, &view)
    }

    fn render_impl(&self, pose: &Se2, seed: u64, parallel: bool) -> Frame {
        let c = &self.config;
        let view = View {
            rays: &self.rays,
            width: c.camera.width,
            height: c.camera.height,
            height_m: c.camera_height_m,
        };
        self.render_rays(pose, seed, parallel, &view)
    }

    /// Renders the pixels of `view`.
    fn render_rays(&self, pose: &Se2, seed: u64, parallel: bool, view: &View) -> Frame {
        let (w, h) = (view.width, view.height);
        let pairs = h.div_ceil(2);
        let rows: Vec<Vec<Pixel>> = if parallel {
            (0..pairs).into_par_iter().flat_map_iter(|p| self.render_rows(pose, view, 2 * p, seed)).collect()
        } else {
            (0..pairs).flat_map(|p| self.render_rows(pose, view, 2 * p, seed)).collect()
        };
        let mut frame = Frame {
            width: w,
            height: h,
            rgb: Vec::with_capacity(3 * w * h),
            depth_m: Vec::with_capacity(w * h),
            class_id: Vec::with_capacity(w * h),
            instance: Vec::with_capacity(w * h),
        };
        for px in rows.iter().flatten() {
            frame.rgb.extend_from_slice(&px.rgb);
            frame.depth_m.push(px.depth_m);
            frame.class_id.push(px.class_id);
            frame.instance.push(px.instance);
        }
        frame
    }

    /// Rows `v` and `v + 1` (if there is one) of the image, cast together in tiles of two
    /// rows by [`FAN_PACKET`]` / 2` columns (neighbouring rays in both directions make the
    /// coherent packets [`CastRay::cast_fan`] is fastest with); each row's depth noise comes
    /// from its own stream of `seed`.
    fn render_rows(&self, pose: &Se2, view: &View, v: usize, seed: u64) -> Vec<Vec<Pixel>> {
        let (rays, w, h) = (view.rays, view.width, view.height);
        let rows = (h - v).min(2);
        let origin = Vec3::new(pose.x as f32, view.height_m, pose.z as f32);
        let (s, c) = (pose.yaw as f32).sin_cos();
        // Yaw about +Y: x' = x cos + z sin, z' = −x sin + z cos.
        let turn = |d: &Vec3| Vec3::new(d.x * c + d.z * s, d.y, -d.x * s + d.z * c);
        // Tile order: for each run of `tile` columns, row v's rays, then row v + 1's.
        let tile = (FAN_PACKET / 2).max(1);
        let mut order = Vec::with_capacity(rows * w);
        for u0 in (0..w).step_by(tile) {
            for r in 0..rows {
                order.extend((u0..(u0 + tile).min(w)).map(|u| (r, u)));
            }
        }
        let dirs: Vec<Vec3> = order.iter().map(|&(r, u)| turn(&rays[(v + r) * w + u])).collect();
        let mut hits = vec![None; dirs.len()];
        self.bvh.cast_fan(origin, &dirs, 1e-4, self.config.far_m, &mut hits);
        let mut by_pixel = vec![(Vec3::ZERO, None); rows * w];
        for (&(r, u), (dir, hit)) in order.iter().zip(dirs.into_iter().zip(hits)) {
            by_pixel[r * w + u] = (dir, hit);
        }
        (0..rows)
            .map(|r| {
                let mut rng = Rng::derived(seed, (v + r) as u64);
                by_pixel[r * w..(r + 1) * w]
                    .iter()
                    .map(|&(dir, hit)| self.shade(&Ray { origin, dir }, hit, &mut rng))
                    .collect()
            })
            .collect()
    }

    fn shade(&self, ray: &Ray, hit: Option<Hit>, rng: &mut Rng) -> Pixel {
        let cfg = &self.config;
        let Some(hit) = hit else {
            return Pixel { rgb: linear_to_srgb(BACKGROUND_LINEAR), depth_m: 0.0, class_id: 0, instance: 0 };
        };
        let t = hit.triangle as usize;
        let scene = self.scene;
        let mut n = self.normals[t];
        if n.dot(ray.dir) > 0.0 {
            n = -n;
        }
        let p = ray.origin + ray.dir * hit.t;
        let material = &scene.materials[scene.triangle_material[t] as usize];
        let albedo = texture_color(material.color, &material.texture, p, n);
        let light = AMBIENT + SKY * n.dot(self.light_dir).max(0.0) + HEADLIGHT * (-n.dot(ray.dir)).max(0.0);
        // Written out: `albedo.map(..)` compiled to a loop of several times the instructions.
        let rgb = [
            self.srgb.encode(albedo[0] * light),
            self.srgb.encode(albedo[1] * light),
            self.srgb.encode(albedo[2] * light),
        ];
        let mut depth = hit.t;
        if cfg.depth_noise_rel > 0.0 {
            depth *= 1.0 + cfg.depth_noise_rel * rng.standard_normal() as f32;
        }
        let depth_m = if depth >= cfg.min_depth_m && depth <= cfg.max_depth_m { depth } else { 0.0 };
        let object = scene.triangle_object[t];
        let class_id = scene.objects[object as usize].class.map_or(0, |c| c.id());
        Pixel { rgb, depth_m, class_id, instance: object + 1 }
    }
}

struct Pixel {
    rgb: [u8; 3],
    depth_m: f32,
    class_id: u8,
    instance: u32,
}

/// `x − ⌊x⌋` in [0, 1): `rem_euclid(1.0)` calls `fmodf`, several times slower.
#[inline]
fn fract(x: f32) -> f32 {
    x - x.floor()
}

/// Integer lattice hash to [0, 1).
fn hash2(i: i32, j: i32) -> f32 {
    let mut h = (i as u32).wrapping_mul(0x8DA6_B343) ^ (j as u32).wrapping_mul(0xD816_3841);
    h ^= h >> 13;
    h = h.wrapping_mul(0x85EB_CA6B);
    h ^= h >> 16;
    (h & 0x00FF_FFFF) as f32 / 16_777_216.0
}

/// Smooth 2D value noise in [0, 1).
fn value_noise(x: f32, y: f32) -> f32 {
    let (xi, yi) = (x.floor(), y.floor());
    let (fx, fy) = (x - xi, y - yi);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let (i, j) = (xi as i32, yi as i32);
    let a = hash2(i, j) + sx * (hash2(i + 1, j) - hash2(i, j));
    let b = hash2(i, j + 1) + sx * (hash2(i + 1, j + 1) - hash2(i, j + 1));
    a + sy * (b - a)
}

/// The albedo of a textured surface at world point `p` with normal `n`: the texture is laid on the
/// plane the surface faces most.
pub fn texture_color(base: [f32; 3], texture: &Texture, p: Vec3, n: Vec3) -> [f32; 3] {
    let an = n.abs();
    let (s, t) = if an.y >= an.x && an.y >= an.z {
        (p.x, p.z)
    } else if an.x >= an.z {
        (p.z, p.y)
    } else {
        (p.x, p.y)
    };
    let scale = |f: f32| base.map(|c| c * f);
    match *texture {
        Texture::Solid => base,
        Texture::Checker { size_m, other } => {
            let k = (s / size_m).floor() as i64 + (t / size_m).floor() as i64;
            if k.rem_euclid(2) == 0 { base } else { other }
        }
        Texture::Stripes { period_m, fraction, other } => {
            if fract(s / period_m) < fraction {
                other
            } else {
                base
            }
        }
        Texture::Planks { width_m, length_m, variation } => {
            let row = (t / width_m).floor();
            let offset = hash2(row as i32, 17) * length_m;
            let along = (s + offset) / length_m;
            let plank = along.floor();
            let in_row = fract(t / width_m);
            let in_plank = fract(along);
            let joint = in_row < 0.04 || in_plank < 0.01;
            let grain = 0.93 + 0.07 * value_noise(s * 3.0, t * 40.0);
            let shade = 1.0 + variation * (2.0 * hash2(row as i32, plank as i32) - 1.0);
            scale(if joint { 0.55 } else { shade * grain })
        }
        Texture::Tiles { size_m, grout_m, grout } => {
            let (fs, ft) = (fract(s / size_m) * size_m, fract(t / size_m) * size_m);
            if fs < grout_m || ft < grout_m { grout } else { base }
        }
        Texture::Noise { scale_m, amplitude } => {
            let v = 0.65 * value_noise(s / scale_m, t / scale_m)
                + 0.35 * value_noise(s / scale_m * 4.1, t / scale_m * 4.1);
            scale(1.0 + amplitude * (2.0 * v - 1.0))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, ObjectKind, SceneBuilder};
    use glam::Affine3A;
    use tlo2m_core::ObjectClass;

    #[test]
    fn settings_out_of_range_are_refused_by_name() {
        assert!(RenderConfig::default().validate().is_ok());
        let mut c = RenderConfig::default();
        c.camera.width = 4;
        assert!(c.validate().unwrap_err().to_string().contains("panorama size = 4 × 64"));
        let c = RenderConfig { depth_noise_rel: f32::NAN, ..Default::default() };
        assert!(c.validate().unwrap_err().to_string().contains("depth noise"));
        let c = RenderConfig { min_depth_m: 11.0, ..Default::default() };
        assert!(c.validate().unwrap_err().to_string().contains("depth limits"));
    }

    /// A 4 m × 4 m room with a chair-sized box 1.5 m ahead of the origin.
    fn room_with_box() -> Scene {
        let mut b = SceneBuilder::new("box room");
        let wall = b.material(Material::solid_srgb([200, 200, 200]));
        let red = b.material(Material::solid_srgb([220, 20, 20]));
        let s = b.object("room", None, ObjectKind::Structure);
        b.add_box(s, wall, &Affine3A::IDENTITY, Vec3::new(-2.0, -0.1, -2.0), Vec3::new(2.0, 0.0, 2.0));
        b.add_box(s, wall, &Affine3A::IDENTITY, Vec3::new(-2.0, 2.5, -2.0), Vec3::new(2.0, 2.6, 2.0));
        for (lo, hi) in [
            (Vec3::new(-2.1, 0.0, -2.1), Vec3::new(-2.0, 2.5, 2.1)),
            (Vec3::new(2.0, 0.0, -2.1), Vec3::new(2.1, 2.5, 2.1)),
            (Vec3::new(-2.1, 0.0, -2.1), Vec3::new(2.1, 2.5, -2.0)),
            (Vec3::new(-2.1, 0.0, 2.0), Vec3::new(2.1, 2.5, 2.1)),
        ] {
            b.add_box(s, wall, &Affine3A::IDENTITY, lo, hi);
        }
        let c = b.object("chair_0", Some(ObjectClass::Chair), ObjectKind::Furniture);
        b.add_box(c, red, &Affine3A::IDENTITY, Vec3::new(-0.3, 0.0, -1.8), Vec3::new(0.3, 1.0, -1.5));
        b.build().unwrap()
    }

    #[test]
    fn depth_is_range_and_masks_follow_objects() {
        let scene = room_with_box();
        let bvh = Bvh::build(&scene);
        let r = Renderer::new(&scene, &bvh, RenderConfig::default());
        let f = r.render(&Se2::IDENTITY, 0);
        let w = f.width;
        // The middle rows of column 0 look straight ahead at the box's face 1.5 m away.
        let v = f.height / 2;
        let mid = v * w;
        assert_eq!(f.class_id[mid], ObjectClass::Chair.id());
        let elev = r.config().camera.elevation_of(v as f32);
        assert!((f.depth_m[mid] - 1.5 / elev.cos()).abs() < 1e-3, "{}", f.depth_m[mid]);
        // Column W/2 looks backwards at the wall 2 m behind.
        let back = mid + w / 2;
        assert_eq!(f.class_id[back], 0);
        assert!((f.depth_m[back] - 2.0 / elev.cos()).abs() < 1e-3);
        // Turning left by 90° brings the box to the right: column 3W/4.
        let turned = r.render(&Se2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2), 0);
        assert_eq!(turned.class_id[mid + 3 * w / 4], ObjectClass::Chair.id());
        assert_eq!(turned.instance[mid + 3 * w / 4], f.instance[mid]);
        // Red where the box is.
        assert!(f.rgb[3 * mid] > 100 && f.rgb[3 * mid + 1] < 40);
    }

    #[test]
    fn same_seed_same_image_and_serial_equals_parallel() {
        let scene = room_with_box();
        let bvh = Bvh::build(&scene);
        let cfg = RenderConfig { depth_noise_rel: 0.02, ..Default::default() };
        let r = Renderer::new(&scene, &bvh, cfg);
        let pose = Se2::new(0.3, 0.2, 0.4);
        let a = r.render(&pose, 5);
        assert_eq!(a, r.render(&pose, 5));
        assert_eq!(a, r.render_serial(&pose, 5));
        assert_ne!(a.depth_m, r.render(&pose, 6).depth_m);
    }

    #[test]
    fn srgb_table_matches_the_exact_encoding() {
        let t = SrgbTable::new();
        for i in 0..=10_000 {
            let x = i as f32 / 10_000.0;
            let exact = linear_to_srgb([x; 3])[0] as i32;
            assert!((t.encode(x) as i32 - exact).abs() <= 1, "{x}");
        }
        assert_eq!(t.encode(-1.0), 0);
        assert_eq!(t.encode(7.0), 255);
    }

    #[test]
    fn out_of_range_depth_reads_zero() {
        let scene = room_with_box();
        let bvh = Bvh::build(&scene);
        let cfg = RenderConfig { max_depth_m: 1.0, ..Default::default() };
        let f = Renderer::new(&scene, &bvh, cfg).render(&Se2::IDENTITY, 0);
        assert!(f.depth_m.iter().all(|&d| d == 0.0 || (0.1..=1.0).contains(&d)));
        assert!(f.depth_m.contains(&0.0));
        // The surface is still seen in the masks.
        assert!(f.instance.iter().all(|&i| i > 0));
    }
}
