//! The world changed between the walk out and the return: furniture shifted and turned, taken
//! away, or new boxes put down (the faults `moved`, `removed` and `added` of the benchmark). The
//! edits are real geometry: the edited scene gets its own BVH and navigability grid, so the
//! robot bumps into a chair where the chair now stands and sees it there; the agent's memory is
//! not told.
//!
//! What may move: a piece of furniture of a class people move (chair, couch, potted plant,
//! dining table, tv, laptop, vase, clock) or an unlabelled box (clutter of at most
//! [`MAX_BOX_FOOTPRINT_M2`] and [`MAX_BOX_HEIGHT_M`]: not a wardrobe or a shelf), standing on the
//! floor; what rests on it (a vase on a table) moves or goes with it. A moved object is shifted
//! 0.3–1.0 m in a random direction and turned by a random angle, onto floor that was free (no wall,
//! no other object in the agent's height band), clear of where the walk started and where the robot
//! stands. An added box (0.3–0.6 m wide and deep, 0.4–1.0 m tall, unlabelled) is put on free
//! floor at least [`ADDED_OFF_PATH_M`] from every pose of the walk. Whatever changed, the start
//! must stay reachable from where the robot stands: a draw that cuts the way home is drawn again.

use crate::error::{Result, SimError};
use crate::nav_grid::NavGrid;
use crate::scene::{Material, ObjectId, ObjectKind, Scene, SceneObject, box_corners};
use crate::world::World;
use glam::{Affine3A, Vec3};
use serde::{Deserialize, Serialize};
use tlo2m_core::{ObjectClass, Rng, Se2};

/// Largest floor footprint of clutter that counts as a movable box, m².
pub const MAX_BOX_FOOTPRINT_M2: f64 = 0.8;
/// Tallest clutter that counts as a movable box, metres.
pub const MAX_BOX_HEIGHT_M: f64 = 1.3;
/// Least distance from an added box to every pose of the walk, metres.
pub const ADDED_OFF_PATH_M: f64 = 0.5;
/// How far a moved object is shifted, metres (uniform in the range).
pub const SHIFT_M: (f64, f64) = (0.3, 1.0);
/// An object stands on the floor when its lowest point is at most this high, metres.
const ON_FLOOR_M: f32 = 0.05;
/// An object rests on another when its base is within this of the other's top, metres.
const RESTS_ON_M: f32 = 0.1;
/// Draws of a whole set of changes before giving up (each one that cuts the way home is redrawn).
const ATTEMPTS: u64 = 12;
/// Placements tried for one object or box.
const PLACEMENTS: usize = 32;
/// Stream tag of the changes' random draws.
const CHANGE_STREAM: u64 = 0x4348_4e47;

/// The classes of furniture people move about.
pub const MOVABLE_CLASSES: [ObjectClass; 8] = [
    ObjectClass::Chair,
    ObjectClass::Couch,
    ObjectClass::PottedPlant,
    ObjectClass::DiningTable,
    ObjectClass::Tv,
    ObjectClass::Laptop,
    ObjectClass::Vase,
    ObjectClass::Clock,
];

/// How many objects change between the walk and the return.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SceneChanges {
    /// Movable objects shifted and turned.
    #[serde(default)]
    pub moved: usize,
    /// Movable objects taken away.
    #[serde(default)]
    pub removed: usize,
    /// New unlabelled boxes put down off the walked path.
    #[serde(default)]
    pub added: usize,
}

impl SceneChanges {
    /// Nothing changes.
    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }
}

/// What happened to one object.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChangeKind {
    /// Shifted and turned.
    Moved,
    /// Taken away.
    Removed,
    /// Put down (a new object).
    Added,
}

/// One change made to a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Change {
    /// What happened.
    pub kind: ChangeKind,
    /// The object (an id of the changed scene; an added box's is new).
    pub object: ObjectId,
    /// Its name.
    pub name: String,
    /// Its class, if it has one.
    pub class: Option<ObjectClass>,
    /// Objects resting on it that moved or went with it.
    pub carried: Vec<ObjectId>,
    /// Centre of its floor footprint before (x, z), metres (where it is put, for an added box).
    pub from: [f64; 2],
    /// … after.
    pub to: [f64; 2],
    /// The turn about its vertical axis, radians (positive turns left).
    pub turn_rad: f64,
}

impl Change {
    fn of(
        kind: ChangeKind,
        scene: &Scene,
        object: usize,
        carried: &[usize],
        from: [f64; 2],
        to: [f64; 2],
        turn_rad: f64,
    ) -> Self {
        let o = &scene.objects[object];
        Self {
            kind,
            object: object as ObjectId,
            name: o.name.clone(),
            class: o.class,
            carried: carried.iter().map(|&c| c as ObjectId).collect(),
            from,
            to,
            turn_rad,
        }
    }
}

/// An object's triangles and extent.
#[derive(Clone, Debug)]
struct Extent {
    triangles: Vec<usize>,
    min: Vec3,
    max: Vec3,
}

impl Extent {
    fn centre_xz(&self) -> [f64; 2] {
        [0.5 * f64::from(self.min.x + self.max.x), 0.5 * f64::from(self.min.z + self.max.z)]
    }

    fn footprint_m2(&self) -> f64 {
        f64::from(self.max.x - self.min.x) * f64::from(self.max.z - self.min.z)
    }
}

fn extents(scene: &Scene) -> Vec<Option<Extent>> {
    let mut out: Vec<Option<Extent>> = vec![None; scene.objects.len()];
    for (t, &o) in scene.triangle_object.iter().enumerate() {
        let [a, b, c] = scene.triangle(t);
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        match &mut out[o as usize] {
            Some(e) => {
                e.triangles.push(t);
                e.min = e.min.min(lo);
                e.max = e.max.max(hi);
            }
            slot => *slot = Some(Extent { triangles: vec![t], min: lo, max: hi }),
        }
    }
    out
}

/// Whether `object` is one the changes may move or take away (the module docs).
fn movable(object: &SceneObject, extent: &Extent) -> bool {
    let kind_ok = match object.kind {
        ObjectKind::Structure => false,
        ObjectKind::Furniture => object.class.is_some_and(|c| MOVABLE_CLASSES.contains(&c)),
        ObjectKind::Clutter => {
            extent.footprint_m2() <= MAX_BOX_FOOTPRINT_M2
                && f64::from(extent.max.y - extent.min.y) <= MAX_BOX_HEIGHT_M
        }
    };
    kind_ok && extent.min.y <= ON_FLOOR_M
}

/// The objects resting on `base` (their base near its top, their footprint's centre over it).
fn resting_on(scene: &Scene, extents: &[Option<Extent>], base: usize) -> Vec<usize> {
    let Some(b) = &extents[base] else { return Vec::new() };
    (0..extents.len())
        .filter(|&o| o != base && scene.objects[o].kind != ObjectKind::Structure)
        .filter(|&o| {
            extents[o].as_ref().is_some_and(|e| {
                let [cx, cz] = e.centre_xz();
                e.min.y > ON_FLOOR_M
                    && (e.min.y - b.max.y).abs() <= RESTS_ON_M
                    && (f64::from(b.min.x)..=f64::from(b.max.x)).contains(&cx)
                    && (f64::from(b.min.z)..=f64::from(b.max.z)).contains(&cz)
            })
        })
        .collect()
}

/// The floor footprint `[min, max]` (x, z) of points, as a box.
fn footprint(points: impl Iterator<Item = Vec3>) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        lo = [lo[0].min(f64::from(p.x)), lo[1].min(f64::from(p.z))];
        hi = [hi[0].max(f64::from(p.x)), hi[1].max(f64::from(p.z))];
    }
    (lo, hi)
}

/// A floor footprint `(min, max)`, (x, z), metres.
type Footprint = ([f64; 2], [f64; 2]);

/// Whether the box `[lo, hi]` (x, z) lies on floor that was free in `nav` (no blocked cell
/// under it but those of `own`, the box it moves from), overlaps none of `placed` (where other
/// changes put things), and keeps `keep_m` from every point of `away`.
fn fits(
    nav: &NavGrid,
    (lo, hi): Footprint,
    own: Option<Footprint>,
    placed: &[Footprint],
    away: &[Se2],
    keep_m: f64,
) -> bool {
    if placed.iter().any(|(a, b)| lo[0] < b[0] && a[0] < hi[0] && lo[1] < b[1] && a[1] < hi[1]) {
        return false;
    }
    let spec = nav.spec();
    let (Some((c0, r0)), Some((c1, r1))) = (spec.cell_of(lo[0], lo[1]), spec.cell_of(hi[0], hi[1])) else {
        return false;
    };
    let inside_own =
        |x: f64, z: f64| own.is_some_and(|(a, b)| (a[0]..=b[0]).contains(&x) && (a[1]..=b[1]).contains(&z));
    for r in r0..=r1 {
        for c in c0..=c1 {
            let (x, z) = spec.center(c, r);
            if nav.is_blocked_index(spec.index(c, r)) && !inside_own(x, z) {
                return false;
            }
        }
    }
    away.iter().all(|p| {
        let dx = (lo[0] - p.x).max(p.x - hi[0]).max(0.0);
        let dz = (lo[1] - p.z).max(p.z - hi[1]).max(0.0);
        dx.hypot(dz) >= keep_m
    })
}

/// `world`'s scene changed as `changes` asks, seeded by `seed`, with the start of the walk
/// (`start`), where the robot stands (`robot`) and the walk's poses (`walk`, which added boxes
/// keep off); returns the changed world and what changed. Fewer changes than asked are made
/// when the scene has fewer movable objects, or no room for them; an error when every draw
/// cut the way from the robot to the start.
pub fn change_world(
    world: &World,
    changes: &SceneChanges,
    walk: &[Se2],
    start: Se2,
    robot: Se2,
    seed: u64,
) -> Result<(World, Vec<Change>)> {
    let scene = &world.scene;
    let extents = extents(scene);
    let nav = &world.nav;
    let keep_m = nav.config().agent_radius_m + 0.05;
    let ends = [start, robot];
    for attempt in 0..ATTEMPTS {
        let mut rng = Rng::derived(seed ^ CHANGE_STREAM, attempt);
        let (edited, made) = draw(scene, &extents, nav, changes, walk, &ends, keep_m, &mut rng);
        let changed = World::from_scene(edited, *nav.config())?;
        let reachable = changed.nav.check_pose(&start).is_ok()
            && changed.nav.check_pose(&robot).is_ok()
            && changed
                .nav
                .distances_from(start.x, start.z)
                .ok()
                .and_then(|f| f.at(robot.x, robot.z))
                .is_some();
        if reachable {
            return Ok((changed, made));
        }
    }
    Err(SimError::InvalidScene {
        scene: scene.name.clone(),
        message: format!(
            "no draw of {} moved, {} removed and {} added objects in {ATTEMPTS} tries kept the start reachable",
            changes.moved, changes.removed, changes.added
        ),
    })
}

/// One draw of the changes: the edited scene and what changed.
#[allow(clippy::too_many_arguments)]
fn draw(
    scene: &Scene,
    extents: &[Option<Extent>],
    nav: &NavGrid,
    changes: &SceneChanges,
    walk: &[Se2],
    ends: &[Se2],
    keep_m: f64,
    rng: &mut Rng,
) -> (Scene, Vec<Change>) {
    let mut candidates: Vec<usize> = (0..scene.objects.len())
        .filter(|&o| extents[o].as_ref().is_some_and(|e| movable(&scene.objects[o], e)))
        .collect();
    rng.shuffle(&mut candidates);
    let mut edited = scene.clone();
    let mut made = Vec::new();
    let mut taken = vec![false; scene.objects.len()];
    let mut removed_triangles = vec![false; scene.triangles.len()];
    let mut queue = candidates.into_iter();
    // Taken away first, then moved: each object changes at most once, with what rests on it.
    while made.len() < changes.removed {
        let Some(o) = queue.next() else { break };
        let carried: Vec<usize> = resting_on(scene, extents, o).into_iter().filter(|&c| !taken[c]).collect();
        for &k in std::iter::once(&o).chain(&carried) {
            taken[k] = true;
            for &t in extents[k].as_ref().map_or(&[][..], |e| &e.triangles) {
                removed_triangles[t] = true;
            }
        }
        let e = extents[o].as_ref().map_or([0.0; 2], Extent::centre_xz);
        made.push(Change::of(ChangeKind::Removed, scene, o, &carried, e, e, 0.0));
    }
    let mut moved = 0;
    let mut footprints: Vec<Footprint> = Vec::new();
    for o in queue {
        if moved >= changes.moved {
            break;
        }
        if taken[o] {
            continue;
        }
        let carried: Vec<usize> = resting_on(scene, extents, o).into_iter().filter(|&c| !taken[c]).collect();
        let Some(e) = extents[o].as_ref() else { continue };
        let own: Footprint =
            ([f64::from(e.min.x), f64::from(e.min.z)], [f64::from(e.max.x), f64::from(e.max.z)]);
        let centre = e.centre_xz();
        let points = |k: usize| {
            extents[k].as_ref().map_or(Vec::new(), |e| {
                e.triangles.iter().flat_map(|&t| scene.triangle(t)).collect::<Vec<Vec3>>()
            })
        };
        let all: Vec<Vec3> = std::iter::once(o).chain(carried.iter().copied()).flat_map(points).collect();
        let placed = (0..PLACEMENTS).find_map(|_| {
            let d = rng.uniform(SHIFT_M.0, SHIFT_M.1);
            let dir = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            let turn = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            let to = [centre[0] + d * dir.cos(), centre[1] + d * dir.sin()];
            let xf = Affine3A::from_translation(Vec3::new(to[0] as f32, 0.0, to[1] as f32))
                * Affine3A::from_rotation_y(turn as f32)
                * Affine3A::from_translation(Vec3::new(-centre[0] as f32, 0.0, -centre[1] as f32));
            let fp = footprint(all.iter().map(|p| xf.transform_point3(*p)));
            fits(nav, fp, Some(own), &footprints, ends, keep_m).then_some((to, turn, xf, fp))
        });
        let Some((to, turn, xf, fp)) = placed else { continue };
        footprints.push(fp);
        for &k in std::iter::once(&o).chain(&carried) {
            taken[k] = true;
            for &t in extents[k].as_ref().map_or(&[][..], |e| &e.triangles) {
                // New vertices for the moved triangles: an imported mesh may share its vertices.
                let base = edited.positions.len() as u32;
                edited.positions.extend(scene.triangle(t).map(|p| xf.transform_point3(p)));
                edited.triangles[t] = [base, base + 1, base + 2];
            }
        }
        made.push(Change::of(ChangeKind::Moved, scene, o, &carried, centre, to, turn));
        moved += 1;
    }
    if removed_triangles.iter().any(|&r| r) {
        let keep: Vec<usize> = (0..edited.triangles.len()).filter(|&t| !removed_triangles[t]).collect();
        edited.triangles = keep.iter().map(|&t| edited.triangles[t]).collect();
        edited.triangle_object = keep.iter().map(|&t| edited.triangle_object[t]).collect();
        edited.triangle_material = keep.iter().map(|&t| edited.triangle_material[t]).collect();
    }
    add_boxes(&mut edited, nav, changes.added, walk, &mut footprints, rng, &mut made);
    (edited, made)
}

/// Puts down `n` unlabelled boxes on free floor off the walked path.
fn add_boxes(
    scene: &mut Scene,
    nav: &NavGrid,
    n: usize,
    walk: &[Se2],
    footprints: &mut Vec<Footprint>,
    rng: &mut Rng,
    made: &mut Vec<Change>,
) {
    if n == 0 {
        return;
    }
    let material = scene.materials.len() as u32;
    scene.materials.push(Material::solid_srgb([150, 120, 90]));
    for k in 0..n {
        let placed = (0..PLACEMENTS).find_map(|_| {
            let (x, z) = nav.random_navigable_point(rng);
            let (w, d) = (rng.uniform(0.3, 0.6), rng.uniform(0.3, 0.6));
            let h = rng.uniform(0.4, 1.0);
            let turn = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            let xf = Affine3A::from_translation(Vec3::new(x as f32, 0.0, z as f32))
                * Affine3A::from_rotation_y(turn as f32);
            let (min, max) = (
                Vec3::new(-0.5 * w as f32, 0.0, -0.5 * d as f32),
                Vec3::new(0.5 * w as f32, h as f32, 0.5 * d as f32),
            );
            let fp = footprint(box_corners(min, max).into_iter().map(|p| xf.transform_point3(p)));
            fits(nav, fp, None, footprints, walk, ADDED_OFF_PATH_M).then_some((
                [x, z],
                turn,
                xf,
                min,
                max,
                fp,
            ))
        });
        let Some((at, turn, xf, min, max, fp)) = placed else { continue };
        footprints.push(fp);
        let object = scene.objects.len() as ObjectId;
        scene.objects.push(SceneObject {
            name: format!("added_box_{k}"),
            class: None,
            kind: ObjectKind::Clutter,
        });
        push_box(scene, object, material, &xf, min, max);
        made.push(Change::of(ChangeKind::Added, scene, object as usize, &[], at, at, turn));
    }
}

/// Appends the six faces of the box `[min, max]` (local frame) placed by `xf`.
fn push_box(scene: &mut Scene, object: ObjectId, material: u32, xf: &Affine3A, min: Vec3, max: Vec3) {
    let mut builder = crate::scene::SceneBuilder::new("box");
    let o = builder.object("box", None, ObjectKind::Clutter);
    let m = builder.material(Material::solid_srgb([0, 0, 0]));
    builder.add_box(o, m, xf, min, max);
    let Ok(b) = builder.build() else { return };
    let base = scene.positions.len() as u32;
    scene.positions.extend(b.positions);
    for t in b.triangles {
        scene.triangles.push(t.map(|i| i + base));
        scene.triangle_object.push(object);
        scene.triangle_material.push(material);
    }
}
