//! The shell of a house from its plan: floors, ceilings, walls split around openings, lintels,
//! door casings and leaves, baseboards.
//!
//! Interior walls are built as two half-thickness boxes, one per room, so that each face carries
//! the wall material of the room it faces; exterior walls stand outside the footprint so that the
//! plan's footprint is the clear floor.

use super::HouseConfig;
use super::models::{Mats, Obj, RoomLook, WOODS, jitter, solid, tone_rgb};
use super::plan::{CASING_M, LEAF_M, OpeningKind, Plan, across_of, along_of};
use crate::{ObjectKind, SceneBuilder};
use glam::{Affine3A, Vec3};
use tlo2m_core::Rng;

/// Thickness of floor and ceiling slabs, metres.
const SLAB_M: f32 = 0.05;
/// Baseboard height and thickness, metres.
const BASEBOARD_H_M: f32 = 0.08;
pub(super) const BASEBOARD_T_M: f32 = 0.012;
/// How far a door casing stands proud of the wall faces, metres.
const CASING_PROUD_M: f32 = 0.015;

/// A box given along/across a wall line.
fn wall_box(along_x: bool, a0: f32, a1: f32, c0: f32, c1: f32, y0: f32, y1: f32) -> ([f32; 3], [f32; 3]) {
    if along_x { ([a0, y0, c0], [a1, y1, c1]) } else { ([c0, y0, a0], [c1, y1, a1]) }
}

/// `[a0, a1]` less the `holes`, as sorted intervals longer than 1 mm.
fn subtract(a0: f32, a1: f32, holes: &mut [(f32, f32)]) -> Vec<(f32, f32)> {
    holes.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    let mut start = a0;
    for &(h0, h1) in holes.iter() {
        if h0 > start {
            out.push((start, h0.min(a1)));
        }
        start = start.max(h1);
    }
    if a1 > start {
        out.push((start, a1));
    }
    out.retain(|(x, y)| y - x > 1e-3);
    out
}

/// Which side of room `rooms[k]` of an opening the opening is on (0: −Z, 1: +Z, 2: −X, 3: +X).
pub(super) fn opening_side(along_x: bool, k: usize) -> usize {
    match (along_x, k) {
        (true, 0) => 1,
        (true, _) => 0,
        (false, 0) => 3,
        (false, _) => 2,
    }
}

/// Adds the shell to the scene.
pub(super) fn build_structure(
    b: &mut SceneBuilder,
    mats: &mut Mats,
    rng: &mut Rng,
    plan: &Plan,
    cfg: &HouseConfig,
) {
    let looks: Vec<RoomLook> = plan.rooms.iter().map(|r| super::models::room_look(rng, r.kind)).collect();
    let h = plan.ceiling_m;
    let t = cfg.interior_wall_m;
    let te = cfg.exterior_wall_m;
    let trim =
        if rng.chance(0.6) { solid(jitter(rng, [242, 242, 238], 4)) } else { solid(tone_rgb(rng, WOODS, 8)) };
    let leaf_mat =
        if rng.chance(0.5) { solid(jitter(rng, [238, 238, 235], 4)) } else { solid(tone_rgb(rng, WOODS, 8)) };
    let handle = solid([170, 172, 176]);

    for (i, room) in plan.rooms.iter().enumerate() {
        let name = room.kind.name();
        let mut o = Obj::new();
        o.cuboid(
            looks[i].floor,
            [room.cell.lo.x, -SLAB_M, room.cell.lo.y],
            [room.cell.hi.x, 0.0, room.cell.hi.y],
        );
        emit(b, mats, &o, format!("floor_{name}_{i}"));
        let mut o = Obj::new();
        o.cuboid(
            looks[i].ceiling,
            [room.cell.lo.x, h, room.cell.lo.y],
            [room.cell.hi.x, h + SLAB_M, room.cell.hi.y],
        );
        emit(b, mats, &o, format!("ceiling_{name}_{i}"));
    }

    // Interior walls, split around their openings, with lintels above.
    for (wi, w) in plan.walls.iter().enumerate() {
        let ops: Vec<_> = plan
            .openings
            .iter()
            .filter(|op| op.rooms == [w.a, w.b] && op.along_x == w.along_x && (op.c - w.c).abs() < 1e-4)
            .collect();
        let mut holes: Vec<(f32, f32)> = ops.iter().map(|op| (op.s0, op.s1)).collect();
        let mut o = Obj::new();
        let halves = [(w.c - t / 2.0, w.c, looks[w.a].wall), (w.c, w.c + t / 2.0, looks[w.b].wall)];
        for (a0, a1) in subtract(w.s0, w.s1, &mut holes) {
            for &(c0, c1, m) in &halves {
                let (lo, hi) = wall_box(w.along_x, a0, a1, c0, c1, 0.0, h);
                o.cuboid(m, lo, hi);
            }
        }
        for op in &ops {
            if op.top_m < h - 1e-3 {
                for &(c0, c1, m) in &halves {
                    let (lo, hi) = wall_box(w.along_x, op.s0, op.s1, c0, c1, op.top_m, h);
                    o.cuboid(m, lo, hi);
                }
            }
        }
        emit(b, mats, &o, format!("wall_{wi}"));
    }

    // Exterior walls, one run per room side, closing the corners.
    for (i, room) in plan.rooms.iter().enumerate() {
        let c = room.cell;
        let mut o = Obj::new();
        let m = looks[i].wall;
        let x0 = if c.lo.x.abs() < 1e-4 { -te } else { c.lo.x };
        let x1 = if (c.hi.x - plan.size.x).abs() < 1e-4 { plan.size.x + te } else { c.hi.x };
        if plan.exterior(i, 0) {
            o.cuboid(m, [x0, 0.0, -te], [x1, h, 0.0]);
        }
        if plan.exterior(i, 1) {
            o.cuboid(m, [x0, 0.0, plan.size.y], [x1, h, plan.size.y + te]);
        }
        if plan.exterior(i, 2) {
            o.cuboid(m, [-te, 0.0, c.lo.y], [0.0, h, c.hi.y]);
        }
        if plan.exterior(i, 3) {
            o.cuboid(m, [plan.size.x, 0.0, c.lo.y], [plan.size.x + te, h, c.hi.y]);
        }
        emit(b, mats, &o, format!("exterior_wall_{i}"));
    }

    // Door casings and open leaves.
    for (k, op) in plan.openings.iter().enumerate() {
        if op.kind != OpeningKind::Door {
            continue;
        }
        let (f0, f1) = (op.face(&plan.rooms, 0) - CASING_PROUD_M, op.face(&plan.rooms, 1) + CASING_PROUD_M);
        let top = op.top_m;
        let mut o = Obj::new();
        for (a0, a1) in [(op.s0 - CASING_M, op.s0), (op.s1, op.s1 + CASING_M)] {
            let (lo, hi) = wall_box(op.along_x, a0, a1, f0, f1, 0.0, (top + CASING_M).min(h));
            o.cuboid(trim, lo, hi);
        }
        if top + CASING_M < h {
            let (lo, hi) =
                wall_box(op.along_x, op.s0 - CASING_M, op.s1 + CASING_M, f0, f1, top, top + CASING_M);
            o.cuboid(trim, lo, hi);
        }
        emit(b, mats, &o, format!("door_frame_{k}"));
        if let Some((_, r)) = op.leaf_rect(&plan.rooms) {
            let mut o = Obj::new();
            o.cuboid(leaf_mat, [r.lo.x, 0.01, r.lo.y], [r.hi.x, top - 0.01, r.hi.y]);
            // A handle through the leaf near its free edge.
            let into = op.leaf.map_or(0, |l| l.into);
            let face = op.face(&plan.rooms, into);
            let (ac0, ac1) = (across_of(r.lo, op.along_x), across_of(r.hi, op.along_x));
            let free = if (ac0 - face).abs() > (ac1 - face).abs() { ac0 } else { ac1 };
            let across = free - (free - face).signum() * 0.08;
            let along = along_of(r.center(), op.along_x);
            let (lo, hi) = wall_box(
                !op.along_x,
                across - 0.015,
                across + 0.015,
                along - LEAF_M / 2.0 - 0.03,
                along + LEAF_M / 2.0 + 0.03,
                0.99,
                1.01,
            );
            o.cuboid(handle, lo, hi);
            emit(b, mats, &o, format!("door_{k}"));
        }
    }

    // Baseboards along every wall face, broken at openings.
    for (i, room) in plan.rooms.iter().enumerate() {
        let mut holes: [Vec<(f32, f32)>; 4] = Default::default();
        for op in &plan.openings {
            for k in 0..2 {
                if op.rooms[k] == i {
                    let pad = if op.kind == OpeningKind::Door { CASING_M } else { 0.0 };
                    holes[opening_side(op.along_x, k)].push((op.s0 - pad, op.s1 + pad));
                }
            }
        }
        let c = room.clear;
        let mut o = Obj::new();
        for (side, hs) in holes.iter_mut().enumerate() {
            let along_x = side < 2;
            let (a0, a1) = (along_of(c.lo, along_x), along_of(c.hi, along_x));
            let (c0, c1) = match side {
                0 => (c.lo.y, c.lo.y + BASEBOARD_T_M),
                1 => (c.hi.y - BASEBOARD_T_M, c.hi.y),
                2 => (c.lo.x, c.lo.x + BASEBOARD_T_M),
                _ => (c.hi.x - BASEBOARD_T_M, c.hi.x),
            };
            for (s0, s1) in subtract(a0, a1, hs) {
                let (lo, hi) = wall_box(along_x, s0, s1, c0, c1, 0.0, BASEBOARD_H_M);
                o.cuboid(trim, lo, hi);
            }
        }
        emit(b, mats, &o, format!("baseboard_{}_{i}", room.kind.name()));
        let mut lamp = super::models::ceiling_lamp(rng);
        let p = c.center();
        lamp = lamp.transformed(&Affine3A::from_translation(Vec3::new(p.x, h, p.y)));
        emit_kind(b, mats, &lamp, format!("ceiling_lamp_{i}"), ObjectKind::Clutter);
    }
}

fn emit(b: &mut SceneBuilder, mats: &mut Mats, o: &Obj, name: String) {
    emit_kind(b, mats, o, name, ObjectKind::Structure);
}

fn emit_kind(b: &mut SceneBuilder, mats: &mut Mats, o: &Obj, name: String, kind: ObjectKind) {
    let id = b.object(name, None, kind);
    o.emit(b, mats, id);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subtract_intervals() {
        let mut holes = vec![(3.0, 4.0), (1.0, 2.0)];
        assert_eq!(subtract(0.0, 5.0, &mut holes), vec![(0.0, 1.0), (2.0, 3.0), (4.0, 5.0)]);
        let mut holes = vec![(-1.0, 0.5), (4.5, 6.0)];
        assert_eq!(subtract(0.0, 5.0, &mut holes), vec![(0.5, 4.5)]);
    }
}
