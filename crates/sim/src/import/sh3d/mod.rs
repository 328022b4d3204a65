//! Sweet Home 3D homes: the `Home.xml` format, read from a `.sh3d` archive, a bare `Home.xml`
//! file, or one of the nine example homes inside Sweet Home 3D's jar (`sh3d:NAME` scenes,
//! installed by `scripts/setup-sh3d.sh`).
//!
//! Frames: Sweet Home 3D's plan is in centimetres with X right and Y **down** the screen, and
//! elevations up; the home's own 3-D view maps plan (x, y) and elevation e to (x, e, y). This
//! importer does the same, in metres: `world = (x, e, y) / 100`, which is right-handed with Y up
//! (tlo2m-core's world frame), looks like the plan when seen from above with −Z up the screen,
//! and puts the chosen level's floor at y = 0 (elevations in the file are relative to their level).
//!
//! Mapping:
//! - **One level** at a time: by default the one whose rooms have the largest floor area, or the
//!   one named by [`Sh3dOptions::level`] (its `id` or `name`). A home without levels is one level.
//! - **Walls** (`<wall>`: `xStart yStart xEnd yEnd thickness`, optional `height` (else the
//!   home's `wallHeight`), `heightAtEnd`, `arcExtent`) become blocks of their thickness, an arc
//!   wall one block per [`ARC_STEP_RAD`] of arc. A straight wall joined to another at an end
//!   (`wallAtStart`/`wallAtEnd`) is lengthened there by half the other's thickness, which fills
//!   the outer corner that Sweet Home 3D mitres. Every door or window standing in a wall (its
//!   footprint overlaps the wall's and its width runs along it) cuts an opening from its
//!   elevation to its top; the wall's colour is its `leftSideColor`, else `rightSideColor`.
//! - **Doors** (`<doorOrWindow>` whose sill is below [`DOOR_SILL_MAX_CM`]) are open, as a robot
//!   finds the doors it passes: they get a floor patch in their opening, and their model without
//!   the parts that open, which Sweet Home 3D's models name `sweethome3d_opening_on_…` (leaves,
//!   sliding panels, with their handles) or `sweethome3d_window_pane_on_…` (glass leaves), so the
//!   frame stands in the wall and the doorway is clear; a door frame without leaves (`Door
//!   frame`) is kept whole. A door model without such parts is kept only if nothing of it stands
//!   in the middle of its opening (else it is a closed door whose leaf cannot be told from its
//!   frame, and is left out). **Windows** (higher sills: French windows and sliding windows
//!   standing on an upstand too) keep their whole models. All are structure.
//! - **Rooms** (`<room>` polygons of `<point x y>`) become floor triangles at y = 0 (unless
//!   `floorVisible='false'`) and ceilings at the level's height (unless `ceilingVisible='false'`),
//!   coloured by `floorColor`/`ceilingColor`. A room named as a space outside the home
//!   ([`OUTDOOR_ROOM_KEYWORDS`]: terrace, balcony, …) is also recorded in [`Scene::outdoor`]:
//!   walkable, but no episode starts or ends there.
//! - **Furniture** (`<pieceOfFurniture>`, `<light>`, `<doorOrWindow>`, inside `<furnitureGroup>`s
//!   too; `visible='false'` skipped): the OBJ `model` (an entry of the `.sh3d` archive, a file
//!   beside a bare `Home.xml`, or an entry of Sweet Home 3D's jar) turned by `modelRotation`,
//!   centred and scaled to `width × height × depth`, mirrored along its width if
//!   `modelMirrored`, tilted by `pitch` (about its width axis) and `roll` (about its depth axis),
//!   turned by `angle` (clockwise on the plan, as Sweet Home 3D draws it), and stood at `elevation`
//!   above (x, y). Colours: the piece's `color`, else its `<material name color>` overrides, else
//!   the model's `Kd`, else [`DEFAULT_COLOR`]. A piece whose model cannot be found or read is
//!   skipped with a warning in [`Sh3dImport::warnings`]; a malformed home (bad XML, a wall or
//!   piece without its coordinates or size) is an error naming the file and the line.
//! - **Classes** from the piece's name, else its `catalogId`, else its `category`, by
//!   [`CLASS_KEYWORDS`] ([`class_from_sh3d`]); everything else is unlabelled clutter.
//!
//! Textures are not read (their colour is what the file gives, or grey); baseboards, labels,
//! dimension lines, cameras, the compass and the ground are ignored.
//!
//! Here live the public API (options, results, the entry points) and the importer's constants;
//! beside it `xml` reads `Home.xml` and drives the import, `importer` holds its state, `walls`,
//! `rooms` and `furniture` add the walls (cut by their openings), the rooms' floors and ceilings
//! and the placed pieces, `models` finds and parses furniture models, and `keywords` reads
//! classes and outdoor rooms from names.
//!
//! [`DEFAULT_COLOR`]: super::DEFAULT_COLOR

mod furniture;
mod importer;
mod keywords;
mod models;
mod rooms;
#[cfg(test)]
mod tests;
mod walls;
mod xml;

use self::models::{ModelSource, open_jar};
use self::xml::import_xml;
use super::zipfile::ZipArchive;
use crate::error::{Result, SimError};
use crate::scene::Scene;
use std::cell::OnceCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

pub use self::keywords::{CLASS_KEYWORDS, OUTDOOR_ROOM_KEYWORDS, class_from_sh3d};

/// The nine example homes shipped inside Sweet Home 3D's jar (`sh3d:NAME`).
pub const EXAMPLE_HOMES: [&str; 9] = [
    "Studio",
    "1BedroomApartmentWithRoundWall",
    "2BedroomApartment",
    "2BedroomApartmentWithBowWindow",
    "2BedroomHouseWithBasement",
    "3BedroomApartment",
    "3BedroomHouseWithAttic",
    "3BedroomHouseWithMezzanine",
    "4BedroomHouse",
];

/// Environment variable that overrides where Sweet Home 3D is installed.
pub const SH3D_DIR_ENV: &str = "TLO2M_SH3D_DIR";
/// How to install Sweet Home 3D for the `sh3d:` scenes (and the tests that read them).
pub const SH3D_SETUP_HINT: &str = "`bash scripts/setup-sh3d.sh`, or `bash scripts/setup-sh3d.sh --extract DIR` \
     and `export TLO2M_SH3D_DIR=DIR/usr/share/sweethome3d`";
/// Where the Debian package `sweethome3d` installs it.
pub const DEFAULT_SH3D_DIR: &str = "/usr/share/sweethome3d";
/// The jar holding the example homes and the default furniture models.
const JAR_NAME: &str = "sweethome3d.jar";
/// Folder of the example homes inside the jar.
const EXAMPLES_IN_JAR: &str = "com/eteks/sweethome3d/io/resources/examples/";

/// Plan and model units per metre.
const CM_PER_M: f32 = 100.0;
/// Largest arc of one straight block of an arc wall, radians (5°: the gap this leaves on the
/// outside of a 20 cm wall is under 5 mm).
pub const ARC_STEP_RAD: f32 = 5.0 * std::f32::consts::PI / 180.0;
/// A door or window whose sill is lower than this (cm) is a door: its opening is walkable.
pub const DOOR_SILL_MAX_CM: f32 = 10.0;
/// Wall, ceiling and floor height when neither the wall, its level nor the home gives one (cm).
const DEFAULT_WALL_HEIGHT_CM: f32 = 250.0;
/// A door cuts a wall only if its width runs along it: |cos| of the angle between them at least
/// this (45°), so that a door in a perpendicular wall does not slot the end of this one.
const MIN_OPENING_ALIGNMENT: f32 = std::f32::consts::FRAC_1_SQRT_2;
/// Lengths below this (cm) are treated as zero (degenerate walls, slivers between openings).
const EPS_CM: f32 = 1e-3;

/// sRGB colours of surfaces the file leaves uncoloured.
const WALL_SRGB: [u8; 3] = [232, 228, 220];
const FLOOR_SRGB: [u8; 3] = [176, 150, 115];
const CEILING_SRGB: [u8; 3] = [245, 245, 242];

/// How to import a home.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Sh3dOptions {
    /// The level to import, by `id` or `name` (case-insensitive); `None`: the level with the
    /// largest floor area.
    pub level: Option<String>,
}

/// A home imported with what was left out.
#[derive(Clone, Debug)]
pub struct Sh3dImport {
    /// The scene.
    pub scene: Scene,
    /// The name of the level imported (`None` for a home without levels).
    pub level: Option<String>,
    /// Names of all the home's levels, in file order.
    pub levels: Vec<String>,
    /// Wall blocks added (a wall cut by openings or an arc wall adds several).
    pub walls: usize,
    /// Rooms whose floor was added.
    pub rooms: usize,
    /// Openings cut into walls by doors and windows.
    pub openings: usize,
    /// Pieces placed (furniture, lights, windows).
    pub pieces: usize,
    /// The level's rooms (every `<room>` with 3 points or more, floor shown or not), in file
    /// order.
    pub room_plans: Vec<Sh3dRoom>,
    /// Doorways: one per wall cut by a door (a sill below [`DOOR_SILL_MAX_CM`]).
    pub doorways: Vec<Sh3dDoorway>,
    /// One line per thing skipped (a piece whose model is missing, a degenerate room, …).
    pub warnings: Vec<String>,
}

/// A room of the home as drawn on the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Sh3dRoom {
    /// Its `name`, else `room N` (N: its index among the level's rooms).
    pub name: String,
    /// Its polygon in world (x, z), metres.
    pub polygon: Vec<[f32; 2]>,
    /// Whether its floor was added (`floorVisible` is not `false`).
    pub floor: bool,
}

impl Sh3dRoom {
    /// Whether world (x, z) lies inside the polygon (even-odd rule).
    pub fn contains(&self, x: f32, z: f32) -> bool {
        let n = self.polygon.len();
        let mut inside = false;
        for i in 0..n {
            let ([xa, za], [xb, zb]) = (self.polygon[i], self.polygon[(i + 1) % n]);
            if (za > z) != (zb > z) && x < xa + (z - za) * (xb - xa) / (zb - za) {
                inside = !inside;
            }
        }
        inside
    }
}

/// A door's opening in one wall.
#[derive(Clone, Debug, PartialEq)]
pub struct Sh3dDoorway {
    /// The door's name and index among the level's pieces (`Door #12`).
    pub door: String,
    /// Middle of the opening on the wall's centre line, world (x, z), metres.
    pub center: [f32; 2],
    /// Width of the opening along the wall, metres.
    pub width_m: f32,
    /// The two points [`DOORWAY_SIDE_M`] beyond the wall's faces, straight out of the middle of
    /// the opening: what the door leads between.
    pub sides: [[f32; 2]; 2],
}

/// How far beyond a wall's faces [`Sh3dDoorway::sides`] lie, metres.
pub const DOORWAY_SIDE_M: f32 = 0.3;

/// Loads a Sweet Home 3D home (`.sh3d` archive or `Home.xml`) with the default options; the
/// scene is named by the path.
///
/// ```no_run
/// let scene = tlo2m_sim::import::load_sh3d(std::path::Path::new("home.sh3d"))?;
/// println!("{} objects", scene.objects.len());
/// # Ok::<(), tlo2m_sim::SimError>(())
/// ```
pub fn load_sh3d(path: &Path) -> Result<Scene> {
    import_sh3d(path, &Sh3dOptions::default()).map(|i| i.scene)
}

/// Imports a Sweet Home 3D home from a `.sh3d` archive or a `Home.xml` file (any other name is
/// read as XML, unless it starts like a zip archive).
pub fn import_sh3d(path: &Path, options: &Sh3dOptions) -> Result<Sh3dImport> {
    let io = |source| SimError::Io { path: path.to_path_buf(), source };
    let bytes = tlo2m_sequence::read_input(path).map_err(io)?;
    let name = path.display().to_string();
    if bytes.starts_with(b"PK") {
        let archive = Rc::new(ZipArchive::from_bytes(path, bytes)?);
        let xml = archive.read("Home.xml")?.ok_or_else(|| SimError::Parse {
            path: path.to_path_buf(),
            message: "no Home.xml entry (homes saved before Sweet Home 3D 5.3 hold only a serialised Java `Home`, which is not read)".into(),
        })?;
        let models = ModelSource { archive: Some(archive), dir: None, jar: OnceCell::new() };
        import_xml(&name, path, &xml, models, options)
    } else {
        let dir = path.parent().map(Path::to_path_buf);
        let models = ModelSource { archive: None, dir, jar: OnceCell::new() };
        import_xml(&name, path, &bytes, models, options)
    }
}

/// Where Sweet Home 3D is installed: `$TLO2M_SH3D_DIR`, else `/usr/share/sweethome3d`.
pub fn sh3d_install_dir() -> PathBuf {
    std::env::var_os(SH3D_DIR_ENV).map_or_else(|| PathBuf::from(DEFAULT_SH3D_DIR), PathBuf::from)
}

/// Imports the example home `name` (one of [`EXAMPLE_HOMES`]) from the installed jar; the scene
/// is named `sh3d:NAME`.
pub fn import_example_home(name: &str, options: &Sh3dOptions) -> Result<Sh3dImport> {
    let scene_name = format!("sh3d:{name}");
    if !EXAMPLE_HOMES.contains(&name) {
        return Err(SimError::InvalidScene {
            scene: scene_name,
            message: format!(
                "not one of the Sweet Home 3D example homes ({})",
                EXAMPLE_HOMES.map(|h| format!("sh3d:{h}")).join(", ")
            ),
        });
    }
    let jar = Rc::new(open_jar()?);
    let entry = format!("{EXAMPLES_IN_JAR}{name}.xml");
    let xml = jar.read(&entry)?.ok_or_else(|| SimError::Parse {
        path: jar.path().to_path_buf(),
        message: format!("no entry {entry} (not the Sweet Home 3D 7 jar?)"),
    })?;
    let path = jar.path().join(&entry);
    let models = ModelSource { archive: None, dir: None, jar: OnceCell::from(Some(jar)) };
    import_xml(&scene_name, &path, &xml, models, options)
}
