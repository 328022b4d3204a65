//! The bathroom: toilet, sink under a mirror, bathtub and small things.

use crate::house::furnish::placer::{WALL_GAP_M, at};
use crate::house::furnish::{Furnisher, Label};
use crate::house::models::{self as m, PanelKind, u};
use tlo2m_core::ObjectClass;

impl Furnisher<'_> {
    pub(in crate::house::furnish) fn bathroom(&mut self, r: usize) {
        let o = m::toilet(&mut self.rng);
        self.simple_wall(r, o, Label::Class(ObjectClass::Toilet), 40, 0.3);
        self.bath_sink(r);
        let long = self.rooms[r].rect.size().max_element();
        let l = (long - 0.05).min(u(&mut self.rng, 1.5, 1.75));
        if l >= 1.4 && self.chance(0.8) {
            let bw = u(&mut self.rng, 0.68, 0.76);
            let o = m::bathtub(&mut self.rng, l, bw);
            self.simple_wall(r, o, Label::Clutter("bathtub"), 30, 1.0);
        }
        if self.chance(0.3) {
            let o = m::washing_machine(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("washer"), 15, 0.5);
        }
        if self.chance(0.6) {
            let o = m::panel(&mut self.rng, 0.5, 0.5, PanelKind::Towel);
            let sides = self.shuffled_sides();
            self.try_wall(r, &Self::one(o, Label::Clutter("towel")), &sides, 10, 1.2, 0.0, 0.0);
        }
        if self.chance(0.4) {
            let o = m::bin(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("bin"), 10, 0.8);
        }
        if self.chance(0.15) {
            self.plant(r, false, 8);
        }
    }

    pub(super) fn bath_sink(&mut self, r: usize) -> bool {
        let group = if self.chance(0.5) {
            Self::one(m::sink_pedestal(&mut self.rng), Label::Class(ObjectClass::Sink))
        } else {
            let w = u(&mut self.rng, 0.6, 0.9);
            let body = m::furniture_body(&mut self.rng);
            let cab = m::cabinet(&mut self.rng, w, 0.8, 0.46, body);
            let s = m::sink_top(&mut self.rng, w, 0.48, false).transformed(&at(0.0, 0.8, 0.0));
            vec![(cab, Label::Clutter("vanity")), (s, Label::Class(ObjectClass::Sink))]
        };
        let sides = self.shuffled_sides();
        let Some(p) = self.try_wall(r, &group, &sides, 40, 0.0, WALL_GAP_M, 0.3) else {
            return false;
        };
        let mirror = m::panel(&mut self.rng, 0.55, 0.7, PanelKind::Mirror);
        let y = 1.6_f32.min(self.plan.ceiling_m - 0.45);
        self.try_wall_at(r, &Self::one(mirror, Label::Clutter("mirror")), p.side, p.along, y, 0.0);
        true
    }
}
