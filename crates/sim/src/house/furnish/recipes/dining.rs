//! The dining room, and the dining set (a table with chairs around it) that a living room or
//! kitchen may hold instead.

use crate::house::furnish::placer::SurfaceKind;
use crate::house::furnish::{Furnisher, Group, Label};
use crate::house::models::{self as m, frame, u};
use std::f32::consts::{FRAC_PI_2, PI};
use tlo2m_core::ObjectClass;

impl Furnisher<'_> {
    /// A dining table with chairs around it; `attempt_from` skips the larger sizes.
    pub(super) fn dining_set(&mut self, r: usize, attempt_from: usize) -> bool {
        for attempt in attempt_from..3 {
            let (w, d) = match attempt {
                0 => (u(&mut self.rng, 1.4, 1.9), u(&mut self.rng, 0.85, 1.0)),
                1 => (u(&mut self.rng, 1.1, 1.3), 0.8),
                _ => (0.8, 0.8),
            };
            let table = m::dining_table(&mut self.rng, w, d);
            let per_side = (((w - 0.1) / 0.62).floor() as usize).clamp(1, 3);
            let ends = attempt == 0 && self.chance(0.4);
            let chair = m::chair(&mut self.rng);
            let mut group: Group = vec![(table.clone(), Label::Class(ObjectClass::DiningTable))];
            let off = 0.33;
            for k in 0..per_side {
                let x = -w / 2.0 + w * (k as f32 + 0.5) / per_side as f32;
                group.push((
                    chair.transformed(&frame(x, 0.0, -d / 2.0 - off, 0.0)),
                    Label::Class(ObjectClass::Chair),
                ));
                group.push((
                    chair.transformed(&frame(x, 0.0, d / 2.0 + off, PI)),
                    Label::Class(ObjectClass::Chair),
                ));
            }
            if ends {
                group.push((
                    chair.transformed(&frame(-w / 2.0 - off, 0.0, 0.0, FRAC_PI_2)),
                    Label::Class(ObjectClass::Chair),
                ));
                group.push((
                    chair.transformed(&frame(w / 2.0 + off, 0.0, 0.0, -FRAC_PI_2)),
                    Label::Class(ObjectClass::Chair),
                ));
            }
            if let Some(xf) = self.try_free(r, &group, 40, &[0.0, FRAC_PI_2]) {
                self.add_surface(r, &table.transformed(&xf), 0.0, SurfaceKind::Table, 0.08);
                if self.chance(0.4) {
                    self.vase_on(Some(r), &[SurfaceKind::Table]);
                }
                return true;
            }
        }
        false
    }

    pub(in crate::house::furnish) fn dining(&mut self, r: usize) {
        self.dining_set(r, 0);
        if self.chance(0.7) {
            let w = u(&mut self.rng, 1.0, 1.6);
            let h = u(&mut self.rng, 0.75, 0.9);
            if self.cabinet_surface(r, w, h, 0.45, "sideboard", SurfaceKind::Cabinet, 20) {
                self.vase_on(Some(r), &[SurfaceKind::Cabinet]);
            }
        }
        if self.chance(0.5) {
            let tall = self.rng.chance(0.5);
            self.plant(r, tall, 15);
        }
        if self.chance(0.5) {
            self.clock(r, 20);
        }
        if self.chance(0.3) {
            let (w, h) = (u(&mut self.rng, 0.7, 1.0), u(&mut self.rng, 1.6, 2.0));
            let o = m::bookcase(&mut self.rng, w, h);
            self.simple_wall(r, o, Label::Clutter("bookcase"), 15, 0.4);
        }
        let n = 1 + self.rng.below(2);
        self.pictures(r, n);
    }
}
