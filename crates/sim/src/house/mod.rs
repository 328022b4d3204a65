//! Procedural furnished houses, deterministic from a seed: the 20 training and 12 test scenes of
//! docs/protocol.md ("Scenes").
//!
//! A house is built in three steps that know little of each other: `plan` draws the floor plan
//! (rooms as rectangles, doors and open-plan openings) with no geometry; `structure` turns it into
//! walls, floors, ceilings, door frames and baseboards; `furnish` places furniture of all 14
//! classes and unlabelled clutter room by room, checking every placement against a grid of where
//! the agent can stand so that the house stays one connected walkable region. `models` builds the
//! pieces from boxes, frustums and ellipsoids.
//!
//! World frame: metres, Y up, the floor's top at y = 0, X and Z horizontal; the footprint spans
//! `[0, size]` in X and Z between the inner faces of the exterior walls.
//!
//! ```
//! use tlo2m_sim::house::{house, train_seed};
//! let scene = house(train_seed(0), "house:train/0").unwrap();
//! assert!(scene.rooms.len() >= 5);
//! assert!(scene.triangles.len() < 25_000);
//! ```

mod furnish;
mod models;
mod plan;
mod structure;

use crate::{Result, Room, Scene, SceneBuilder, SimError};
use serde::{Deserialize, Serialize};
use tlo2m_core::{ObjectClass, Rng};

/// Number of training houses (docs/protocol.md, "Scenes": 20, after the paper's 20 Gibson training houses).
pub const TRAIN_HOUSES: usize = 20;
/// Number of test houses (docs/protocol.md, "Scenes": 12). Nothing is ever tuned on them.
pub const TEST_HOUSES: usize = 12;

/// Seed of training house `i`: `0x7_0000 + i`.
pub fn train_seed(i: usize) -> u64 {
    0x7_0000 + i as u64
}

/// Seed of test house `i`: `0x7E57_0000 + i`, far from every training seed.
pub fn test_seed(i: usize) -> u64 {
    0x7E57_0000 + i as u64
}

/// Parameters of the house generator. The defaults are the benchmark's houses; change them only
/// for experiments of your own, as every change changes the houses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HouseConfig {
    /// Smallest footprint (X × Z between the exterior walls), m². Default 85.
    pub min_footprint_m2: f32,
    /// Largest footprint, m². Default 165.
    pub max_footprint_m2: f32,
    /// Lowest ceiling, metres. Default 2.5.
    pub ceiling_min_m: f32,
    /// Highest ceiling, metres. Default 2.8.
    pub ceiling_max_m: f32,
    /// Interior wall thickness, metres. Default 0.12.
    pub interior_wall_m: f32,
    /// Exterior wall thickness, metres. Default 0.15.
    pub exterior_wall_m: f32,
    /// Narrowest door opening, metres (clear of an open leaf). Default 0.9.
    pub door_width_min_m: f32,
    /// Widest door opening, metres. Default 1.1.
    pub door_width_max_m: f32,
    /// Height of door openings (underside of the lintel), metres. Default 2.05.
    pub door_height_m: f32,
    /// Depth of the approach kept free of furniture on both sides of every door, metres. Default 1.0.
    pub door_clearance_m: f32,
    /// Open door leaves in some doorways. Default true.
    pub door_leaves: bool,
    /// Radius of the agent's cylinder, metres (docs/protocol.md, "Agent and actions"). Default 0.18.
    pub agent_radius_m: f32,
    /// Height of the agent, the top of the obstacle band, metres
    /// (docs/protocol.md, "Agent and actions"). Default 0.88.
    pub agent_height_m: f32,
    /// Narrowest passage kept between the doors of a room, metres. Default 0.6.
    pub min_passage_m: f32,
    /// Share of a room's empty walkable floor that furniture must leave walkable. Default 0.3.
    pub min_free_fraction: f32,
    /// Whole-house attempts (each with a fresh stream of the seed) before giving up. Default 16.
    pub max_attempts: u32,
}

impl Default for HouseConfig {
    fn default() -> Self {
        Self {
            min_footprint_m2: 85.0,
            max_footprint_m2: 165.0,
            ceiling_min_m: 2.5,
            ceiling_max_m: 2.8,
            interior_wall_m: 0.12,
            exterior_wall_m: 0.15,
            door_width_min_m: 0.9,
            door_width_max_m: 1.1,
            door_height_m: 2.05,
            door_clearance_m: 1.0,
            door_leaves: true,
            agent_radius_m: 0.18,
            agent_height_m: 0.88,
            min_passage_m: 0.6,
            min_free_fraction: 0.3,
            max_attempts: 16,
        }
    }
}

impl HouseConfig {
    fn validate(&self, name: &str) -> Result<()> {
        let bad = |message: String| Err(SimError::InvalidScene { scene: name.to_string(), message });
        let finite = [
            self.min_footprint_m2,
            self.max_footprint_m2,
            self.ceiling_min_m,
            self.ceiling_max_m,
            self.interior_wall_m,
            self.exterior_wall_m,
            self.door_width_min_m,
            self.door_width_max_m,
            self.door_height_m,
            self.door_clearance_m,
            self.agent_radius_m,
            self.agent_height_m,
            self.min_passage_m,
            self.min_free_fraction,
        ];
        if finite.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return bad("house config: every length and area must be finite and non-negative".into());
        }
        if self.min_footprint_m2 > self.max_footprint_m2 || self.max_footprint_m2 < 40.0 {
            return bad(format!(
                "house config: footprint range [{}, {}] m² is empty or too small for five rooms",
                self.min_footprint_m2, self.max_footprint_m2
            ));
        }
        if self.door_width_min_m < 2.0 * self.agent_radius_m || self.door_width_min_m > self.door_width_max_m
        {
            return bad(format!(
                "house config: door widths [{}, {}] m must be ordered and let the agent (radius {} m) through",
                self.door_width_min_m, self.door_width_max_m, self.agent_radius_m
            ));
        }
        if self.ceiling_min_m > self.ceiling_max_m || self.ceiling_min_m < self.door_height_m + 0.2 {
            return bad(format!(
                "house config: ceiling [{}, {}] m must be ordered and above the doors ({} m)",
                self.ceiling_min_m, self.ceiling_max_m, self.door_height_m
            ));
        }
        if !(0.05..=0.3).contains(&self.interior_wall_m) || self.exterior_wall_m < 0.05 {
            return bad("house config: walls must be 0.05–0.3 m thick".into());
        }
        Ok(())
    }
}

/// A passage between two rooms of a generated house.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Doorway {
    /// The two rooms, as indices into [`Scene::rooms`].
    pub rooms: [usize; 2],
    /// Centre of the opening on the wall's centre line, world (x, z), metres.
    pub center: [f32; 2],
    /// Clear width of the opening (less an open leaf standing in it), metres.
    pub width_m: f32,
    /// The wall runs along X (so the doorway is crossed along Z); otherwise along Z.
    pub along_x: bool,
    /// A wide open-plan opening rather than a framed door.
    pub open_plan: bool,
}

/// A generated house: the scene and where its doorways are.
#[derive(Clone, Debug)]
pub struct House {
    /// The scene (its rooms recorded in [`Scene::rooms`]).
    pub scene: Scene,
    /// Every opening between two rooms.
    pub doorways: Vec<Doorway>,
}

/// The house of `seed` with the default configuration, named `name`.
pub fn house(seed: u64, name: &str) -> Result<Scene> {
    generate_house(seed, name, &HouseConfig::default())
}

/// The house of `seed` under `config`, named `name`. Same seed and config, same scene.
pub fn generate_house(seed: u64, name: &str, config: &HouseConfig) -> Result<Scene> {
    generate_house_with_doors(seed, name, config).map(|h| h.scene)
}

/// As [`generate_house`], also returning the doorways.
pub fn generate_house_with_doors(seed: u64, name: &str, config: &HouseConfig) -> Result<House> {
    config.validate(name)?;
    let mut why = Rejection::NoAttempt;
    for attempt in 0..config.max_attempts.max(1) {
        let rng = Rng::derived(seed, attempt as u64);
        match attempt_house(rng, name, config)? {
            Ok(house) => return Ok(house),
            Err(reason) => why = reason,
        }
    }
    Err(SimError::InvalidScene {
        scene: name.to_string(),
        message: format!("no house for seed {seed:#x} after {} attempts: {why}", config.max_attempts.max(1)),
    })
}

/// Why one stream of a seed gave no acceptable house (the next attempt draws another).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Rejection {
    /// No attempt was made (`max_attempts` 0 is taken as 1, so this is never the last word).
    NoAttempt,
    /// No floor plan fits the configured footprint.
    NoPlan,
    /// A door leaves a bare room's wall off a pocket: the room is not walkable.
    PocketedRoom,
    /// No room took an object of this class.
    MissingClass(ObjectClass),
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rejection::NoAttempt => write!(f, "no attempt made"),
            Rejection::NoPlan => write!(f, "no floor plan fits the configured footprint"),
            Rejection::PocketedRoom => {
                write!(f, "a bare room is not walkable (door leaves wall off a pocket)")
            }
            Rejection::MissingClass(c) => write!(f, "no room took a {c}"),
        }
    }
}

/// One try: `Ok(Err(why))` when this stream of the seed gave no acceptable house.
fn attempt_house(
    mut rng: Rng,
    name: &str,
    cfg: &HouseConfig,
) -> Result<std::result::Result<House, Rejection>> {
    let Some(plan) = plan::make_plan(&mut rng, cfg) else {
        return Ok(Err(Rejection::NoPlan));
    };
    let mut b = SceneBuilder::new(name);
    let mut mats = models::Mats::default();
    structure::build_structure(&mut b, &mut mats, &mut rng, &plan, cfg);
    for r in &plan.rooms {
        b.room(Room { kind: r.kind, min: r.clear.lo.to_array(), max: r.clear.hi.to_array() });
    }
    let furnish_rng = Rng::derived(rng.next_u64(), 1);
    let mut f = furnish::Furnisher::new(b, mats, furnish_rng, cfg, &plan);
    if !f.bare_rooms_walkable() {
        return Ok(Err(Rejection::PocketedRoom));
    }
    f.furnish();
    let counts = f.class_counts();
    if let Some(c) = ObjectClass::ALL.iter().find(|c| counts[c.index()] == 0) {
        return Ok(Err(Rejection::MissingClass(*c)));
    }
    let doorways = plan
        .openings
        .iter()
        .map(|op| {
            let mid = plan::compose((op.s0 + op.s1) * 0.5, op.c, op.along_x);
            Doorway {
                rooms: op.rooms,
                center: mid.to_array(),
                width_m: op.clear_width(),
                along_x: op.along_x,
                open_plan: op.kind == plan::OpeningKind::Open,
            }
        })
        .collect();
    let scene = f.b.build()?;
    Ok(Ok(House { scene, doorways }))
}

#[cfg(test)]
mod tests;
