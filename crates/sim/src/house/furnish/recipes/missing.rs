//! The last pass: every class that no room took is placed wherever it fits, widening the search
//! room by room.

use crate::RoomKind;
use crate::house::furnish::placer::{SurfaceKind, at};
use crate::house::furnish::{Furnisher, Label};
use crate::house::models as m;
use tlo2m_core::ObjectClass;

impl Furnisher<'_> {
    fn rooms_of(&self, kinds: &[RoomKind]) -> Vec<usize> {
        let mut out = Vec::new();
        for k in kinds {
            out.extend((0..self.rooms.len()).filter(|&r| self.rooms[r].kind == *k));
        }
        out
    }

    /// Places every class still missing wherever it fits, widening the search room by room.
    pub(in crate::house::furnish) fn fill_missing(&mut self) {
        use RoomKind::*;
        use SurfaceKind as S;
        let all = [Living, Dining, Kitchen, Bedroom, Hall, Bathroom];
        for class in ObjectClass::ALL {
            if self.counts[class.index()] > 0 {
                continue;
            }
            match class {
                ObjectClass::Chair => {
                    for r in self.rooms_of(&[Dining, Living, Bedroom, Kitchen, Hall]) {
                        let o = m::chair(&mut self.rng);
                        if self.simple_wall(r, o, Label::Class(class), 20, 0.3).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::Couch => {
                    for r in self.rooms_of(&[Living, Bedroom, Dining]) {
                        if self.couch_set(r, &[1.6, 1.3]).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::PottedPlant => {
                    for r in self.rooms_of(&all) {
                        if self.plant(r, false, 20) {
                            break;
                        }
                    }
                }
                ObjectClass::Bed => {
                    for r in self.rooms_of(&[Bedroom, Living]) {
                        if self.bed(r, &[0.9]) {
                            break;
                        }
                    }
                }
                ObjectClass::DiningTable => {
                    let first = self.plan.dining_in;
                    for r in self.rooms_of(&[first, Dining, Living, Kitchen, Bedroom, Hall]) {
                        if self.dining_set(r, 1) {
                            break;
                        }
                    }
                }
                ObjectClass::Toilet => {
                    for r in self.rooms_of(&[Bathroom]) {
                        let o = m::toilet(&mut self.rng);
                        if self.simple_wall(r, o, Label::Class(class), 40, 0.5).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::Tv => {
                    for r in self.rooms_of(&[Living, Bedroom, Dining, Kitchen]) {
                        if self.wall_tv(r) {
                            break;
                        }
                    }
                }
                ObjectClass::Laptop => {
                    if !self.laptop_on(
                        None,
                        &[S::Desk, S::Table, S::Coffee, S::Cabinet, S::Nightstand, S::Counter],
                    ) {
                        for r in self.rooms_of(&[Bedroom, Living, Dining]) {
                            if self.desk_set(r, 20).is_some() && self.laptop_on(Some(r), &[S::Desk]) {
                                break;
                            }
                        }
                    }
                }
                ObjectClass::Microwave => {
                    if !self.microwave(None) {
                        for r in self.rooms_of(&[Kitchen, Dining, Living]) {
                            if self.cabinet_surface(r, 0.6, 0.9, 0.45, "cabinet", S::Cabinet, 20)
                                && self.microwave(Some(r))
                            {
                                break;
                            }
                        }
                    }
                }
                ObjectClass::Oven => {
                    for r in self.rooms_of(&[Kitchen, Dining, Living]) {
                        let o = m::oven(&mut self.rng);
                        if self.simple_wall(r, o, Label::Class(class), 30, 0.5).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::Sink => {
                    for r in self.rooms_of(&[Bathroom, Kitchen]) {
                        if self.bath_sink(r) {
                            break;
                        }
                    }
                }
                ObjectClass::Refrigerator => {
                    for r in self.rooms_of(&[Kitchen, Dining, Hall, Living]) {
                        let o = m::refrigerator(&mut self.rng);
                        if self.simple_wall(r, o, Label::Class(class), 30, 0.5).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::Clock => {
                    for r in self.rooms_of(&all) {
                        if self.clock(r, 30) {
                            break;
                        }
                    }
                }
                ObjectClass::Vase => {
                    if !self
                        .vase_on(None, &[S::Cabinet, S::Table, S::Coffee, S::Nightstand, S::Desk, S::Counter])
                    {
                        for r in self.rooms_of(&all) {
                            let o = m::vase(&mut self.rng, true);
                            let (lo, _) = o.bounds();
                            let o = o.transformed(&at(0.0, 0.0, -lo.z));
                            if self.simple_wall(r, o, Label::Class(class), 20, 0.7).is_some() {
                                break;
                            }
                        }
                    }
                }
            }
        }
    }
}
