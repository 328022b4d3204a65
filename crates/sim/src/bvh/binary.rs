//! The binary BVH: binned-SAH build (Wald 2007), flattened depth-first so that a node's left child
//! follows it, leaves of at most [`MAX_LEAF_TRIANGLES`], triangles stored in leaf order as
//! (v0, e1, e2) for the Möller–Trumbore test, SSE box tests (glam `Vec4`), and an ordered,
//! stack-based traversal.
//!
//! [`Bvh`](super::Bvh) collapses this tree into a 4-wide one and casts through that; the binary
//! traversal stays as [`BinaryBvh::cast`], the reference that the wide one must agree with hit for
//! hit (tests) and that the benchmarks measure it against.

use super::{Hit, Ray, moller_trumbore};
use crate::scene::Scene;
use glam::{Vec3, Vec3A, Vec4};

/// Largest number of triangles in a leaf.
pub const MAX_LEAF_TRIANGLES: usize = 4;
/// SAH bins per axis.
const SAH_BINS: usize = 16;
/// Cost of one traversal step relative to one triangle test, in the SAH.
const TRAVERSAL_COST: f32 = 1.0;
/// Deepest tree the traversal stack can hold; the build stops splitting beyond it.
pub(super) const MAX_DEPTH: usize = 60;

#[derive(Clone, Copy, Debug)]
struct Aabb {
    min: Vec3,
    max: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    fn grow(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    fn union(&mut self, o: &Aabb) {
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
    }

    fn half_area(&self) -> f32 {
        let d = (self.max - self.min).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

/// A flattened node. An interior node (`count == 0`) has its left child right after it and its
/// right child at `first`; a leaf holds `count > 0` triangles from `first` in leaf order.
#[derive(Clone, Copy, Debug)]
struct Node {
    min: [f32; 3],
    first: u32,
    max: [f32; 3],
    count: u32,
}

/// The binary hierarchy over one scene, with the traversal that [`Bvh`](super::Bvh) replaced.
#[derive(Clone, Debug)]
pub struct BinaryBvh {
    /// Node boxes (min, max), SIMD-aligned; the w lanes hold ∓1e30.
    pub(super) bounds: Vec<[Vec4; 2]>,
    /// Per node: (first, count) — see [`Node`].
    pub(super) links: Vec<[u32; 2]>,
    /// Triangle data in leaf order: (v0, e1, e2), together so that a test touches one line.
    pub(super) tris: Vec<[Vec3A; 3]>,
    /// Scene triangle index of each leaf-order triangle.
    pub(super) original: Vec<u32>,
}

struct BuildTri {
    bounds: Aabb,
    centroid: Vec3,
    index: u32,
}

impl BinaryBvh {
    /// Builds the hierarchy over all of `scene`'s triangles.
    pub fn build(scene: &Scene) -> Self {
        let mut tris: Vec<BuildTri> = (0..scene.triangles.len())
            .map(|t| {
                let [a, b, c] = scene.triangle(t);
                let mut bounds = Aabb::EMPTY;
                bounds.grow(a);
                bounds.grow(b);
                bounds.grow(c);
                BuildTri { bounds, centroid: (a + b + c) / 3.0, index: t as u32 }
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * tris.len() / MAX_LEAF_TRIANGLES + 1);
        let n = tris.len();
        build_recursive(&mut tris, 0, n, 0, &mut nodes);
        let original: Vec<u32> = tris.iter().map(|t| t.index).collect();
        let tris = original
            .iter()
            .map(|&t| {
                let [a, b, c] = scene.triangle(t as usize);
                [Vec3A::from(a), Vec3A::from(b - a), Vec3A::from(c - a)]
            })
            .collect();
        const W: f32 = 1e30;
        let bounds = nodes
            .iter()
            .map(|n| [Vec4::from((Vec3::from(n.min), -W)), Vec4::from((Vec3::from(n.max), W))])
            .collect();
        let links = nodes.iter().map(|n| [n.first, n.count]).collect();
        Self { bounds, links, tris, original }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.bounds.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.original.len()
    }

    /// The nearest hit with `t_min < t < t_max`, if any, by the binary traversal.
    #[inline]
    pub fn cast(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        if self.bounds.is_empty() {
            return None;
        }
        // The w lane of the boxes is ±1e30 with origin 0 and inverse 1: it never decides a slab.
        let origin = Vec4::from((ray.origin, 0.0));
        let inv = Vec4::from((ray.dir.recip(), 1.0));
        let (o3, d3) = (Vec3A::from(ray.origin), Vec3A::from(ray.dir));
        let mut best_t = t_max;
        let mut best: Option<(u32, f32, f32)> = None;
        let mut stack = [0u32; MAX_DEPTH + 4];
        let mut sp = 0usize;
        let mut node_index = 0u32;
        slab(&self.bounds[0], origin, inv, t_min, best_t)?;
        loop {
            let [first, count] = self.links[node_index as usize];
            if count > 0 {
                let first = first as usize;
                for i in first..first + count as usize {
                    let [v0, e1, e2] = self.tris[i];
                    if let Some((t, u, v)) = moller_trumbore(o3, d3, v0, e1, e2)
                        && t > t_min
                        && t < best_t
                    {
                        best_t = t;
                        best = Some((i as u32, u, v));
                    }
                }
            } else {
                let left = node_index + 1;
                let right = first;
                let dl = slab(&self.bounds[left as usize], origin, inv, t_min, best_t);
                let dr = slab(&self.bounds[right as usize], origin, inv, t_min, best_t);
                match (dl, dr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (left, right) } else { (right, left) };
                        stack[sp] = far;
                        sp += 1;
                        node_index = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node_index = left;
                        continue;
                    }
                    (None, Some(_)) => {
                        node_index = right;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop, skipping nodes that a closer hit has made irrelevant.
            loop {
                if sp == 0 {
                    return best.map(|(i, u, v)| Hit {
                        t: best_t,
                        triangle: self.original[i as usize],
                        u,
                        v,
                    });
                }
                sp -= 1;
                let candidate = stack[sp];
                if slab(&self.bounds[candidate as usize], origin, inv, t_min, best_t).is_some() {
                    node_index = candidate;
                    break;
                }
            }
        }
    }
}

/// Entry distance of the ray into a box within (t_min, t_max), `None` when it misses.
#[inline(always)]
pub(super) fn slab(b: &[Vec4; 2], origin: Vec4, inv: Vec4, t_min: f32, t_max: f32) -> Option<f32> {
    let lo = (b[0] - origin) * inv;
    let hi = (b[1] - origin) * inv;
    // min/max written so that a NaN (0 · ∞ on a slab edge) falls back to the other operand.
    let t0 = lo.min(hi);
    let t1 = lo.max(hi);
    let enter = t0.max_element().max(t_min);
    let exit = t1.min_element().min(t_max);
    if enter <= exit { Some(enter) } else { None }
}

fn node_of(bounds: &Aabb, first: u32, count: u32) -> Node {
    Node { min: bounds.min.to_array(), first, max: bounds.max.to_array(), count }
}

/// Builds the subtree over `tris[start..end]`, appending nodes depth-first; returns its index.
fn build_recursive(
    tris: &mut [BuildTri],
    start: usize,
    end: usize,
    depth: usize,
    nodes: &mut Vec<Node>,
) -> u32 {
    let mut bounds = Aabb::EMPTY;
    let mut cbounds = Aabb::EMPTY;
    for t in &tris[start..end] {
        bounds.union(&t.bounds);
        cbounds.grow(t.centroid);
    }
    let index = nodes.len() as u32;
    let count = end - start;
    nodes.push(node_of(&bounds, start as u32, count as u32));
    if count <= MAX_LEAF_TRIANGLES || depth >= MAX_DEPTH {
        return index;
    }
    let split = best_sah_split(&tris[start..end], &cbounds, bounds.half_area(), count);
    let mid = match split {
        Some((axis, threshold)) => {
            let part = &mut tris[start..end];
            let mut i = 0;
            for j in 0..part.len() {
                if part[j].centroid[axis] < threshold {
                    part.swap(i, j);
                    i += 1;
                }
            }
            start + i
        }
        None => start,
    };
    // Fall back to a median split when the SAH finds nothing better or the partition is one-sided
    // (many triangles sharing one centroid), unless a leaf is cheap enough.
    let mid = if mid == start || mid == end {
        if split.is_none() && count <= 2 * MAX_LEAF_TRIANGLES {
            return index;
        }
        let axis = largest_axis(&cbounds);
        tris[start..end].sort_by(|a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
        start + count / 2
    } else {
        mid
    };
    build_recursive(tris, start, mid, depth + 1, nodes);
    let right = build_recursive(tris, mid, end, depth + 1, nodes);
    nodes[index as usize] = node_of(&bounds, right, 0);
    index
}

fn largest_axis(b: &Aabb) -> usize {
    let d = b.max - b.min;
    if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    }
}

/// The (axis, centroid threshold) of the cheapest binned SAH split, `None` if no split beats a leaf.
fn best_sah_split(
    tris: &[BuildTri],
    cbounds: &Aabb,
    parent_half_area: f32,
    count: usize,
) -> Option<(usize, f32)> {
    let leaf_cost = count as f32;
    let mut best: Option<(usize, f32)> = None;
    let mut best_cost = leaf_cost;
    for axis in 0..3 {
        let lo = cbounds.min[axis];
        let extent = cbounds.max[axis] - lo;
        if extent <= 1e-9 {
            continue;
        }
        let mut bins = [(Aabb::EMPTY, 0usize); SAH_BINS];
        let scale = SAH_BINS as f32 / extent;
        for t in tris {
            let b = (((t.centroid[axis] - lo) * scale) as usize).min(SAH_BINS - 1);
            bins[b].0.union(&t.bounds);
            bins[b].1 += 1;
        }
        // Sweep from the right to get the cost of every right part, then from the left.
        let mut right_area = [0f32; SAH_BINS];
        let mut right_count = [0usize; SAH_BINS];
        let mut acc = Aabb::EMPTY;
        let mut n = 0;
        for i in (1..SAH_BINS).rev() {
            acc.union(&bins[i].0);
            n += bins[i].1;
            right_area[i] = acc.half_area();
            right_count[i] = n;
        }
        let mut acc = Aabb::EMPTY;
        let mut n = 0;
        for i in 0..SAH_BINS - 1 {
            acc.union(&bins[i].0);
            n += bins[i].1;
            let (nr, ar) = (right_count[i + 1], right_area[i + 1]);
            if n == 0 || nr == 0 {
                continue;
            }
            let cost =
                TRAVERSAL_COST + (acc.half_area() * n as f32 + ar * nr as f32) / parent_half_area.max(1e-12);
            if cost < best_cost {
                best_cost = cost;
                best = Some((axis, lo + extent * (i + 1) as f32 / SAH_BINS as f32));
            }
        }
    }
    best
}
