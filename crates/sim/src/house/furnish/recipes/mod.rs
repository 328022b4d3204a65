//! The room recipes: what each kind of room holds, one file per room kind, and the pieces they
//! share (windows, pictures, clocks, plants, cabinets whose tops become surfaces, small things on
//! surfaces).

mod bathroom;
mod bedroom;
mod dining;
mod hall;
mod kitchen;
mod living;
mod missing;

use super::placer::{Placed, Surface, SurfaceKind, WALL_GAP_M, at, side_range, side_theta};
use super::{Furnisher, Label};
use crate::RoomKind;
use crate::house::models::{self as m, Obj, PanelKind, u};
use tlo2m_core::{ObjectClass, Rng};

impl Furnisher<'_> {
    fn chance(&mut self, p: f64) -> bool {
        self.rng.chance(p)
    }

    pub(super) fn windows(&mut self, r: usize) {
        let kind = self.rooms[r].kind;
        for side in 0..4 {
            if !self.rooms[r].exterior[side] {
                continue;
            }
            let (a0, a1) = side_range(&self.rooms[r].rect, side);
            let len = a1 - a0;
            let n = match kind {
                RoomKind::Hall => usize::from(self.chance(0.3)),
                _ => 1 + usize::from(len > 3.5 && self.chance(0.5)),
            };
            for _ in 0..n {
                let (w, sill, h) = if kind == RoomKind::Bathroom {
                    (u(&mut self.rng, 0.5, 0.8), 1.35, 0.6)
                } else {
                    let top = (self.plan.ceiling_m - 0.3).min(2.15);
                    (u(&mut self.rng, 0.8, 1.5), 0.95, top - 0.95)
                };
                if w > len - 0.6 {
                    continue;
                }
                let o = m::window(&mut self.rng, w, h);
                self.try_wall(r, &Self::one(o, Label::Structure("window")), &[side], 8, sill, 0.0, 0.0);
            }
        }
    }

    fn pictures(&mut self, r: usize, n: usize) {
        for _ in 0..n {
            let (w, h) = (u(&mut self.rng, 0.3, 0.9), u(&mut self.rng, 0.3, 0.7));
            let y = u(&mut self.rng, 1.35, 1.65);
            if y + h / 2.0 > self.plan.ceiling_m - 0.2 {
                continue;
            }
            let o = m::panel(&mut self.rng, w, h, PanelKind::Picture);
            let sides = self.shuffled_sides();
            self.try_wall(r, &Self::one(o, Label::Clutter("picture")), &sides, 10, y, 0.0, 0.0);
        }
    }

    fn clock(&mut self, r: usize, tries: usize) -> bool {
        let o = m::clock(&mut self.rng);
        let y = u(&mut self.rng, 1.75, 2.0).min(self.plan.ceiling_m - 0.4);
        let sides = self.shuffled_sides();
        self.try_wall(r, &Self::one(o, Label::Class(ObjectClass::Clock)), &sides, tries, y, 0.0, 0.0)
            .is_some()
    }

    fn plant(&mut self, r: usize, tall: bool, tries: usize) -> bool {
        let o = m::potted_plant(&mut self.rng, tall);
        // Local frame of the pot is centred; stand it off the wall by its radius.
        let (lo, _) = o.bounds();
        let o = o.transformed(&at(0.0, 0.0, -lo.z));
        let sides = self.shuffled_sides();
        self.try_wall(
            r,
            &Self::one(o, Label::Class(ObjectClass::PottedPlant)),
            &sides,
            tries,
            0.0,
            WALL_GAP_M,
            0.7,
        )
        .is_some()
    }

    fn simple_wall(&mut self, r: usize, o: Obj, label: Label, tries: usize, corner: f64) -> Option<Placed> {
        let sides = self.shuffled_sides();
        self.try_wall(r, &Self::one(o, label), &sides, tries, 0.0, WALL_GAP_M, corner)
    }

    /// A cabinet of the given size against a wall; its top becomes a surface.
    #[allow(clippy::too_many_arguments)]
    fn cabinet_surface(
        &mut self,
        r: usize,
        w: f32,
        h: f32,
        d: f32,
        name: &'static str,
        kind: SurfaceKind,
        tries: usize,
    ) -> bool {
        let body = m::furniture_body(&mut self.rng);
        let o = m::cabinet(&mut self.rng, w, h, d, body);
        match self.simple_wall(r, o.clone(), Label::Clutter(name), tries, 0.3) {
            Some(p) => {
                self.add_surface(r, &o.transformed(&p.xf), side_theta(p.side), kind, 0.03);
                true
            }
            None => false,
        }
    }

    /// A vase on a surface of room `r` (any room when `r` is `None`), preferring `kinds` in order.
    fn vase_on(&mut self, r: Option<usize>, kinds: &[SurfaceKind]) -> bool {
        self.small_object_on(r, kinds, ObjectClass::Vase, 8, false, |rng| m::vase(rng, false))
    }

    /// Places an object of `class` made by `make` (a fresh one per surface tried) on a surface of
    /// room `r` (any room for `None`), trying the surface kinds in order, `tries` placements per
    /// surface; `back_to_wall` centres the object's depth on the surface's back edge (local z = 0).
    fn small_object_on(
        &mut self,
        r: Option<usize>,
        kinds: &[SurfaceKind],
        class: ObjectClass,
        tries: usize,
        back_to_wall: bool,
        make: impl Fn(&mut Rng) -> Obj,
    ) -> bool {
        for &k in kinds {
            let cands: Vec<Surface> = self
                .surfaces
                .iter()
                .filter(|s| s.kind == k && r.is_none_or(|r| s.room == r))
                .copied()
                .collect();
            for s in cands {
                let mut o = make(&mut self.rng);
                if back_to_wall {
                    let (lo, hi) = o.bounds();
                    o = o.transformed(&at(0.0, 0.0, -(lo.z + hi.z) / 2.0));
                }
                if self.try_on(&Self::one(o, Label::Class(class)), &s, tries).is_some() {
                    return true;
                }
            }
        }
        false
    }
}
