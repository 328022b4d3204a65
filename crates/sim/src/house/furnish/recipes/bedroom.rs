//! The bedroom: the bed with its nightstands, wardrobe, desk with chair and laptop, and smaller
//! things.

use crate::house::furnish::placer::{Surface, SurfaceKind, WALL_GAP_M, side_theta};
use crate::house::furnish::{Furnisher, Label};
use crate::house::models::{self as m, frame, u};
use std::f32::consts::{FRAC_PI_2, PI};
use tlo2m_core::ObjectClass;

impl Furnisher<'_> {
    pub(super) fn bed(&mut self, r: usize, widths: &[f32]) -> bool {
        for &w in widths {
            let l = if w < 1.2 { 1.95 } else { u(&mut self.rng, 2.0, 2.1) };
            let o = m::bed(&mut self.rng, w, l);
            let Some(p) = self.simple_wall(r, o, Label::Class(ObjectClass::Bed), 40, 0.3) else {
                continue;
            };
            for sgn in [-1.0f32, 1.0] {
                if self.chance(0.8) {
                    let (nw, nd, nh) = (
                        u(&mut self.rng, 0.4, 0.5),
                        u(&mut self.rng, 0.35, 0.42),
                        u(&mut self.rng, 0.5, 0.6),
                    );
                    let body = m::furniture_body(&mut self.rng);
                    let o = m::cabinet(&mut self.rng, nw, nh, nd, body);
                    let along = p.along + sgn * (w / 2.0 + 0.1 + nw / 2.0);
                    if let Some(q) = self.try_wall_at(
                        r,
                        &Self::one(o.clone(), Label::Clutter("nightstand")),
                        p.side,
                        along,
                        0.0,
                        WALL_GAP_M,
                    ) {
                        self.add_surface(
                            r,
                            &o.transformed(&q.xf),
                            side_theta(q.side),
                            SurfaceKind::Nightstand,
                            0.03,
                        );
                    }
                }
            }
            return true;
        }
        false
    }

    pub(super) fn desk_set(&mut self, r: usize, tries: usize) -> Option<Surface> {
        let (w, d) = (u(&mut self.rng, 1.0, 1.3), u(&mut self.rng, 0.55, 0.65));
        let (desk, _) = m::desk(&mut self.rng, w, d);
        let chair =
            m::chair(&mut self.rng).transformed(&frame(u(&mut self.rng, -0.2, 0.2), 0.0, d + 0.28, PI));
        let group = vec![(desk.clone(), Label::Clutter("desk")), (chair, Label::Class(ObjectClass::Chair))];
        let sides = self.shuffled_sides();
        let p = self.try_wall(r, &group, &sides, tries, 0.0, WALL_GAP_M, 0.4)?;
        let before = self.surfaces.len();
        self.add_surface(r, &desk.transformed(&p.xf), side_theta(p.side), SurfaceKind::Desk, 0.03);
        self.surfaces.get(before).copied()
    }

    pub(super) fn laptop_on(&mut self, r: Option<usize>, kinds: &[SurfaceKind]) -> bool {
        self.small_object_on(r, kinds, ObjectClass::Laptop, 10, true, m::laptop)
    }

    pub(in crate::house::furnish) fn bedroom(&mut self, r: usize, master: bool) {
        let widths: Vec<f32> = if master {
            vec![u(&mut self.rng, 1.4, 1.8), 1.4, 1.2, 0.9]
        } else {
            vec![u(&mut self.rng, 1.2, 1.6), 0.9]
        };
        self.bed(r, &widths);
        if master || self.chance(0.85) {
            let w = u(&mut self.rng, 1.0, 1.8);
            let o = m::wardrobe(&mut self.rng, w);
            if self.simple_wall(r, o, Label::Clutter("wardrobe"), 30, 0.5).is_none() {
                let o = m::wardrobe(&mut self.rng, 0.9);
                self.simple_wall(r, o, Label::Clutter("wardrobe"), 15, 0.5);
            }
        }
        if (master || self.chance(0.5)) && self.desk_set(r, 30).is_some() && (master || self.chance(0.5)) {
            self.laptop_on(Some(r), &[SurfaceKind::Desk]);
        }
        if master || self.chance(0.3) {
            self.clock(r, 40);
        }
        if self.chance(0.4) {
            let tall = self.rng.chance(0.5);
            self.plant(r, tall, 10);
        }
        if self.chance(0.3) {
            let (w, h) = (u(&mut self.rng, 0.6, 1.0), u(&mut self.rng, 1.2, 2.0));
            let o = m::bookcase(&mut self.rng, w, h);
            self.simple_wall(r, o, Label::Clutter("bookcase"), 15, 0.4);
        }
        if self.chance(0.3) {
            let o = m::boxes(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("boxes"), 10, 0.7);
        }
        if self.chance(0.15) {
            let w = u(&mut self.rng, 0.9, 1.3);
            if self.cabinet_surface(r, w, 0.8, 0.45, "dresser", SurfaceKind::Cabinet, 15) {
                self.tv_on_last_surface();
            }
        }
        if self.chance(0.4) {
            let (w, d) = (u(&mut self.rng, 1.2, 2.0), u(&mut self.rng, 0.8, 1.4));
            let o = m::rug(&mut self.rng, w, d);
            self.try_free(r, &Self::one(o, Label::Clutter("rug")), 6, &[0.0, FRAC_PI_2]);
        }
        if self.chance(0.2) {
            let o = m::floor_lamp(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("floor_lamp"), 10, 0.8);
        }
        let n = self.rng.below(3);
        self.pictures(r, n);
    }
}
