//! The kitchen: the counter run of fridge, counters, sink and oven, the microwave, and what else
//! a kitchen holds.

use crate::RoomKind;
use crate::house::furnish::placer::{Placed, SurfaceKind, WALL_GAP_M, at, side_theta};
use crate::house::furnish::{Furnisher, Group, Label};
use crate::house::models::{self as m, Obj, PanelKind, u};
use tlo2m_core::ObjectClass;

impl Furnisher<'_> {
    pub(in crate::house::furnish) fn kitchen(&mut self, r: usize) {
        self.kitchen_run(r);
        if self.plan.dining_in == RoomKind::Kitchen {
            self.dining_set(r, 0);
        }
        if self.chance(0.4) {
            self.clock(r, 20);
        }
        if self.chance(0.35) {
            let o = m::washing_machine(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("washer"), 15, 0.3);
        }
        if self.chance(0.5) {
            let o = m::bin(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("bin"), 10, 0.5);
        }
        if self.chance(0.3) {
            self.plant(r, false, 10);
        }
    }

    /// The counter run: fridge, counters, sink and oven side by side against one wall, with the
    /// microwave on a counter and wall cabinets above.
    fn kitchen_run(&mut self, r: usize) {
        #[derive(Clone, Copy)]
        enum Module {
            Counter(f32),
            Sink,
            Oven,
            Fridge,
        }
        let body = m::furniture_body(&mut self.rng);
        let top_mat = m::tone(
            &mut self.rng,
            &[[60, 60, 62], [230, 225, 215], [150, 120, 90], [200, 200, 200], [30, 30, 35]],
            6,
        );
        let fridge_in = self.chance(0.8);
        let fridge_first = self.chance(0.5);
        let reverse = self.chance(0.5);
        let uppers = self.chance(0.75);
        let mut placed_run = None;
        for shrink in 0..4 {
            let a = if shrink == 0 { u(&mut self.rng, 0.6, 1.0) } else { 0.6 };
            let bw = if shrink == 0 { u(&mut self.rng, 0.3, 0.6) } else { 0.3 };
            let c = if shrink == 0 { u(&mut self.rng, 0.3, 0.8) } else { 0.3 };
            let mut mods = if shrink < 3 {
                vec![Module::Counter(a), Module::Sink, Module::Counter(bw), Module::Oven, Module::Counter(c)]
            } else {
                vec![Module::Counter(a), Module::Sink, Module::Oven]
            };
            if reverse {
                mods.reverse();
            }
            if fridge_in && shrink < 2 {
                if fridge_first { mods.insert(0, Module::Fridge) } else { mods.push(Module::Fridge) }
            }
            let widths: Vec<f32> = mods
                .iter()
                .map(|md| match md {
                    Module::Counter(w) => *w,
                    Module::Sink => 0.8,
                    Module::Oven => 0.6,
                    Module::Fridge => 0.74,
                })
                .collect();
            let total: f32 = widths.iter().sum();
            let mut group: Group = Vec::new();
            let mut centres = Vec::new();
            let mut x = -total / 2.0;
            for (md, w) in mods.iter().zip(&widths) {
                let xc = x + w / 2.0;
                centres.push((xc, *w, *md));
                let xf = at(xc, 0.0, 0.0);
                match md {
                    Module::Counter(w) => {
                        let mut o = m::cabinet(&mut self.rng, *w, m::COUNTER_H - 0.04, m::COUNTER_D, body);
                        o.cuboid(
                            top_mat,
                            [-w / 2.0, m::COUNTER_H - 0.04, 0.0],
                            [w / 2.0, m::COUNTER_H, m::COUNTER_D + 0.02],
                        );
                        group.push((o.transformed(&xf), Label::Clutter("counter")));
                    }
                    Module::Sink => {
                        let cab = m::cabinet(&mut self.rng, 0.8, m::COUNTER_H - 0.07, m::COUNTER_D, body);
                        group.push((cab.transformed(&xf), Label::Clutter("base_cabinet")));
                        let s = m::sink_top(&mut self.rng, 0.8, m::COUNTER_D + 0.02, true);
                        group.push((
                            s.transformed(&(xf * at(0.0, m::COUNTER_H - 0.07, 0.0))),
                            Label::Class(ObjectClass::Sink),
                        ));
                    }
                    Module::Oven => {
                        group.push((m::oven(&mut self.rng).transformed(&xf), Label::Class(ObjectClass::Oven)))
                    }
                    Module::Fridge => group.push((
                        m::refrigerator(&mut self.rng).transformed(&xf),
                        Label::Class(ObjectClass::Refrigerator),
                    )),
                }
                x += w;
            }
            let sides = self.shuffled_sides();
            if let Some(p) = self.try_wall(r, &group, &sides, 30, 0.0, WALL_GAP_M, 0.6) {
                placed_run = Some((p, centres));
                break;
            }
        }
        let theta_of = |p: &Placed| side_theta(p.side);
        match placed_run {
            Some((p, centres)) => {
                let theta = theta_of(&p);
                for &(xc, w, md) in &centres {
                    if let Module::Counter(_) = md {
                        let mut top = Obj::new();
                        top.cuboid(
                            m::solid([0, 0, 0]),
                            [-w / 2.0, m::COUNTER_H - 0.04, 0.0],
                            [w / 2.0, m::COUNTER_H, m::COUNTER_D],
                        );
                        let world = top.transformed(&(p.xf * at(xc, 0.0, 0.0)));
                        self.add_surface(r, &world, theta, SurfaceKind::Counter, 0.03);
                    }
                }
                if uppers {
                    let (h, y) = (0.7, 1.5 + 0.35);
                    for &(xc, w, md) in &centres {
                        let (kind, name) = match md {
                            Module::Counter(_) | Module::Sink => (PanelKind::UpperCabinet, "wall_cabinet"),
                            Module::Oven => (PanelKind::Hood, "cooker_hood"),
                            Module::Fridge => continue,
                        };
                        if y + h / 2.0 > self.plan.ceiling_m - 0.05 {
                            continue;
                        }
                        let o = m::panel(&mut self.rng, w, h, kind);
                        let xf = p.xf * at(xc, y, 0.0);
                        self.try_group(r, &Self::one(o.transformed(&xf), Label::Clutter(name)));
                    }
                }
            }
            None => {
                // No wall takes the whole run: the modules one by one.
                let mut cab = m::cabinet(&mut self.rng, 0.8, m::COUNTER_H - 0.07, m::COUNTER_D, body);
                let s = m::sink_top(&mut self.rng, 0.8, m::COUNTER_D + 0.02, true).transformed(&at(
                    0.0,
                    m::COUNTER_H - 0.07,
                    0.0,
                ));
                let sides = self.shuffled_sides();
                let g = vec![
                    (std::mem::take(&mut cab), Label::Clutter("base_cabinet")),
                    (s, Label::Class(ObjectClass::Sink)),
                ];
                self.try_wall(r, &g, &sides, 30, 0.0, WALL_GAP_M, 0.5);
                let o = m::oven(&mut self.rng);
                self.simple_wall(r, o, Label::Class(ObjectClass::Oven), 30, 0.5);
                self.cabinet_surface(r, 0.6, m::COUNTER_H, m::COUNTER_D, "counter", SurfaceKind::Counter, 20);
            }
        }
        if !fridge_in || self.counts[ObjectClass::Refrigerator.index()] == 0 {
            let o = m::refrigerator(&mut self.rng);
            self.simple_wall(r, o, Label::Class(ObjectClass::Refrigerator), 30, 0.6);
        }
        self.microwave(Some(r));
    }

    pub(super) fn microwave(&mut self, r: Option<usize>) -> bool {
        // Back to the wall: the surface's frame has its back at local z = 0.
        let kinds = [SurfaceKind::Counter, SurfaceKind::Cabinet, SurfaceKind::Table];
        self.small_object_on(r, &kinds, ObjectClass::Microwave, 10, true, m::microwave)
    }
}
