//! Fans: rays from one origin cast together through the binary tree, four to an SSE register
//! (Wald, Slusallek, Benthin & Wagner 2001, "Interactive rendering with coherent ray tracing").
//!
//! A panorama's rays all start at the camera, and neighbouring pixels' rays visit nearly the same
//! nodes, so one walk down the tree serves a packet of `4·G` of them: each box is tested against
//! every ray of the packet at once, and each triangle of a leaf the packet reaches against every
//! ray that reached it. A ray whose box test fails is masked out of that subtree; the packet
//! descends while any ray is left.
//!
//! **Per ray, the packet computes what [`BinaryBvh::cast`] does.** Each lane's box test is the
//! binary slab test with the same floating-point operations in the same order (a shared origin
//! makes `box − origin` one scalar per axis, which is the subtraction the single ray does), and
//! each lane's triangle test is the scalar Möller–Trumbore, lane by lane, so the nearest `t` of
//! every ray is bit-identical. As in the 4-wide tree, what could differ is which of two triangles
//! at *exactly* the same `t` wins: the packet visits a node's children in the order most of its
//! rays would, not necessarily the one each ray would. The renderer's tests compare whole
//! panoramas of houses and homes rendered both ways.

use super::binary::{BinaryBvh, MAX_DEPTH};
use super::{Hit, W_LANE, moller_trumbore_lanes};
use glam::{BVec4A, Vec3, Vec4};

/// Rays per SSE group.
const LANES: usize = 4;

/// The rays of one packet, their nearest hits so far, in groups of four lanes.
struct Packet<const G: usize> {
    /// The shared origin.
    origin: Vec3,
    /// Per group: inverse direction x, y, z.
    inv: [[Vec4; 3]; G],
    /// Per group: direction x, y, z.
    dir: [[Vec4; 3]; G],
    t_min: Vec4,
    /// Per group: the nearest hit's t (t_max while none).
    best_t: [Vec4; G],
    best_u: [Vec4; G],
    best_v: [Vec4; G],
    /// Per group and lane: leaf-order index of the nearest triangle, `u32::MAX` while none.
    best_i: [[u32; LANES]; G],
}

impl<const G: usize> Packet<G> {
    /// Lanes (bit `4g + lane`) of `mask` whose ray enters box `b` before its nearest hit so far,
    /// and their entry distances.
    #[inline(always)]
    fn slab(&self, b: &[Vec4; 2], mask: u32) -> (u32, [Vec4; G]) {
        let (lo, hi) = (b[0] - Vec4::from((self.origin, 0.0)), b[1] - Vec4::from((self.origin, 0.0)));
        let mut passed = 0;
        let mut entry = [Vec4::ZERO; G];
        for (g, (entry, inv)) in entry.iter_mut().zip(&self.inv).enumerate() {
            if (mask >> (LANES * g)) & 0xF == 0 {
                continue;
            }
            let (lo_x, hi_x) = (Vec4::splat(lo.x) * inv[0], Vec4::splat(hi.x) * inv[0]);
            let (lo_y, hi_y) = (Vec4::splat(lo.y) * inv[1], Vec4::splat(hi.y) * inv[1]);
            let (lo_z, hi_z) = (Vec4::splat(lo.z) * inv[2], Vec4::splat(hi.z) * inv[2]);
            // The binary slab test lane by lane (see `Bvh::traverse` for the operand order that
            // makes NaN slab products resolve the same).
            let enter = lo_x
                .min(hi_x)
                .max(lo_z.min(hi_z))
                .max(lo_y.min(hi_y).max(Vec4::splat(-W_LANE)))
                .max(self.t_min);
            let exit = lo_x
                .max(hi_x)
                .min(lo_z.max(hi_z))
                .min(lo_y.max(hi_y).min(Vec4::splat(W_LANE)))
                .min(self.best_t[g]);
            passed |= enter.cmple(exit).bitmask() << (LANES * g);
            *entry = enter;
        }
        (passed & mask, entry)
    }

    /// Tests leaf-order triangle `i` of `bvh` against the rays of `mask`.
    #[inline(always)]
    fn intersect(&mut self, bvh: &BinaryBvh, i: usize, mask: u32) {
        let [v0, e1, e2] = bvh.tris[i];
        let tri = [v0.x, v0.y, v0.z, e1.x, e1.y, e1.z, e2.x, e2.y, e2.z].map(Vec4::splat);
        let origin = [self.origin.x, self.origin.y, self.origin.z].map(Vec4::splat);
        for g in 0..G {
            let lanes = (mask >> (LANES * g)) & 0xF;
            if lanes == 0 {
                continue;
            }
            let (t, u, v, ok) = moller_trumbore_lanes(origin, self.dir[g], tri);
            let hit = ok & t.cmpgt(self.t_min) & t.cmplt(self.best_t[g]) & lane_mask(lanes);
            let bits = hit.bitmask();
            if bits == 0 {
                continue;
            }
            self.best_t[g] = Vec4::select(hit, t, self.best_t[g]);
            self.best_u[g] = Vec4::select(hit, u, self.best_u[g]);
            self.best_v[g] = Vec4::select(hit, v, self.best_v[g]);
            for lane in 0..LANES {
                if bits & (1 << lane) != 0 {
                    self.best_i[g][lane] = i as u32;
                }
            }
        }
    }
}

/// The lanes of a 4-bit mask as a vector mask.
#[inline(always)]
fn lane_mask(bits: u32) -> BVec4A {
    BVec4A::new(bits & 1 != 0, bits & 2 != 0, bits & 4 != 0, bits & 8 != 0)
}

impl BinaryBvh {
    /// The nearest hits with `t_min < t < t_max` of rays from `origin` along each of `dirs` (at
    /// most `4·G` of them), into `hits[k]` for `dirs[k]`; per ray the nearest `t` that
    /// [`BinaryBvh::cast`] finds, bit for bit. Between two faces at exactly that distance the
    /// packet may pick the other one: it visits a node's children in the order most of its rays
    /// would, not necessarily in each ray's own.
    ///
    /// # Panics
    /// If `dirs` holds more than `4·G` rays, `hits` fewer than `dirs`, or `4·G` exceeds 32.
    pub fn cast_packet<const G: usize>(
        &self,
        origin: Vec3,
        dirs: &[Vec3],
        t_min: f32,
        t_max: f32,
        hits: &mut [Option<Hit>],
    ) {
        assert!(dirs.len() <= LANES * G && hits.len() >= dirs.len() && G * LANES <= 32);
        hits[..dirs.len()].fill(None);
        if self.bounds.is_empty() || dirs.is_empty() {
            return;
        }
        let mut packet = Packet::<G> {
            origin,
            inv: [[Vec4::ZERO; 3]; G],
            dir: [[Vec4::ZERO; 3]; G],
            t_min: Vec4::splat(t_min),
            best_t: [Vec4::splat(t_max); G],
            best_u: [Vec4::ZERO; G],
            best_v: [Vec4::ZERO; G],
            best_i: [[u32::MAX; LANES]; G],
        };
        for (k, d) in dirs.iter().enumerate() {
            let (g, lane) = (k / LANES, k % LANES);
            let inv = d.recip();
            for axis in 0..3 {
                packet.dir[g][axis][lane] = d[axis];
                packet.inv[g][axis][lane] = inv[axis];
            }
        }
        let all = if dirs.len() == 32 { u32::MAX } else { (1u32 << dirs.len()) - 1 };
        let mut stack = [(0u32, 0u32); MAX_DEPTH + 4];
        let mut sp = 0usize;
        let (mut node, mut mask) = (0usize, packet.slab(&self.bounds[0], all).0);
        'visit: while mask != 0 {
            let [first, count] = self.links[node];
            if count > 0 {
                for i in first as usize..(first + count) as usize {
                    packet.intersect(self, i, mask);
                }
            } else {
                let (left, right) = (node + 1, first as usize);
                let (in_left, enter_left) = packet.slab(&self.bounds[left], mask);
                let (in_right, enter_right) = packet.slab(&self.bounds[right], mask);
                if in_left != 0 && in_right != 0 {
                    // Nearer first for most of the rays that enter both (the left on a tie), as
                    // each ray's own traversal would order them.
                    let both = in_left & in_right;
                    let mut left_first = 0i32;
                    for g in 0..G {
                        let lanes = (both >> (LANES * g)) & 0xF;
                        if lanes != 0 {
                            let nearer = enter_left[g].cmple(enter_right[g]).bitmask() & lanes;
                            left_first += 2 * nearer.count_ones() as i32 - lanes.count_ones() as i32;
                        }
                    }
                    let (near, far) = if left_first >= 0 {
                        ((left, in_left), (right, in_right))
                    } else {
                        ((right, in_right), (left, in_left))
                    };
                    stack[sp] = (far.0 as u32, far.1);
                    sp += 1;
                    (node, mask) = near;
                    continue 'visit;
                }
                if in_left != 0 || in_right != 0 {
                    (node, mask) = if in_left != 0 { (left, in_left) } else { (right, in_right) };
                    continue 'visit;
                }
            }
            // Pop, re-testing the box for the rays that a closer hit has not made done with it.
            loop {
                if sp == 0 {
                    break 'visit;
                }
                sp -= 1;
                let (candidate, lanes) = stack[sp];
                let (passed, _) = packet.slab(&self.bounds[candidate as usize], lanes);
                if passed != 0 {
                    (node, mask) = (candidate as usize, passed);
                    continue 'visit;
                }
            }
        }
        for (k, hit) in hits.iter_mut().enumerate().take(dirs.len()) {
            let (g, lane) = (k / LANES, k % LANES);
            let i = packet.best_i[g][lane];
            if i != u32::MAX {
                *hit = Some(Hit {
                    t: packet.best_t[g][lane],
                    triangle: self.original[i as usize],
                    u: packet.best_u[g][lane],
                    v: packet.best_v[g][lane],
                });
            }
        }
    }
}
