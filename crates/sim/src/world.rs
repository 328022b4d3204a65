//! A loaded scene with what simulation needs of it: the BVH and the navigability grid.

use crate::bvh::Bvh;
use crate::error::Result;
use crate::nav_grid::{NavGrid, NavGridConfig};
use crate::scene::{ObjectKind, Scene};
use crate::scenes::load_scene;
use serde::Serialize;
use std::collections::BTreeMap;
use tlo2m_core::ObjectClass;

/// A scene ready to render and walk in.
pub struct World {
    /// The scene.
    pub scene: Scene,
    /// Its ray-casting structure.
    pub bvh: Bvh,
    /// Its navigability.
    pub nav: NavGrid,
    /// Its triangles' normals, which every renderer of the world shades with.
    normals: Vec<glam::Vec3>,
}

/// Summary of a scene (`tlo2m scene info`).
#[derive(Clone, Debug, Serialize)]
pub struct SceneInfo {
    /// Scene name.
    pub name: String,
    /// Lower corner of the bounds, metres.
    pub bounds_min: [f32; 3],
    /// Upper corner of the bounds, metres.
    pub bounds_max: [f32; 3],
    /// Number of triangles.
    pub triangles: usize,
    /// Number of objects.
    pub objects: usize,
    /// Number of objects of each class (every class listed, zeros included).
    pub objects_per_class: BTreeMap<String, usize>,
    /// Number of unlabelled furniture and clutter objects.
    pub clutter_objects: usize,
    /// Rooms by kind (procedural houses only).
    pub rooms: BTreeMap<String, usize>,
    /// Area where the agent's centre can be, in the main region, m².
    pub navigable_area_m2: f64,
    /// Separate regions where the agent could stand (1 = connected).
    pub free_components: usize,
    /// Areas of the free regions other than the navigable one (pockets the agent cannot reach:
    /// the inside of a closet, a balcony behind a window), largest first, m².
    pub other_free_regions_m2: Vec<f64>,
    /// Navigable area on outdoor floors (terraces, balconies: walkable, no episode starts or
    /// ends there), m².
    pub outdoor_navigable_m2: f64,
    /// Cell of the navigability grid, metres.
    pub nav_cell_m: f64,
    /// What the importer skipped or could not read ([`Scene::warnings`]).
    pub warnings: Vec<String>,
}

impl World {
    /// Loads a scene by name or path and prepares it.
    pub fn load(name: &str) -> Result<Self> {
        Self::from_scene(load_scene(name)?, NavGridConfig::default())
    }

    /// Prepares a scene.
    pub fn from_scene(scene: Scene, nav: NavGridConfig) -> Result<Self> {
        let bvh = Bvh::build(&scene);
        let nav = NavGrid::build(&scene, &bvh, nav)?;
        let normals = crate::render::face_normals(&scene);
        Ok(Self { scene, bvh, nav, normals })
    }

    /// The unit normal of each of the scene's triangles ([`crate::render::face_normals`]).
    pub fn face_normals(&self) -> &[glam::Vec3] {
        &self.normals
    }

    /// The scene's summary.
    pub fn info(&self) -> SceneInfo {
        let s = &self.scene;
        let (lo, hi) = s.bounds();
        let mut per_class: BTreeMap<String, usize> =
            ObjectClass::ALL.iter().map(|c| (c.name().to_string(), 0)).collect();
        let mut clutter = 0;
        for o in &s.objects {
            match o.class {
                Some(c) => *per_class.entry(c.name().to_string()).or_default() += 1,
                None if o.kind != ObjectKind::Structure => clutter += 1,
                None => {}
            }
        }
        let mut rooms = BTreeMap::new();
        for r in &s.rooms {
            *rooms.entry(r.kind.name().to_string()).or_default() += 1;
        }
        SceneInfo {
            name: s.name.clone(),
            bounds_min: lo.to_array(),
            bounds_max: hi.to_array(),
            triangles: s.triangles.len(),
            objects: s.objects.len(),
            objects_per_class: per_class,
            clutter_objects: clutter,
            rooms,
            navigable_area_m2: self.nav.navigable_area_m2(),
            free_components: self.nav.free_component_count(),
            other_free_regions_m2: {
                let main = self.nav.main_component();
                let mut other: Vec<f64> = (self.nav.component_areas_m2().into_iter().enumerate())
                    .filter(|&(k, _)| k != main)
                    .map(|(_, a)| (a * 1e4).round() / 1e4)
                    .collect();
                other.sort_by(|a, b| b.total_cmp(a));
                other
            },
            outdoor_navigable_m2: (self.nav.outdoor_area_m2() * 1e4).round() / 1e4,
            nav_cell_m: self.nav.spec().cell_m,
            warnings: s.warnings.clone(),
        }
    }
}
