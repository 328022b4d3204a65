//! Bounding-volume hierarchies over a scene's triangles for ray casting.
//!
//! [`BinaryBvh`] (in `binary`) is built by binned SAH (Wald 2007) and has leaves of at most
//! [`MAX_LEAF_TRIANGLES`]. [`Bvh`] collapses it into a 4-wide tree (Wald, Benthin & Boulos 2008,
//! "Getting rid of packets"; Dammertz et al. 2008, "Shallow bounding volume hierarchies"): each
//! node holds the boxes of up to four children as structure-of-arrays `Vec4`s, so that one SSE
//! slab test covers all four, and each leaf's triangles are packed four to a group for a 4-wide
//! Möller–Trumbore test. Written with glam's `Vec4` rather than intrinsics: the workspace forbids
//! `unsafe`, and glam's SSE2 code is what the scalar test compiled to anyway.
//!
//! Both trees are written here rather than taken from parry3d: on panorama rays in `house:test/0`
//! the binary one already cast 3.9 Mray/s against parry3d 0.31's 2.6 Mray/s on one thread
//! (`cargo bench -p tlo2m-sim --features parry-reference`), and they return the triangle index
//! the masks need without a second lookup.
//!
//! **The wide tree returns exactly what the binary one does.** It keeps the binary tree's leaves
//! and leaf order, tests every box with the same floating-point operations in the same order
//! (including which operand wins when a slab product is NaN), and computes every triangle's
//! (t, u, v) with the same operations as the scalar test, lane by lane, so the nearest `t` found
//! is bit-identical. What could differ is which of two triangles at *exactly* the same `t` wins,
//! because the wide tree visits subtrees in a different order; the renderer's tests compare
//! whole panoramas of houses against the binary traversal to check that this does not show.
//! [`Bvh::cast_brute_force`] is the obvious reference that both are tested against.

mod binary;
mod packet;

pub use binary::{BinaryBvh, MAX_LEAF_TRIANGLES};

use crate::scene::Scene;
use glam::{BVec4A, Vec3, Vec3A, Vec4, Vec4Swizzles};

/// A ray: origin and direction (not necessarily unit; hit distances are in units of it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin, world frame.
    pub origin: Vec3,
    /// Direction, world frame.
    pub dir: Vec3,
}

/// The nearest intersection of a ray with the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit (distance when the direction is unit).
    pub t: f32,
    /// Index of the triangle in [`Scene::triangles`].
    pub triangle: u32,
    /// Barycentric coordinate of vertex 1.
    pub u: f32,
    /// Barycentric coordinate of vertex 2.
    pub v: f32,
}

/// Nearest-hit ray casting: what the renderer needs of an acceleration structure.
pub trait CastRay: Sync {
    /// The nearest hit with `t_min < t < t_max`, if any.
    fn cast_ray(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit>;

    /// The nearest hits of rays from `origin` along each of `dirs`, into `hits[k]` for `dirs[k]`
    /// (a panorama's row); by default one [`CastRay::cast_ray`] each.
    fn cast_fan(&self, origin: Vec3, dirs: &[Vec3], t_min: f32, t_max: f32, hits: &mut [Option<Hit>]) {
        for (dir, hit) in dirs.iter().zip(hits) {
            *hit = self.cast_ray(&Ray { origin, dir: *dir }, t_min, t_max);
        }
    }
}

/// Rays per packet of [`Bvh::cast_fan`] (a 2 × 2 tile of the renderer): one SSE register.
pub const FAN_PACKET: usize = 4 * FAN_GROUPS;
/// SSE groups of four rays per packet (packets of 8 and 16 rays measured no faster).
const FAN_GROUPS: usize = 1;

impl CastRay for Bvh {
    #[inline]
    fn cast_ray(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        self.cast(ray, t_min, t_max)
    }

    /// Packets of [`FAN_PACKET`] neighbouring rays through the binary tree (see
    /// [`BinaryBvh::cast_packet`]).
    fn cast_fan(&self, origin: Vec3, dirs: &[Vec3], t_min: f32, t_max: f32, hits: &mut [Option<Hit>]) {
        for (dirs, hits) in dirs.chunks(FAN_PACKET).zip(hits.chunks_mut(FAN_PACKET)) {
            self.binary.cast_packet::<FAN_GROUPS>(origin, dirs, t_min, t_max, hits);
        }
    }
}

impl CastRay for BinaryBvh {
    #[inline]
    fn cast_ray(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        self.cast(ray, t_min, t_max)
    }
}

/// Children per node of the wide tree.
const WIDTH: usize = 4;
/// `packs` value of a child that is an inner node (a leaf's is its number of triangle packs).
const INNER: u32 = u32::MAX;
/// Box of an unused child slot: a point so far away that no ray reaches it within a finite
/// `t_max` (and were one to, the slot is a leaf of no triangles).
const FAR: f32 = 1e30;
/// The binary traversal's boxes carry ∓1e30 in their fourth lane; the horizontal minimum and
/// maximum over it are replayed here with these constants so that NaN slab values resolve the same.
const W_LANE: f32 = 1e30;
/// Deepest stack the wide traversal can need. Every inner slot of a wide node is a grandchild of
/// its binary node (see [`collapse`]), so a path through the wide tree descends two binary levels
/// per node; the binary tree is at most `MAX_DEPTH + 1` deep, and a node pushes at most three
/// slots. [`Bvh::cast`] uses the smallest of these stacks that the tree needs: the array is
/// zeroed on every cast, which for the largest one cost as much as a sixth of the traversal.
const STACKS: [usize; 3] = [32, 64, STACK];
const STACK: usize = (WIDTH - 1) * (binary::MAX_DEPTH / 2 + 2);

/// One node of the wide tree: binary node P's grandchildren (a child of P that is a leaf stands
/// for itself), one lane each, in two groups — the slots under P's left child, then those under
/// its right one. The two children's own boxes are kept too, only to visit the groups in the
/// binary traversal's order (see [`Bvh::cast`]).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct WideNode {
    /// min x, y, z, then max x, y, z of the slots.
    bounds: [Vec4; 6],
    /// Per axis x, y, z: (min, min, max, max) of the two groups' boxes.
    groups: [Vec4; 3],
    /// Per slot: an inner node's index, or a leaf's first triangle pack.
    child: [u32; WIDTH],
    /// Per slot: [`INNER`], or a leaf's number of triangle packs (0 for an unused slot).
    packs: [u32; WIDTH],
    /// Number of slots in the first group (1 or 2).
    split: u32,
}

/// Four triangles of one leaf as (v0, e1, e2), one lane each; unused lanes are degenerate
/// (e1 = e2 = 0, so their determinant is 0 and the test rejects them).
#[derive(Clone, Copy, Debug)]
struct TrianglePack {
    /// v0 x, y, z; e1 x, y, z; e2 x, y, z.
    lanes: [Vec4; 9],
}

/// Ray-casting acceleration structure over one scene: a 4-wide BVH.
#[derive(Clone, Debug)]
pub struct Bvh {
    /// The root's box, tested first as the binary traversal does.
    root: [Vec4; 2],
    nodes: Vec<WideNode>,
    /// Most stack entries any traversal of this tree can hold at once.
    stack_needed: usize,
    packs: Vec<TrianglePack>,
    /// Scene triangle index of each pack lane; `u32::MAX` for unused lanes.
    original: Vec<[u32; WIDTH]>,
    triangles: usize,
    /// The binary tree it was collapsed from, which fans of rays walk in packets.
    binary: BinaryBvh,
}

/// The ray, splatted to all lanes.
struct RayLanes {
    origin: [Vec4; 3],
    dir: [Vec4; 3],
}

impl Bvh {
    /// Builds the hierarchy over all of `scene`'s triangles.
    pub fn build(scene: &Scene) -> Self {
        Self::from_binary(&BinaryBvh::build(scene))
    }

    /// Collapses a binary hierarchy into the wide one, keeping its leaves and their order.
    pub fn from_binary(binary: &BinaryBvh) -> Self {
        let mut packer = Packer { binary, packs: Vec::new(), original: Vec::new() };
        let mut nodes = Vec::with_capacity(binary.node_count() / 2 + 1);
        let mut root = [Vec4::splat(FAR); 2];
        let mut stack_needed = 0;
        if binary.node_count() > 0 {
            root = binary.bounds[0];
            let [first, count] = binary.links[0];
            if count > 0 {
                // A single leaf: a root whose one slot is that leaf.
                let leaf = packer.leaf(first, count);
                let mut node = WideNode::EMPTY;
                node.set_group(0, &binary.bounds[0]);
                node.set(0, &binary.bounds[0], leaf);
                node.split = 1;
                nodes.push(node);
            } else {
                stack_needed = collapse(binary, 0, &mut packer, &mut nodes).1;
            }
        }
        Self {
            root,
            nodes,
            stack_needed,
            packs: packer.packs,
            original: packer.original,
            triangles: binary.triangle_count(),
            binary: binary.clone(),
        }
    }

    /// Number of nodes (each with up to four children).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles
    }

    /// The nearest hit with `t_min < t < t_max`, if any.
    ///
    /// It visits the leaves in the binary traversal's order — at every binary node the child
    /// whose box the ray enters first (the left one on a tie), skipping boxes that the ray misses
    /// or enters beyond the nearest hit so far — so that even between triangles at exactly the
    /// same distance it picks the one the binary traversal does. For that it also tests the
    /// groups' boxes: the binary traversal skips a whole group when the ray misses its box, and
    /// orders the groups by their boxes, not by their slots'.
    #[inline]
    pub fn cast(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        if self.stack_needed <= STACKS[0] {
            self.traverse::<{ STACKS[0] }>(ray, t_min, t_max)
        } else if self.stack_needed <= STACKS[1] {
            self.traverse::<{ STACKS[1] }>(ray, t_min, t_max)
        } else {
            self.traverse::<{ STACKS[2] }>(ray, t_min, t_max)
        }
    }

    /// [`Bvh::cast`] with a stack of `N` entries, at least the tree's `stack_needed`.
    #[inline(always)]
    fn traverse<const N: usize>(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        binary::slab(
            &self.root,
            Vec4::from((ray.origin, 0.0)),
            Vec4::from((ray.dir.recip(), 1.0)),
            t_min,
            t_max,
        )?;
        let inv = ray.dir.recip();
        let o = [Vec4::splat(ray.origin.x), Vec4::splat(ray.origin.y), Vec4::splat(ray.origin.z)];
        let inv = [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)];
        let lanes = RayLanes { origin: o, dir: [ray.dir.x, ray.dir.y, ray.dir.z].map(Vec4::splat) };
        let t_min4 = Vec4::splat(t_min);
        let mut best_t = t_max;
        let mut best: Option<(usize, f32, f32)> = None;
        // (node × WIDTH + slot, entry distance) of the subtrees still to visit, nearest on top.
        let mut stack = [(0u32, 0f32); N];
        let mut sp = 0usize;
        let mut node = 0usize;
        'descend: loop {
            let n = &self.nodes[node];
            let b = &n.bounds;
            let (lo_x, hi_x) = ((b[0] - o[0]) * inv[0], (b[3] - o[0]) * inv[0]);
            let (lo_y, hi_y) = ((b[1] - o[1]) * inv[1], (b[4] - o[1]) * inv[1]);
            let (lo_z, hi_z) = ((b[2] - o[2]) * inv[2], (b[5] - o[2]) * inv[2]);
            // The binary slab test, lane by lane: `_mm_min_ps`/`_mm_max_ps` (glam's min and max)
            // return their second operand on NaN, and glam's horizontal maximum pairs the lanes
            // as max(max(x, z), max(y, w)).
            let enter =
                lo_x.min(hi_x).max(lo_z.min(hi_z)).max(lo_y.min(hi_y).max(Vec4::splat(-W_LANE))).max(t_min4);
            let exit = lo_x
                .max(hi_x)
                .min(lo_z.max(hi_z))
                .min(lo_y.max(hi_y).min(Vec4::splat(W_LANE)))
                .min(Vec4::splat(best_t));
            let slots = enter.cmple(exit).bitmask();
            if slots != 0 {
                let g = &n.groups;
                let (gx, gy, gz) = ((g[0] - o[0]) * inv[0], (g[1] - o[1]) * inv[1], (g[2] - o[2]) * inv[2]);
                // Lanes (lo, lo, hi, hi) of the two groups: min and max against the swapped halves.
                let (sx, sy, sz) = (gx.zwxy(), gy.zwxy(), gz.zwxy());
                let group_enter =
                    gx.min(sx).max(gz.min(sz)).max(gy.min(sy).max(Vec4::splat(-W_LANE))).max(t_min4);
                let group_exit = gx
                    .max(sx)
                    .min(gz.max(sz))
                    .min(gy.max(sy).min(Vec4::splat(W_LANE)))
                    .min(Vec4::splat(best_t));
                let groups = group_enter.cmple(group_exit).bitmask();
                let first_group = (1u32 << n.split) - 1;
                let in_group = [
                    if groups & 1 != 0 { slots & first_group } else { 0 },
                    if groups & 2 != 0 { slots & !first_group } else { 0 },
                ];
                let entry = enter.to_array();
                let group_entry = group_enter.to_array();
                // Near group first (the first on a tie), and within each group the nearer slot.
                let near_group =
                    usize::from(in_group[0] == 0 || (in_group[1] != 0 && group_entry[0] > group_entry[1]));
                let mut order = [0usize; WIDTH];
                let mut k = 0;
                for mask in [in_group[near_group], in_group[1 - near_group]] {
                    if mask == 0 {
                        continue;
                    }
                    let a = mask.trailing_zeros() as usize;
                    let b = (u32::BITS - 1 - mask.leading_zeros()) as usize;
                    if a == b || entry[a] <= entry[b] {
                        order[k] = a;
                        order[k + 1] = b;
                    } else {
                        order[k] = b;
                        order[k + 1] = a;
                    }
                    k += if a == b { 1 } else { 2 };
                }
                // A slot can pass where its group's box does not (rays along a box face, where a
                // slab product is 0 × ∞): the binary traversal never gets there, so neither do we.
                if k > 0 {
                    for &lane in order[1..k].iter().rev() {
                        stack[sp] = ((node * WIDTH + lane) as u32, entry[lane]);
                        sp += 1;
                    }
                    let near = order[0];
                    if n.packs[near] == INNER {
                        node = n.child[near] as usize;
                        continue 'descend;
                    }
                    self.intersect_leaf(n.child[near], n.packs[near], &lanes, t_min, &mut best_t, &mut best);
                }
            }
            // Pop, skipping subtrees that a closer hit has made irrelevant: the binary traversal
            // re-tests the box, which passes exactly when its entry is at most the new best.
            while sp > 0 {
                sp -= 1;
                let (slot, entry) = stack[sp];
                if entry > best_t {
                    continue;
                }
                let (slot, lane) = (slot as usize / WIDTH, slot as usize % WIDTH);
                let (child, packs) = (self.nodes[slot].child[lane], self.nodes[slot].packs[lane]);
                if packs == INNER {
                    node = child as usize;
                    continue 'descend;
                }
                self.intersect_leaf(child, packs, &lanes, t_min, &mut best_t, &mut best);
            }
            return best.map(|(i, u, v)| Hit {
                t: best_t,
                triangle: self.original[i / WIDTH][i % WIDTH],
                u,
                v,
            });
        }
    }

    /// Tests the triangles of one leaf, in leaf order, keeping the first of equally near hits.
    #[inline(always)]
    fn intersect_leaf(
        &self,
        first: u32,
        packs: u32,
        ray: &RayLanes,
        t_min: f32,
        best_t: &mut f32,
        best: &mut Option<(usize, f32, f32)>,
    ) {
        let first = first as usize;
        for (i, pack) in self.packs[first..first + packs as usize].iter().enumerate() {
            let Some(PackHits { t, u, v, mask }) = moller_trumbore_4(ray, pack, t_min, *best_t) else {
                continue;
            };
            for lane in 0..WIDTH {
                if mask & (1 << lane) != 0 && t[lane] < *best_t {
                    *best_t = t[lane];
                    *best = Some(((first + i) * WIDTH + lane, u[lane], v[lane]));
                }
            }
        }
    }

    /// The nearest hit by testing every triangle: the reference for [`Bvh::cast`].
    pub fn cast_brute_force(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let (o, d) = (Vec3A::from(ray.origin), Vec3A::from(ray.dir));
        for (pack, original) in self.packs.iter().zip(&self.original) {
            let l = pack.lanes.map(|x| x.to_array());
            for lane in 0..WIDTH {
                if original[lane] == u32::MAX {
                    continue;
                }
                let at = |k: usize| Vec3A::new(l[k][lane], l[k + 1][lane], l[k + 2][lane]);
                if let Some((t, u, v)) = moller_trumbore(o, d, at(0), at(3), at(6))
                    && t > t_min
                    && t < best.map_or(t_max, |h| h.t)
                {
                    best = Some(Hit { t, triangle: original[lane], u, v });
                }
            }
        }
        best
    }
}

impl WideNode {
    const EMPTY: WideNode = WideNode {
        bounds: [Vec4::splat(FAR); 6],
        groups: [Vec4::splat(FAR); 3],
        child: [0; WIDTH],
        packs: [0; WIDTH],
        split: 0,
    };

    /// Puts the box `b` of group `group` (0 or 1).
    fn set_group(&mut self, group: usize, b: &[Vec4; 2]) {
        for (axis, (lo, hi)) in b[0].to_array().into_iter().zip(b[1].to_array()).take(3).enumerate() {
            self.groups[axis][group] = lo;
            self.groups[axis][2 + group] = hi;
        }
    }

    /// Puts a child with box `b` (the binary node's, w lanes unused) into slot `lane`.
    fn set(&mut self, lane: usize, b: &[Vec4; 2], (child, packs): (u32, u32)) {
        for (axis, (lo, hi)) in b[0].to_array().into_iter().zip(b[1].to_array()).take(3).enumerate() {
            self.bounds[axis][lane] = lo;
            self.bounds[3 + axis][lane] = hi;
        }
        self.child[lane] = child;
        self.packs[lane] = packs;
    }
}

/// Lays the binary tree's leaves out as triangle packs, in leaf order.
struct Packer<'a> {
    binary: &'a BinaryBvh,
    packs: Vec<TrianglePack>,
    original: Vec<[u32; WIDTH]>,
}

impl Packer<'_> {
    /// Packs the leaf of `count` triangles from `first`; (first pack, number of packs).
    fn leaf(&mut self, first: u32, count: u32) -> (u32, u32) {
        let start = self.packs.len() as u32;
        let b = self.binary;
        let (first, count) = (first as usize, count as usize);
        for group in (first..first + count).collect::<Vec<_>>().chunks(WIDTH) {
            let mut lanes = [[0f32; WIDTH]; 9];
            let mut original = [u32::MAX; WIDTH];
            for (lane, &i) in group.iter().enumerate() {
                for (k, v) in b.tris[i].into_iter().enumerate() {
                    lanes[3 * k][lane] = v.x;
                    lanes[3 * k + 1][lane] = v.y;
                    lanes[3 * k + 2][lane] = v.z;
                }
                original[lane] = b.original[i];
            }
            self.packs.push(TrianglePack { lanes: lanes.map(Vec4::from_array) });
            self.original.push(original);
        }
        (start, self.packs.len() as u32 - start)
    }
}

/// Turns inner binary node `index` into a wide node (appended depth-first), returning its index.
///
/// Its slots are the node's grandchildren, in the binary tree's left-to-right order; a child that
/// is a leaf fills one slot itself. (Opening further levels into free slots, as Wald et al.'s
/// collapse does, would save nodes but needs more of the inner boxes to replay the binary order.)
///
/// Also returns the most stack entries a traversal of the subtree can hold: each node pushes all
/// but one of its slots.
fn collapse(
    binary: &BinaryBvh,
    index: usize,
    packer: &mut Packer,
    nodes: &mut Vec<WideNode>,
) -> (u32, usize) {
    let is_inner = |i: usize| binary.links[i][1] == 0;
    let children = |i: usize| [i + 1, binary.links[i][0] as usize];
    let at = nodes.len();
    nodes.push(WideNode::EMPTY);
    let mut node = WideNode::EMPTY;
    let mut lane = 0;
    let mut below = 0;
    for (group, c) in children(index).into_iter().enumerate() {
        node.set_group(group, &binary.bounds[c]);
        let slots = if is_inner(c) { children(c).to_vec() } else { vec![c] };
        for s in slots {
            let [first, count] = binary.links[s];
            let target = if count > 0 {
                packer.leaf(first, count)
            } else {
                let (child, needed) = collapse(binary, s, packer, nodes);
                below = below.max(needed);
                (child, INNER)
            };
            node.set(lane, &binary.bounds[s], target);
            lane += 1;
        }
        if group == 0 {
            node.split = lane as u32;
        }
    }
    nodes[at] = node;
    (at as u32, lane - 1 + below)
}

/// The hits of one triangle pack: (t, u, v) per lane, and which lanes hit.
struct PackHits {
    t: [f32; WIDTH],
    u: [f32; WIDTH],
    v: [f32; WIDTH],
    mask: u32,
}

/// [`moller_trumbore`] on four triangles at once, with the same operations in the same order
/// lane by lane (so each lane's (t, u, v) is bit-identical to the scalar test's), keeping hits
/// with `t_min < t < t_max`; `None` when no lane hits.
#[inline(always)]
fn moller_trumbore_4(ray: &RayLanes, pack: &TrianglePack, t_min: f32, t_max: f32) -> Option<PackHits> {
    let (t, u, v, ok) = moller_trumbore_lanes(ray.origin, ray.dir, pack.lanes);
    let mask = (ok & t.cmpgt(Vec4::splat(t_min)) & t.cmplt(Vec4::splat(t_max))).bitmask();
    (mask != 0).then(|| PackHits { t: t.to_array(), u: u.to_array(), v: v.to_array(), mask })
}

/// [`moller_trumbore`] lane by lane — four triangles against one ray, or one triangle against
/// four rays, splatting what is shared — with the same operations in the same order, so each
/// lane's (t, u, v) is bit-identical to the scalar test's: (t, u, v, the lanes that hit at some t).
/// `origin` and `dir` are x, y, z; `tri` is v0, e1, e2, each x, y, z.
#[inline(always)]
fn moller_trumbore_lanes(origin: [Vec4; 3], dir: [Vec4; 3], tri: [Vec4; 9]) -> (Vec4, Vec4, Vec4, BVec4A) {
    let [ox, oy, oz] = origin;
    let [dx, dy, dz] = dir;
    let [v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z] = tri;
    // glam's SSE cross is (a.y b.z − a.z b.y, …) and its dot ((x x' + y y') + z z').
    let (px, py, pz) = (dy * e2z - dz * e2y, dz * e2x - dx * e2z, dx * e2y - dy * e2x);
    let det = (e1x * px + e1y * py) + e1z * pz;
    let ok = !det.abs().cmplt(Vec4::splat(1e-12));
    let inv_det = Vec4::ONE / det;
    let (sx, sy, sz) = (ox - v0x, oy - v0y, oz - v0z);
    let u = ((sx * px + sy * py) + sz * pz) * inv_det;
    let ok = ok & u.cmpge(Vec4::ZERO) & u.cmple(Vec4::ONE);
    let (qx, qy, qz) = (sy * e1z - sz * e1y, sz * e1x - sx * e1z, sx * e1y - sy * e1x);
    let v = ((dx * qx + dy * qy) + dz * qz) * inv_det;
    let ok = ok & !v.cmplt(Vec4::ZERO) & !(u + v).cmpgt(Vec4::ONE);
    let t = ((e2x * qx + e2y * qy) + e2z * qz) * inv_det;
    (t, u, v, ok)
}

/// Möller–Trumbore ray/triangle test, both faces; (t, u, v).
#[inline(always)]
fn moller_trumbore(origin: Vec3A, dir: Vec3A, v0: Vec3A, e1: Vec3A, e2: Vec3A) -> Option<(f32, f32, f32)> {
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv_det = 1.0 / det;
    let s = origin - v0;
    let u = s.dot(p) * inv_det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv_det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some((e2.dot(q) * inv_det, u, v))
}

#[cfg(test)]
mod tests;
