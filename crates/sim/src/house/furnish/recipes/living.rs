//! The living room: the couch with its coffee table, the TV on a stand or on the wall (also used by
//! other rooms), and smaller things.

use crate::RoomKind;
use crate::house::furnish::placer::{Placed, SurfaceKind, WALL_GAP_M, at, side_theta};
use crate::house::furnish::{Furnisher, Label};
use crate::house::models::{self as m, u};
use tlo2m_core::ObjectClass;

impl Furnisher<'_> {
    pub(super) fn tv_on_last_surface(&mut self) -> bool {
        let Some(s) = self.surfaces.last().copied() else {
            return false;
        };
        let w = u(&mut self.rng, 0.6, 0.9).min(s.top.size().max_element());
        let o = m::tv(&mut self.rng, w, true);
        let (lo, hi) = o.bounds();
        let o = o.transformed(&at(0.0, 0.0, -(lo.z + hi.z) / 2.0));
        self.try_on(&Self::one(o, Label::Class(ObjectClass::Tv)), &s, 6).is_some()
    }

    /// A TV on a low cabinet, against side `side` near `along` when given.
    fn tv_set(&mut self, r: usize, hint: Option<(usize, f32)>) -> bool {
        for attempt in 0..2 {
            let sw = if attempt == 0 { u(&mut self.rng, 1.2, 1.8) } else { 1.0 };
            let sh = u(&mut self.rng, 0.42, 0.55);
            let body = m::furniture_body(&mut self.rng);
            let stand = m::cabinet(&mut self.rng, sw, sh, 0.42, body);
            let tw = u(&mut self.rng, 0.9, 1.4).min(sw);
            let tv = m::tv(&mut self.rng, tw, true).transformed(&at(0.0, sh, 0.0));
            let group = vec![(stand, Label::Clutter("tvstand")), (tv, Label::Class(ObjectClass::Tv))];
            if let Some((side, along)) = hint {
                for _ in 0..10 {
                    let a = along + self.rng.normal(0.0, 0.4) as f32;
                    if self.try_wall_at(r, &group, side, a, 0.0, WALL_GAP_M).is_some() {
                        return true;
                    }
                }
            }
            let sides = self.shuffled_sides();
            if self.try_wall(r, &group, &sides, 30, 0.0, WALL_GAP_M, 0.2).is_some() {
                return true;
            }
        }
        false
    }

    pub(super) fn wall_tv(&mut self, r: usize) -> bool {
        let w = u(&mut self.rng, 0.8, 1.3);
        let o = m::tv(&mut self.rng, w, false);
        let y = 1.05;
        let sides = self.shuffled_sides();
        self.try_wall(r, &Self::one(o, Label::Class(ObjectClass::Tv)), &sides, 30, y, 0.0, 0.0).is_some()
    }

    pub(super) fn couch_set(&mut self, r: usize, widths: &[f32]) -> Option<Placed> {
        for &w in widths {
            let o = m::couch(&mut self.rng, w);
            let (_, hi) = o.bounds();
            let d = hi.z;
            let Some(p) = self.simple_wall(r, o, Label::Class(ObjectClass::Couch), 40, 0.2) else {
                continue;
            };
            let (ct_w, ct_d) = (u(&mut self.rng, 0.8, 1.2).min(w - 0.3), u(&mut self.rng, 0.45, 0.6));
            let xf = p.xf * at(0.0, 0.0, d + 0.42 + ct_d / 2.0);
            if self.chance(0.6) {
                let (rw, rd) = (ct_w + u(&mut self.rng, 0.6, 1.0), ct_d + u(&mut self.rng, 0.6, 1.0));
                let rug = m::rug(&mut self.rng, rw, rd);
                self.try_group(r, &Self::one(rug.transformed(&xf), Label::Clutter("rug")));
            }
            if self.chance(0.8) {
                let h = u(&mut self.rng, 0.38, 0.45);
                let ct = m::low_table(&mut self.rng, ct_w, ct_d, h).transformed(&xf);
                if self.try_group(r, &Self::one(ct.clone(), Label::Clutter("coffee_table"))) {
                    self.add_surface(r, &ct, side_theta(p.side), SurfaceKind::Coffee, 0.05);
                }
            }
            return Some(p);
        }
        None
    }

    pub(in crate::house::furnish) fn living(&mut self, r: usize) {
        let w0 = u(&mut self.rng, 1.9, 2.4);
        let couch = self.couch_set(r, &[w0, 1.7, 1.4]);
        let hint = couch.map(|p| (p.side ^ 1, p.along));
        if !self.tv_set(r, hint) {
            self.wall_tv(r);
        }
        if self.plan.dining_in == RoomKind::Living {
            self.dining_set(r, 0);
        }
        self.plant(r, true, 30);
        let w = u(&mut self.rng, 1.0, 1.6);
        let h = u(&mut self.rng, 0.75, 0.9);
        if self.cabinet_surface(r, w, h, 0.45, "sideboard", SurfaceKind::Cabinet, 30) {
            self.vase_on(Some(r), &[SurfaceKind::Cabinet]);
        }
        if self.counts[ObjectClass::Vase.index()] == 0 {
            self.vase_on(Some(r), &[SurfaceKind::Coffee]);
        }
        if self.chance(0.35) {
            let o = m::armchair(&mut self.rng);
            self.simple_wall(r, o, Label::Class(ObjectClass::Chair), 20, 0.3);
        }
        if self.chance(0.6) {
            let (w, h) = (u(&mut self.rng, 0.7, 1.2), u(&mut self.rng, 1.6, 2.0));
            let o = m::bookcase(&mut self.rng, w, h);
            self.simple_wall(r, o, Label::Clutter("bookcase"), 20, 0.4);
        }
        if self.chance(0.4) {
            let o = m::floor_lamp(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("floor_lamp"), 10, 0.8);
        }
        if self.chance(0.4) {
            self.clock(r, 20);
        }
        if self.chance(0.3) {
            self.plant(r, false, 10);
        }
        let n = 1 + self.rng.below(3);
        self.pictures(r, n);
    }
}
