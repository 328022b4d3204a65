//! Plan views: the floor seen from above, objects coloured by class.

use crate::bvh::Ray;
use crate::nav_grid::NavGrid;
use crate::render::texture_color;
use crate::scene::{ObjectKind, linear_to_srgb};
use crate::world::World;
use glam::Vec3;
use rayon::prelude::*;
use tlo2m_core::{GridSpec, Se2};

/// Height the plan view looks down from, metres: below any ceiling, above the furniture.
const VIEW_HEIGHT_M: f32 = 2.2;

/// An RGB plan view.
pub struct TopDown {
    /// Grid of the image (one pixel per cell; row grows with Z, column with X).
    pub spec: GridSpec,
    /// sRGB bytes, row-major.
    pub rgb: Vec<u8>,
}

impl TopDown {
    /// The plan view of a world at `m_per_px` metres per pixel: walls black, clutter grey,
    /// objects of the 14 classes in their class colours, floor in its own colour, faded where the
    /// agent cannot stand.
    pub fn render(world: &World, m_per_px: f64) -> Self {
        let (lo, hi) = world.scene.bounds();
        let spec = GridSpec::covering(lo.x as f64, lo.z as f64, hi.x as f64, hi.z as f64, m_per_px);
        let scene = &world.scene;
        let rgb: Vec<u8> = (0..spec.len())
            .into_par_iter()
            .flat_map_iter(|i| {
                let (c, r) = spec.cell_from_index(i);
                let (x, z) = spec.center(c, r);
                let ray = Ray { origin: Vec3::new(x as f32, VIEW_HEIGHT_M, z as f32), dir: Vec3::NEG_Y };
                match world.bvh.cast(&ray, 0.0, VIEW_HEIGHT_M + 0.2) {
                    None => [255, 255, 255],
                    Some(hit) => {
                        let t = hit.triangle as usize;
                        let obj = &scene.objects[scene.triangle_object[t] as usize];
                        // A downward ray that starts inside a wall leaves it through its bottom face.
                        let [a, b, c] = scene.triangle(t);
                        let inside = (b - a).cross(c - a).y < 0.0;
                        if let Some(class) = obj.class {
                            class.color()
                        } else if obj.kind == ObjectKind::Structure
                            && (hit.t < VIEW_HEIGHT_M - 0.15 || inside)
                        {
                            [30, 30, 34]
                        } else if obj.kind != ObjectKind::Structure && hit.t < VIEW_HEIGHT_M - 0.1 {
                            [150, 150, 150]
                        } else {
                            let m = &scene.materials[scene.triangle_material[t] as usize];
                            let p = ray.origin + ray.dir * hit.t;
                            let albedo = texture_color(m.color, &m.texture, p, Vec3::Y);
                            let fade = if world.nav.is_navigable(x, z) { 0.0 } else { 0.55 };
                            let c = linear_to_srgb(albedo);
                            c.map(|v| (v as f32 * (1.0 - fade) + 235.0 * fade) as u8)
                        }
                    }
                }
            })
            .collect();
        Self { spec, rgb }
    }

    /// Tints the plan with the navigability grid: cells blocked by an obstacle in the agent's
    /// height band or without floor dark red, the navigable region green, every other free region
    /// (where the agent's centre fits but which the navigable region does not reach) in a colour
    /// of its own; cells too close to an obstacle for the agent's centre keep the plan's colour.
    pub fn draw_nav(&mut self, nav: &NavGrid) {
        const OTHERS: [[u8; 3]; 6] =
            [[240, 140, 0], [200, 0, 200], [0, 170, 230], [230, 210, 0], [120, 60, 220], [0, 120, 120]];
        let main = nav.main_component();
        let nspec = *nav.spec();
        for i in 0..self.spec.len() {
            let (c, r) = self.spec.cell_from_index(i);
            let (x, z) = self.spec.center(c, r);
            let Some((nc, nr)) = nspec.cell_of(x, z) else { continue };
            let j = nspec.index(nc, nr);
            let (tint, alpha) = if nav.is_blocked_index(j) {
                ([150, 20, 20], 0.6)
            } else {
                match nav.component_at_index(j) {
                    None => continue,
                    Some(k) if k == main => ([40, 190, 70], 0.45),
                    Some(k) => {
                        let o = if k < main { k } else { k - 1 };
                        (OTHERS[o % OTHERS.len()], 0.75)
                    }
                }
            };
            let px = &mut self.rgb[3 * i..3 * i + 3];
            for (p, t) in px.iter_mut().zip(tint) {
                *p = (*p as f32 * (1.0 - alpha) + t as f32 * alpha) as u8;
            }
        }
    }

    /// Draws a polyline of poses (e.g. an episode) with a dot at each end.
    pub fn draw_path(&mut self, poses: &[Se2], color: [u8; 3]) {
        for w in poses.windows(2) {
            let n = ((w[0].distance_to(&w[1]) / self.spec.cell_m).ceil() as usize).max(1);
            for k in 0..=n {
                let t = k as f64 / n as f64;
                self.dot(w[0].x + t * (w[1].x - w[0].x), w[0].z + t * (w[1].z - w[0].z), 1, color);
            }
        }
        if let (Some(a), Some(b)) = (poses.first(), poses.last()) {
            self.dot(a.x, a.z, 4, [0, 160, 0]);
            self.dot(b.x, b.z, 4, [200, 0, 0]);
        }
    }

    /// A filled square of half-size `r` pixels at (x, z).
    pub fn dot(&mut self, x: f64, z: f64, r: i64, color: [u8; 3]) {
        let Some((c, row)) = self.spec.cell_of(x, z) else {
            return;
        };
        for dr in -r..=r {
            for dc in -r..=r {
                let (cc, rr) = (c as i64 + dc, row as i64 + dr);
                if cc >= 0 && rr >= 0 && (cc as usize) < self.spec.width && (rr as usize) < self.spec.height {
                    let i = 3 * self.spec.index(cc as usize, rr as usize);
                    self.rgb[i..i + 3].copy_from_slice(&color);
                }
            }
        }
    }
}
