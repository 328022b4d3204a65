//! The hall: a console, a coat stand, plants and pictures.

use crate::house::furnish::placer::SurfaceKind;
use crate::house::furnish::{Furnisher, Label};
use crate::house::models::{self as m, u};

impl Furnisher<'_> {
    pub(in crate::house::furnish) fn hall(&mut self, r: usize) {
        if self.chance(0.6) {
            let w = u(&mut self.rng, 0.8, 1.2);
            let h = u(&mut self.rng, 0.8, 0.95);
            if self.cabinet_surface(r, w, h, 0.32, "console", SurfaceKind::Cabinet, 20) && self.chance(0.5) {
                self.vase_on(Some(r), &[SurfaceKind::Cabinet]);
            }
        }
        if self.chance(0.3) {
            let o = m::coat_stand(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("coat_stand"), 10, 0.8);
        }
        if self.chance(0.3) {
            self.plant(r, false, 10);
        }
        let n = 1 + self.rng.below(3);
        self.pictures(r, n);
    }
}
