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

use super::obj::{ObjPart, obj_parts};
use super::polygon::{polygon_area, triangulate};
use super::zipfile::ZipArchive;
use super::{DEFAULT_COLOR, solid_material};
use crate::error::{Result, SimError};
use crate::scene::{Material, MaterialId, ObjectKind, Scene, SceneBuilder, Texture, srgb_to_linear};
use glam::{Affine3A, Mat3, Vec2, Vec3};
use roxmltree::{Document, Node};
use std::cell::OnceCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use tlo2m_core::ObjectClass;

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

/// Words that make a room a space outside the home (lower-cased name contains one): its floor is
/// walkable but no episode starts or ends on it ([`Scene::outdoor`]), as episodes in the paper's
/// Gibson scans are indoors. `ceilingVisible='false'` does not decide it: the examples also hide
/// the ceilings of double-height living rooms, halls and attics.
pub const OUTDOOR_ROOM_KEYWORDS: &[&str] =
    &["terrace", "balcony", "patio", "porch", "veranda", "deck", "garden", "yard", "roof"];

/// Class keywords, matched in order against a piece's name, then its catalogue id, then its
/// category, each lower-cased with everything but letters and digits removed (`Fridge & Freezer`
/// → `fridgefreezer`, `eTeks#bedsideTable` → `eteksbedsidetable`). The first keyword contained
/// in the text decides; a keyword mapped to `None` stops the search with no class, so that
/// `bedside table`, `TV unit` or `coffee table` are not a bed, a TV or a dining table. A text
/// with no keyword passes the decision to the next text; none at all means clutter.
pub const CLASS_KEYWORDS: &[(&str, Option<ObjectClass>)] = &[
    // Things whose names contain a class keyword but are not of the class.
    ("bedside", None),
    ("nightstand", None),
    ("bedroom", None),
    ("bedspread", None),
    ("tvunit", None),
    ("tvstand", None),
    ("tvtable", None),
    ("tvcabinet", None),
    ("coffeetable", None),
    ("sidetable", None),
    ("dressingtable", None),
    ("worktable", None),
    ("tabletennis", None),
    ("tablelamp", None),
    ("pingpong", None),
    ("vegetable", None),
    ("chairlift", None),
    ("sofabed", Some(ObjectClass::Couch)),
    ("flowerpot", Some(ObjectClass::PottedPlant)),
    // The 14 classes.
    ("armchair", Some(ObjectClass::Chair)),
    ("chair", Some(ObjectClass::Chair)),
    ("stool", Some(ObjectClass::Chair)),
    ("sofa", Some(ObjectClass::Couch)),
    ("couch", Some(ObjectClass::Couch)),
    ("settee", Some(ObjectClass::Couch)),
    ("plant", Some(ObjectClass::PottedPlant)),
    ("bed", Some(ObjectClass::Bed)),
    ("table", Some(ObjectClass::DiningTable)),
    ("toilet", Some(ObjectClass::Toilet)),
    ("wc", Some(ObjectClass::Toilet)),
    ("television", Some(ObjectClass::Tv)),
    ("tv", Some(ObjectClass::Tv)),
    ("laptop", Some(ObjectClass::Laptop)),
    ("microwave", Some(ObjectClass::Microwave)),
    ("oven", Some(ObjectClass::Oven)),
    ("cooker", Some(ObjectClass::Oven)),
    ("stove", Some(ObjectClass::Oven)),
    ("washbasin", Some(ObjectClass::Sink)),
    ("sink", Some(ObjectClass::Sink)),
    ("refrigerator", Some(ObjectClass::Refrigerator)),
    ("fridge", Some(ObjectClass::Refrigerator)),
    ("freezer", Some(ObjectClass::Refrigerator)),
    ("clock", Some(ObjectClass::Clock)),
    ("vase", Some(ObjectClass::Vase)),
    // Sweet Home 3D's "Flowers" are a bouquet in a vase.
    ("flower", Some(ObjectClass::Vase)),
];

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
    let bytes = std::fs::read(path).map_err(io)?;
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

/// Opens Sweet Home 3D's jar, or says how to install it.
fn open_jar() -> Result<ZipArchive> {
    let dir = sh3d_install_dir();
    let path = dir.join(JAR_NAME);
    if !path.is_file() {
        return Err(SimError::InvalidScene {
            scene: "sh3d".into(),
            message: format!(
                "Sweet Home 3D is not installed ({} not found): run scripts/setup-sh3d.sh, or set {SH3D_DIR_ENV} to its folder",
                path.display()
            ),
        });
    }
    ZipArchive::open(&path)
}

/// The class of a piece by [`CLASS_KEYWORDS`]: its name decides, else its catalogue id, else
/// its category.
pub fn class_from_sh3d(name: &str, catalog_id: Option<&str>, category: Option<&str>) -> Option<ObjectClass> {
    for text in [Some(name), catalog_id, category].into_iter().flatten() {
        let norm: String =
            text.chars().filter(|c| c.is_alphanumeric()).flat_map(char::to_lowercase).collect();
        if let Some((_, class)) = CLASS_KEYWORDS.iter().find(|(k, _)| norm.contains(k)) {
            return *class;
        }
    }
    None
}

/// Where models are looked up, in order: the home's archive, the folder of a bare `Home.xml`,
/// Sweet Home 3D's jar (opened on first need).
struct ModelSource {
    archive: Option<Rc<ZipArchive>>,
    dir: Option<PathBuf>,
    /// Sweet Home 3D's jar once looked for (`None` inside: not installed).
    jar: OnceCell<Option<Rc<ZipArchive>>>,
}

impl ModelSource {
    /// The bytes of a model entry (`Ok(None)`: found nowhere).
    fn read(&self, entry: &str) -> Result<Option<Vec<u8>>> {
        if let Some(archive) = &self.archive
            && let Some(b) = archive.read(entry)?
        {
            return Ok(Some(b));
        }
        if let Some(dir) = &self.dir {
            let p = dir.join(entry);
            if p.is_file() {
                return std::fs::read(&p).map(Some).map_err(|source| SimError::Io { path: p, source });
            }
        }
        match self.jar.get_or_init(|| open_jar().ok().map(Rc::new)) {
            Some(jar) => jar.read(entry),
            None => Ok(None),
        }
    }
}

/// A model entry name from a `model` attribute: the part after `!/` of a `jar:` URL, without a
/// leading `/`.
fn model_entry(model: &str) -> &str {
    let inner = model.rsplit_once("!/").map_or(model, |(_, e)| e);
    inner.trim_start_matches('/')
}

/// A parsed model (its parts in the model's own frame).
type Model = Rc<Vec<ObjPart>>;

/// An element's line, for messages.
fn line_of(doc: &Document, node: Node) -> u32 {
    doc.text_pos_at(node.range().start).row
}

/// Whether an OBJ group is a part of a door or window that opens: Sweet Home 3D names leaves,
/// panes and sliding panels `sweethome3d_opening_on_hinge_N…`, `sweethome3d_window_pane_on_hinge_N…`,
/// `sweethome3d_opening_on_slide_N…` or `sweethome3d_window_pane_on_slide_N…` (the frame, hinges
/// and rails keep other names).
fn is_moving_part(group: &str) -> bool {
    let g = group.to_ascii_lowercase();
    g.starts_with("sweethome3d_opening_on_") || g.starts_with("sweethome3d_window_pane_on_")
}

/// Whether a world point (metres) lies in the middle of a door's opening: within a quarter of
/// its width of its centre along it, within half its depth across, and between a quarter and
/// three quarters of its height; where a frame has nothing and a closed leaf has everything.
fn in_door_middle(p: Vec3, center: Vec2, angle: f32, size: Vec3, elevation: f32) -> bool {
    let rel = Vec2::new(p.x, p.z) * CM_PER_M - center;
    let along = Vec2::from_angle(angle);
    let (s, d) = (rel.dot(along), rel.dot(along.perp()));
    let h = p.y * CM_PER_M - elevation;
    s.abs() <= size.x / 4.0 && d.abs() <= size.z / 2.0 && h >= size.y / 4.0 && h <= 0.75 * size.y
}

/// Attribute readers that name the file, line and element of a missing or malformed value.
struct Attrs<'a, 'input> {
    doc: &'a Document<'input>,
    path: &'a Path,
}

impl Attrs<'_, '_> {
    fn error(&self, node: Node, message: String) -> SimError {
        SimError::Parse {
            path: self.path.to_path_buf(),
            message: format!("line {}: <{}>: {message}", line_of(self.doc, node), node.tag_name().name()),
        }
    }

    fn opt_f32(&self, node: Node, name: &str) -> Result<Option<f32>> {
        match node.attribute(name) {
            None => Ok(None),
            Some(v) => match v.trim().parse::<f32>() {
                Ok(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(self.error(node, format!("attribute {name}={v:?} is not a finite number"))),
            },
        }
    }

    fn f32(&self, node: Node, name: &str) -> Result<f32> {
        self.opt_f32(node, name)?
            .ok_or_else(|| self.error(node, format!("missing required attribute {name}")))
    }

    fn flag(node: Node, name: &str, default: bool) -> bool {
        node.attribute(name).map_or(default, |v| v == "true")
    }

    /// An `AARRGGBB` (or `RRGGBB`) hex colour as linear RGB; alpha is ignored.
    fn color(&self, node: Node, name: &str) -> Result<Option<[f32; 3]>> {
        let Some(v) = node.attribute(name) else { return Ok(None) };
        let rgb = u32::from_str_radix(v.trim(), 16)
            .map_err(|_| self.error(node, format!("attribute {name}={v:?} is not a hex colour")))?;
        Ok(Some(srgb_to_linear([(rgb >> 16) as u8, (rgb >> 8) as u8, rgb as u8])))
    }
}

/// A level of the home.
struct Level {
    id: String,
    name: String,
    height_cm: Option<f32>,
}

/// A wall segment in the plan (an arc wall gives several), cm.
struct WallSegment {
    id: String,
    start: Vec2,
    end: Vec2,
    /// Lengthening past `start` and `end` (joins), cm.
    extend: [f32; 2],
    thickness: f32,
    /// Height at `start` and at `end`, cm.
    height: [f32; 2],
    color: Option<[f32; 3]>,
}

/// A door or window footprint in the plan, cm.
struct Opening {
    /// `Name #index` of the piece.
    label: String,
    center: Vec2,
    angle: f32,
    width: f32,
    depth: f32,
    bottom: f32,
    top: f32,
}

/// The importer's state while one home is read.
struct Importer<'a, 'input> {
    attrs: Attrs<'a, 'input>,
    builder: SceneBuilder,
    materials: HashMap<[u32; 3], MaterialId>,
    models: ModelSource,
    model_cache: HashMap<String, std::result::Result<Model, String>>,
    warnings: Vec<String>,
    pieces: usize,
    doorways: Vec<Sh3dDoorway>,
}

fn import_xml(
    scene_name: &str,
    path: &Path,
    xml: &[u8],
    models: ModelSource,
    options: &Sh3dOptions,
) -> Result<Sh3dImport> {
    let parse = |message: String| SimError::Parse { path: path.to_path_buf(), message };
    let text = std::str::from_utf8(xml).map_err(|e| parse(format!("Home.xml is not UTF-8: {e}")))?;
    let opts = roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() };
    let doc = Document::parse_with_options(text, opts).map_err(|e| parse(format!("not valid XML: {e}")))?;
    let home = doc.root_element();
    if home.tag_name().name() != "home" {
        return Err(parse(format!("the root element is <{}>, not <home>", home.tag_name().name())));
    }
    let attrs = Attrs { doc: &doc, path };
    let home_wall_height = attrs.opt_f32(home, "wallHeight")?;

    // Levels, and which one to import.
    let mut levels = Vec::new();
    for node in home.children().filter(|n| n.has_tag_name("level")) {
        let id =
            node.attribute("id").ok_or_else(|| attrs.error(node, "missing required attribute id".into()))?;
        levels.push(Level {
            id: id.to_string(),
            name: node.attribute("name").unwrap_or(id).to_string(),
            height_cm: attrs.opt_f32(node, "height")?,
        });
    }
    let level_names: Vec<String> = levels.iter().map(|l| l.name.clone()).collect();
    let chosen: Option<&Level> = match &options.level {
        Some(want) => Some(
            levels
                .iter()
                .find(|l| l.id.eq_ignore_ascii_case(want) || l.name.eq_ignore_ascii_case(want))
                .ok_or_else(|| parse(format!("no level {want:?} (levels: {})", level_names.join(", "))))?,
        ),
        None if levels.is_empty() => None,
        None => {
            let mut area: HashMap<&str, f32> = HashMap::new();
            for room in home.children().filter(|n| n.has_tag_name("room")) {
                let points = room_points(&attrs, room)?;
                *area.entry(room.attribute("level").unwrap_or("")).or_default() +=
                    polygon_area(&points).abs();
            }
            // The first of equal areas (file order), so that the choice is deterministic.
            let mut best = &levels[0];
            for l in &levels[1..] {
                if area.get(l.id.as_str()).copied().unwrap_or(0.0)
                    > area.get(best.id.as_str()).copied().unwrap_or(0.0)
                {
                    best = l;
                }
            }
            Some(best)
        }
    };
    let on_level = |node: Node, inherited: Option<&str>| match chosen {
        None => true,
        Some(l) => node.attribute("level").or(inherited) == Some(l.id.as_str()),
    };
    let ceiling_cm = chosen.and_then(|l| l.height_cm).or(home_wall_height).unwrap_or(DEFAULT_WALL_HEIGHT_CM);
    let default_wall_height =
        home_wall_height.or(chosen.and_then(|l| l.height_cm)).unwrap_or(DEFAULT_WALL_HEIGHT_CM);

    let mut imp = Importer {
        attrs,
        builder: SceneBuilder::new(scene_name),
        materials: HashMap::new(),
        models,
        model_cache: HashMap::new(),
        warnings: Vec::new(),
        pieces: 0,
        doorways: Vec::new(),
    };

    // Openings first: walls need them.
    let mut openings = Vec::new();
    let mut pieces = Vec::new();
    collect_pieces(home, None, &on_level, &mut pieces);
    for (i, &(node, _)) in pieces.iter().enumerate() {
        if node.has_tag_name("doorOrWindow") {
            let (center, angle, size, bottom) = imp.placement(node)?;
            openings.push(Opening {
                label: format!("{} #{i}", node.attribute("name").unwrap_or("piece")),
                center,
                angle,
                width: size.x,
                depth: size.z,
                bottom,
                top: bottom + size.y,
            });
        }
    }

    // Walls.
    let wall_nodes: Vec<Node> =
        home.children().filter(|n| n.has_tag_name("wall") && on_level(*n, None)).collect();
    let thickness_by_id: HashMap<&str, f32> = wall_nodes
        .iter()
        .filter_map(|n| Some((n.attribute("id")?, n.attribute("thickness")?.parse::<f32>().ok()?)))
        .collect();
    let mut wall_blocks = 0;
    let mut openings_cut = 0;
    for (i, &node) in wall_nodes.iter().enumerate() {
        let segments = imp.wall_segments(node, i, default_wall_height, &thickness_by_id)?;
        for seg in &segments {
            let (blocks, cut) = imp.add_wall(seg, &openings);
            wall_blocks += blocks;
            openings_cut += cut;
        }
    }

    for o in openings.iter().filter(|o| o.bottom < DOOR_SILL_MAX_CM) {
        if !imp.doorways.iter().any(|d| d.door == o.label) {
            imp.warnings.push(format!("door {:?} cuts no wall: it leads nowhere", o.label));
        }
    }

    // Rooms.
    let mut rooms = 0;
    let mut room_plans = Vec::new();
    for (i, room) in home.children().filter(|n| n.has_tag_name("room") && on_level(*n, None)).enumerate() {
        if imp.add_room(room, i, ceiling_cm)? {
            rooms += 1;
        }
        let points = room_points(&imp.attrs, room)?;
        if points.len() >= 3 {
            room_plans.push(Sh3dRoom {
                name: room.attribute("name").map_or_else(|| format!("room {i}"), str::to_string),
                polygon: points.iter().map(|p| [p.x / CM_PER_M, p.y / CM_PER_M]).collect(),
                floor: Attrs::flag(room, "floorVisible", true),
            });
        }
    }

    // Furniture, lights, doors and windows.
    for (i, &(node, _)) in pieces.iter().enumerate() {
        imp.add_piece(node, i)?;
    }

    let Importer { builder, warnings, pieces, doorways, .. } = imp;
    Ok(Sh3dImport {
        scene: builder.build()?,
        level: chosen.map(|l| l.name.clone()),
        levels: level_names,
        walls: wall_blocks,
        rooms,
        openings: openings_cut,
        pieces,
        room_plans,
        doorways,
        warnings,
    })
}

/// The visible pieces on the level (recursing into groups), with the group level they inherit.
fn collect_pieces<'a, 'input>(
    parent: Node<'a, 'input>,
    inherited: Option<&'a str>,
    on_level: &dyn Fn(Node, Option<&str>) -> bool,
    out: &mut Vec<(Node<'a, 'input>, Option<&'a str>)>,
) {
    for node in parent.children().filter(Node::is_element) {
        if !Attrs::flag(node, "visible", true) {
            continue;
        }
        let tag = node.tag_name().name();
        if tag == "furnitureGroup" {
            collect_pieces(node, node.attribute("level").or(inherited), on_level, out);
        } else if matches!(tag, "pieceOfFurniture" | "doorOrWindow" | "light") && on_level(node, inherited) {
            out.push((node, inherited));
        }
    }
}

/// A room's polygon, cm.
fn room_points(attrs: &Attrs, room: Node) -> Result<Vec<Vec2>> {
    room.children()
        .filter(|n| n.has_tag_name("point"))
        .map(|p| Ok(Vec2::new(attrs.f32(p, "x")?, attrs.f32(p, "y")?)))
        .collect()
}

/// World point (metres) of a plan point and an elevation (cm).
fn world(p: Vec2, elevation_cm: f32) -> Vec3 {
    Vec3::new(p.x, elevation_cm, p.y) / CM_PER_M
}

impl Importer<'_, '_> {
    /// The material of a linear colour (one per distinct colour).
    fn material(&mut self, color: [f32; 3]) -> MaterialId {
        let key = color.map(f32::to_bits);
        let builder = &mut self.builder;
        *self.materials.entry(key).or_insert_with(|| builder.material(solid_material(color)))
    }

    /// A piece's plan centre, angle (rad), size (width, height, depth; cm) and elevation (cm).
    fn placement(&self, node: Node) -> Result<(Vec2, f32, Vec3, f32)> {
        let a = &self.attrs;
        let center = Vec2::new(a.f32(node, "x")?, a.f32(node, "y")?);
        let size = Vec3::new(a.f32(node, "width")?, a.f32(node, "height")?, a.f32(node, "depth")?);
        if size.min_element() < 0.0 {
            return Err(a.error(node, format!("negative size {} × {} × {}", size.x, size.y, size.z)));
        }
        let angle = a.opt_f32(node, "angle")?.unwrap_or(0.0);
        let elevation = a.opt_f32(node, "elevation")?.unwrap_or(0.0);
        Ok((center, angle, size, elevation))
    }

    /// The straight segments of a wall element (one, or several for an arc wall).
    fn wall_segments(
        &self,
        node: Node,
        index: usize,
        default_height: f32,
        thickness_by_id: &HashMap<&str, f32>,
    ) -> Result<Vec<WallSegment>> {
        let a = &self.attrs;
        let start = Vec2::new(a.f32(node, "xStart")?, a.f32(node, "yStart")?);
        let end = Vec2::new(a.f32(node, "xEnd")?, a.f32(node, "yEnd")?);
        let thickness = a.f32(node, "thickness")?;
        if thickness <= 0.0 {
            return Err(a.error(node, format!("thickness {thickness} is not positive")));
        }
        let h0 = a.opt_f32(node, "height")?.unwrap_or(default_height);
        let h1 = a.opt_f32(node, "heightAtEnd")?.unwrap_or(h0);
        let color = match a.color(node, "leftSideColor")? {
            Some(c) => Some(c),
            None => a.color(node, "rightSideColor")?,
        };
        let id = node.attribute("id").map_or_else(|| format!("wall{index}"), str::to_string);
        let arc = a.opt_f32(node, "arcExtent")?.unwrap_or(0.0);
        let chord = end - start;
        if chord.length() < EPS_CM {
            return Ok(Vec::new());
        }
        if arc.abs() < 1e-4 {
            // Joined ends are lengthened by half the joined wall's thickness (module docs).
            let join = |attr: &str| {
                node.attribute(attr).and_then(|w| thickness_by_id.get(w)).map_or(0.0, |t| t / 2.0)
            };
            return Ok(vec![WallSegment {
                id,
                start,
                end,
                extend: [join("wallAtStart"), join("wallAtEnd")],
                thickness,
                height: [h0, h1],
                color,
            }]);
        }
        // The arc's centre is on the chord's bisector, on the side of the chord's left normal
        // (in plan axes) for a positive extent; the arc bulges to the other side.
        let c = chord.length();
        let u = chord / c;
        let normal = Vec2::new(-u.y, u.x);
        let center = (start + end) / 2.0 + normal * (c / 2.0) / (arc / 2.0).tan();
        let a0 = (start - center).to_angle();
        let radius = (start - center).length();
        // Sweep direction: whichever of ±arc lands on `end`.
        let land = |s: f32| center + Vec2::from_angle(a0 + s) * radius;
        let sweep = if land(arc).distance(end) <= land(-arc).distance(end) { arc } else { -arc };
        let steps = (sweep.abs() / ARC_STEP_RAD).ceil().max(1.0) as usize;
        let point = |k: usize| {
            if k == steps { end } else { land(sweep * k as f32 / steps as f32) }
        };
        let height = |k: usize| h0 + (h1 - h0) * k as f32 / steps as f32;
        Ok((0..steps)
            .map(|k| WallSegment {
                id: format!("{id}.{k}"),
                start: point(k),
                end: point(k + 1),
                extend: [0.0, 0.0],
                thickness,
                height: [height(k), height(k + 1)],
                color,
            })
            .collect())
    }

    /// Adds a wall segment's blocks around the openings that cut it; returns (blocks, openings).
    fn add_wall(&mut self, seg: &WallSegment, openings: &[Opening]) -> (usize, usize) {
        let len = seg.start.distance(seg.end);
        let u = (seg.end - seg.start) / len;
        let n = Vec2::new(-u.y, u.x);
        let ht = seg.thickness / 2.0;
        let (s_min, s_max) = (-seg.extend[0], len + seg.extend[1]);
        let top_at = |s: f32| seg.height[0] + (seg.height[1] - seg.height[0]) * (s / len).clamp(0.0, 1.0);

        // Openings along the wall: [s0, s1] × [bottom, top].
        let mut cuts: Vec<[f32; 4]> = Vec::new();
        let mut doorways = Vec::new();
        for o in openings {
            let along = Vec2::from_angle(o.angle);
            let across = along.perp();
            let align = along.dot(u).abs();
            if align < MIN_OPENING_ALIGNMENT {
                continue;
            }
            let rel = o.center - seg.start;
            let (s, d) = (rel.dot(u), rel.dot(n));
            let half_u = align * o.width / 2.0 + across.dot(u).abs() * o.depth / 2.0;
            let half_n = along.dot(n).abs() * o.width / 2.0 + across.dot(n).abs() * o.depth / 2.0;
            if d.abs() >= ht + half_n {
                continue;
            }
            let (s0, s1) = ((s - half_u).max(s_min), (s + half_u).min(s_max));
            let (y0, y1) = (o.bottom.max(0.0), o.top);
            if s1 - s0 > EPS_CM && y1 - y0 > EPS_CM && y0 < top_at(s) {
                cuts.push([s0, s1, y0, y1]);
                if y0 < DOOR_SILL_MAX_CM {
                    let mid = seg.start + u * (s0 + s1) / 2.0;
                    let side = |k: f32| {
                        let p = mid + n * k * (ht + DOORWAY_SIDE_M * CM_PER_M);
                        [p.x / CM_PER_M, p.y / CM_PER_M]
                    };
                    doorways.push(Sh3dDoorway {
                        door: o.label.clone(),
                        center: [mid.x / CM_PER_M, mid.y / CM_PER_M],
                        width_m: (s1 - s0) / CM_PER_M,
                        sides: [side(-1.0), side(1.0)],
                    });
                }
            }
        }

        let color = seg.color.unwrap_or_else(|| srgb_to_linear(WALL_SRGB));
        let material = self.material(color);
        let object = self.builder.object(format!("wall {}", seg.id), None, ObjectKind::Structure);
        let mut breaks: Vec<f32> = vec![s_min, s_max];
        breaks.extend(cuts.iter().flat_map(|c| [c[0], c[1]]));
        breaks.sort_by(f32::total_cmp);
        breaks.dedup_by(|a, b| (*a - *b).abs() < EPS_CM);
        let mut blocks = 0;
        for w in breaks.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b - a < EPS_CM {
                continue;
            }
            let mid = (a + b) / 2.0;
            let mut holes: Vec<[f32; 2]> =
                cuts.iter().filter(|c| c[0] <= mid && c[1] >= mid).map(|c| [c[2], c[3]]).collect();
            holes.sort_by(|x, y| x[0].total_cmp(&y[0]));
            // Solid spans between the holes; `None` as the top means the wall's (sloped) top.
            let mut bottom = 0.0f32;
            let mut spans: Vec<(f32, Option<f32>)> = Vec::new();
            for h in &holes {
                if h[0] > bottom + EPS_CM {
                    spans.push((bottom, Some(h[0])));
                }
                bottom = bottom.max(h[1]);
            }
            if bottom + EPS_CM < top_at(a).min(top_at(b)) {
                spans.push((bottom, None));
            }
            for (lo, hi) in spans {
                let corner = |i: u32| {
                    let s = if i & 1 == 0 { a } else { b };
                    let y = if i & 2 == 0 { lo } else { hi.unwrap_or_else(|| top_at(s)).min(top_at(s)) };
                    let across = if i & 4 == 0 { -ht } else { ht };
                    world(seg.start + u * s + n * across, y)
                };
                self.add_hexahedron(object, material, std::array::from_fn(|i| corner(i as u32)));
                blocks += 1;
            }
            // A floor patch under a door, so that the doorway is walkable.
            if holes.first().is_some_and(|h| h[0] < DOOR_SILL_MAX_CM) {
                let floor = self.material(srgb_to_linear(FLOOR_SRGB));
                let q = [(a, -ht), (a, ht), (b, ht), (b, -ht)]
                    .map(|(s, d)| world(seg.start + u * s + n * d, 0.0));
                self.add_upward_quad(object, floor, q);
            }
        }
        self.doorways.extend(doorways);
        (blocks, cuts.len())
    }

    /// Adds a six-faced block from its corners (bit 0: along, bit 1: up, bit 2: across, the
    /// three forming a right-handed frame), faces outwards as in [`SceneBuilder::add_box`].
    fn add_hexahedron(&mut self, object: u32, material: MaterialId, corners: [Vec3; 8]) {
        const FACES: [[u32; 4]; 6] =
            [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]];
        let tris: Vec<[u32; 3]> =
            FACES.iter().flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]]).collect();
        self.builder.add_mesh(object, material, &Affine3A::IDENTITY, &corners, &tris);
    }

    /// Adds a horizontal quad facing up, whatever the order of its corners.
    fn add_upward_quad(&mut self, object: u32, material: MaterialId, q: [Vec3; 4]) {
        let up = (q[1] - q[0]).cross(q[2] - q[0]).y >= 0.0;
        let tris: [[u32; 3]; 2] = if up { [[0, 1, 2], [0, 2, 3]] } else { [[0, 2, 1], [0, 3, 2]] };
        self.builder.add_mesh(object, material, &Affine3A::IDENTITY, &q, &tris);
    }

    /// Adds a room's floor and ceiling; `false` (with a warning) for a degenerate polygon.
    fn add_room(&mut self, room: Node, index: usize, ceiling_cm: f32) -> Result<bool> {
        let points = room_points(&self.attrs, room)?;
        let name = room.attribute("name").map_or_else(|| format!("room {index}"), str::to_string);
        if points.len() < 3 || polygon_area(&points).abs() < EPS_CM {
            self.warnings.push(format!(
                "room {name:?} (line {}): fewer than 3 points or no area, skipped",
                line_of(self.attrs.doc, room)
            ));
            return Ok(false);
        }
        let lower = name.to_lowercase();
        if OUTDOOR_ROOM_KEYWORDS.iter().any(|k| lower.contains(k)) {
            self.builder.outdoor_floor(
                points
                    .iter()
                    .map(|&p| {
                        let w = world(p, 0.0);
                        [w.x, w.z]
                    })
                    .collect(),
            );
        }
        let tris = triangulate(&points);
        let object = self.builder.object(format!("floor {name}"), None, ObjectKind::Structure);
        // `triangulate` orders triangles counter-clockwise in (x, y) taken as right-handed axes;
        // mapped to world (x, z) they face down (−Y), so floors reverse them and ceilings keep them.
        if Attrs::flag(room, "floorVisible", true) {
            let color = self.attrs.color(room, "floorColor")?;
            let material = match color {
                Some(c) => self.material(c),
                None => self.builder.material(Material::textured_srgb(
                    FLOOR_SRGB,
                    Texture::Planks { width_m: 0.14, length_m: 1.2, variation: 0.12 },
                )),
            };
            let pos: Vec<Vec3> = points.iter().map(|&p| world(p, 0.0)).collect();
            let t: Vec<[u32; 3]> = tris.iter().map(|t| [t[0] as u32, t[2] as u32, t[1] as u32]).collect();
            self.builder.add_mesh(object, material, &Affine3A::IDENTITY, &pos, &t);
        }
        if Attrs::flag(room, "ceilingVisible", true) {
            let color =
                self.attrs.color(room, "ceilingColor")?.unwrap_or_else(|| srgb_to_linear(CEILING_SRGB));
            let material = self.material(color);
            let ceiling = self.builder.object(format!("ceiling {name}"), None, ObjectKind::Structure);
            let pos: Vec<Vec3> = points.iter().map(|&p| world(p, ceiling_cm)).collect();
            let t: Vec<[u32; 3]> = tris.iter().map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect();
            self.builder.add_mesh(ceiling, material, &Affine3A::IDENTITY, &pos, &t);
        }
        Ok(true)
    }

    /// The parsed model of a `model` attribute (cached; the error is the warning's text).
    fn model(&mut self, model: &str) -> std::result::Result<Model, String> {
        if let Some(m) = self.model_cache.get(model) {
            return m.clone();
        }
        let entry = model_entry(model).to_string();
        let loaded = self.load_model(&entry);
        self.model_cache.insert(model.to_string(), loaded.clone());
        loaded
    }

    fn load_model(&mut self, entry: &str) -> std::result::Result<Model, String> {
        let bytes = match self.models.read(entry) {
            Ok(Some(b)) => b,
            Ok(None) => return Err(format!("model {entry} not found")),
            Err(e) => return Err(format!("model {entry}: {e}")),
        };
        if !entry.to_ascii_lowercase().ends_with(".obj") {
            return Err(format!("model {entry}: only OBJ models are read"));
        }
        let dir = entry.rsplit_once('/').map_or("", |(d, _)| d).to_string();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let models = &self.models;
        let parts = obj_parts(&text, true, |mtl: &Path| {
            let name = mtl.to_string_lossy().replace('\\', "/");
            let full = if dir.is_empty() { name } else { format!("{dir}/{name}") };
            models.read(&full).ok().flatten()
        })
        .map_err(|e| format!("model {entry}: {e}"))?;
        Ok(Rc::new(parts))
    }

    /// Adds a piece of furniture, a light, a door or a window.
    fn add_piece(&mut self, node: Node, index: usize) -> Result<()> {
        let (center, angle, size, elevation) = self.placement(node)?;
        let is_opening = node.has_tag_name("doorOrWindow");
        let is_door = is_opening && elevation < DOOR_SILL_MAX_CM;
        let name = node.attribute("name").unwrap_or("piece").to_string();
        let line = line_of(self.attrs.doc, node);
        let Some(model_attr) = node.attribute("model") else {
            self.warnings.push(format!("piece {name:?} (line {line}): no model attribute, skipped"));
            return Ok(());
        };
        let model = match self.model(model_attr) {
            Ok(m) => m,
            Err(e) => {
                self.warnings.push(format!("piece {name:?} (line {line}): {e}, skipped"));
                return Ok(());
            }
        };
        let a = &self.attrs;
        let rotation = match node.attribute("modelRotation") {
            None => Mat3::IDENTITY,
            Some(v) => {
                let m: Vec<f32> = v.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                if m.len() != 9 || m.iter().any(|x| !x.is_finite()) {
                    return Err(a.error(node, format!("modelRotation={v:?} is not 9 numbers")));
                }
                // Row-major in the file; glam is column-major.
                Mat3::from_cols_array(&[m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]])
            }
        };
        let pitch = a.opt_f32(node, "pitch")?.unwrap_or(0.0);
        let roll = a.opt_f32(node, "roll")?.unwrap_or(0.0);
        let mirrored = Attrs::flag(node, "modelMirrored", false);
        let piece_color = a.color(node, "color")?;
        let mut overrides: HashMap<&str, [f32; 3]> = HashMap::new();
        for m in node.children().filter(|n| n.has_tag_name("material")) {
            if let (Some(n), Some(c)) = (m.attribute("name"), a.color(m, "color")?) {
                overrides.insert(n, c);
            }
        }

        // Bounds of the rotated model, which Sweet Home 3D scales to the piece's size.
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in model.iter().flat_map(|part| &part.positions) {
            let q = rotation * *p;
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let extent = hi - lo;
        if !extent.is_finite() {
            self.warnings.push(format!("piece {name:?} (line {line}): model has no vertices, skipped"));
            return Ok(());
        }
        let scale = Vec3::select(extent.cmpgt(Vec3::splat(1e-9)), size / extent, Vec3::ZERO);
        let mirror = if mirrored { Vec3::new(-1.0, 1.0, 1.0) } else { Vec3::ONE };
        // Plan angles turn clockwise on the plan (Y down), which is a turn by −angle about +Y.
        let world_from_model = Affine3A::from_scale(Vec3::splat(1.0 / CM_PER_M))
            * Affine3A::from_translation(Vec3::new(center.x, elevation + size.y / 2.0, center.y))
            * Affine3A::from_rotation_y(-angle)
            * Affine3A::from_rotation_x(pitch)
            * Affine3A::from_rotation_z(roll)
            * Affine3A::from_scale(mirror * scale)
            * Affine3A::from_translation(-(lo + hi) / 2.0)
            * Affine3A::from_mat3(rotation);

        let catalog = node.attribute("catalogId");
        let (class, kind) = if is_opening {
            (None, ObjectKind::Structure)
        } else {
            let class = class_from_sh3d(&name, catalog, node.attribute("category"));
            (class, if class.is_some() { ObjectKind::Furniture } else { ObjectKind::Clutter })
        };
        // A door is open: its leaves are left out, its frame stays (module docs).
        let parts: Vec<&ObjPart> = if is_door {
            let fixed: Vec<&ObjPart> = model.iter().filter(|p| !is_moving_part(&p.name)).collect();
            let has_leaves = fixed.len() < model.len();
            let stands_in_opening = || {
                model.iter().any(|part| {
                    part.triangles.iter().any(|t| {
                        let c =
                            t.iter().map(|&i| world_from_model.transform_point3(part.positions[i as usize]));
                        let c = c.fold(Vec3::ZERO, |a, b| a + b) / 3.0;
                        in_door_middle(c, center, angle, size, elevation)
                    })
                })
            };
            if !has_leaves && stands_in_opening() {
                return Ok(()); // a closed door whose leaf cannot be told from its frame
            }
            fixed
        } else {
            model.iter().collect()
        };
        let object = self.builder.object(format!("{name} #{index}"), class, kind);
        for part in parts {
            let color = piece_color
                .or_else(|| part.material_name.as_deref().and_then(|m| overrides.get(m).copied()))
                .or(part.color)
                .unwrap_or(DEFAULT_COLOR);
            let material = self.material(color);
            self.builder.add_mesh(object, material, &world_from_model, &part.positions, &part.triangles);
        }
        self.pieces += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::import::temp_path;
    use crate::import::zipfile::write_zip;

    /// Two 3 m × 3 m rooms side by side along X (plan cm), four outer walls, a middle wall at
    /// x = 300 with a door, a window in the north wall, and a chair (a unit-cube OBJ with two
    /// materials, one recoloured by the home).
    const HOME_XML: &str = r#"<?xml version='1.0'?>
<home version='7000' name='test.sh3d' wallHeight='250.0'>
  <wall id='w0' wallAtEnd='w1' wallAtStart='w3' xStart='0' yStart='0' xEnd='600' yEnd='0' thickness='10' height='250'/>
  <wall id='w1' wallAtStart='w0' wallAtEnd='w2' xStart='600' yStart='0' xEnd='600' yEnd='300' thickness='10'/>
  <wall id='w2' wallAtStart='w1' wallAtEnd='w3' xStart='600' yStart='300' xEnd='0' yEnd='300' thickness='10' leftSideColor='FF808080'/>
  <wall id='w3' wallAtStart='w2' wallAtEnd='w0' xStart='0' yStart='300' xEnd='0' yEnd='0' thickness='10'/>
  <wall id='mid' xStart='300' yStart='0' xEnd='300' yEnd='300' thickness='10'/>
  <room name='Kitchen' floorColor='FF6F6F6F'>
    <point x='5' y='5'/><point x='295' y='5'/><point x='295' y='295'/><point x='5' y='295'/>
  </room>
  <room name='Living room'>
    <point x='305' y='5'/><point x='595' y='5'/><point x='595' y='295'/><point x='305' y='295'/>
  </room>
  <doorOrWindow catalogId='eTeks#door' name='Door' model='door.obj' x='300' y='150' angle='1.5707964' width='90' depth='12' height='208'/>
  <doorOrWindow catalogId='eTeks#window' name='Window' model='cube.obj' x='150' y='0' elevation='100' width='80' depth='12' height='100'/>
  <pieceOfFurniture catalogId='eTeks#armchair' name='Armchair' model='models/cube.obj' x='450' y='150' angle='0.5' width='80' depth='90' height='85' modelMirrored='true'>
    <material name='seat' color='FFFF0000'/>
  </pieceOfFurniture>
  <pieceOfFurniture catalogId='eTeks#bookcase' name='Bookcase' model='models/cube.obj' x='100' y='250' elevation='20' width='100' depth='40' height='180' color='FF0000FF'/>
</home>
"#;

    /// A unit cube in two material groups; `seat` has no library (Sweet Home 3D's way).
    const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
g body\nusemtl seat\nf 1 2 3 4\nf 5 6 7 8\nusemtl frame\nf 1 2 6 5\nf 4 3 7 8\nf 1 4 8 5\nf 2 3 7 6\n";

    /// A door in the unit cube (width X, height Y, depth Z), as Sweet Home 3D's models are: a
    /// frame of two jambs and a head, and a leaf named as a part that opens.
    fn door_obj() -> String {
        let boxes = [
            ("frame", [0.0, 0.0, 0.0], [0.05, 1.0, 1.0]),
            ("frame", [0.95, 0.0, 0.0], [1.0, 1.0, 1.0]),
            ("frame", [0.05, 0.95, 0.0], [0.95, 1.0, 1.0]),
            ("sweethome3d_opening_on_hinge_1_door", [0.05, 0.0, 0.4], [0.95, 0.95, 0.6]),
        ];
        let mut out = String::new();
        for (k, (group, lo, hi)) in boxes.iter().enumerate() {
            out.push_str(&format!("g {group}\n"));
            for i in 0..8 {
                let c = |a: usize| if i >> a & 1 == 0 { lo[a] } else { hi[a] };
                out.push_str(&format!("v {} {} {}\n", c(0), c(1), c(2)));
            }
            let o = 8 * k + 1;
            for f in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
                out.push_str(&format!("f {} {} {} {}\n", o + f[0], o + f[1], o + f[2], o + f[3]));
            }
        }
        out
    }

    fn write_home(stem: &str, entries: &[(&str, &[u8], bool)]) -> PathBuf {
        let path = temp_path(stem, "sh3d");
        std::fs::write(&path, write_zip(entries)).unwrap();
        path
    }

    fn good_home() -> PathBuf {
        write_home(
            "good",
            &[
                ("Home.xml", HOME_XML.as_bytes(), true),
                ("models/cube.obj", CUBE_OBJ.as_bytes(), false),
                ("cube.obj", CUBE_OBJ.as_bytes(), true),
                ("door.obj", door_obj().as_bytes(), true),
            ],
        )
    }

    fn objects_of(scene: &Scene, f: impl Fn(&crate::SceneObject) -> bool) -> Vec<usize> {
        (0..scene.objects.len()).filter(|&i| f(&scene.objects[i])).collect()
    }

    #[test]
    fn minimal_home_imports() {
        let path = good_home();
        let import = import_sh3d(&path, &Sh3dOptions::default()).unwrap();
        let scene = &import.scene;
        assert_eq!(scene.name, path.display().to_string());
        assert_eq!(import.rooms, 2);
        // The door cuts the middle wall (2 blocks beside it, 1 lintel); the window cuts the
        // north wall (2 beside, 1 below, 1 above); the other three walls are one block each.
        assert_eq!(import.openings, 2);
        assert_eq!(import.walls, 3 + 4 + 3);
        assert_eq!(import.pieces, 4, "door (its frame), window, armchair, bookcase");
        assert!(import.warnings.is_empty(), "{:?}", import.warnings);

        let chairs = objects_of(scene, |o| o.class == Some(ObjectClass::Chair));
        assert_eq!(chairs.len(), 1);
        assert_eq!(scene.objects[chairs[0]].kind, ObjectKind::Furniture);
        let bookcase = objects_of(scene, |o| o.name.starts_with("Bookcase"));
        assert_eq!(scene.objects[bookcase[0]].kind, ObjectKind::Clutter);
        assert_eq!(scene.objects[bookcase[0]].class, None);
        let window = objects_of(scene, |o| o.name.starts_with("Window"));
        assert_eq!(scene.objects[window[0]].kind, ObjectKind::Structure);
        // The door keeps its frame (3 boxes), not its leaf.
        let door = objects_of(scene, |o| o.name.starts_with("Door"));
        assert_eq!(scene.objects[door[0]].kind, ObjectKind::Structure);
        let door_tris = (0..scene.triangles.len()).filter(|&t| scene.triangle_object[t] as usize == door[0]);
        assert_eq!(door_tris.count(), 3 * 12);
        assert_eq!(import.doorways.len(), 1);
        let d = &import.doorways[0];
        assert!((d.center[0] - 3.0).abs() < 1e-4 && (d.center[1] - 1.5).abs() < 1e-4, "{d:?}");
        assert!((d.width_m - 0.9).abs() < 1e-4, "{d:?}");
        for room in &import.room_plans {
            assert_eq!(d.sides.iter().filter(|p| room.contains(p[0], p[1])).count(), 1, "{d:?}");
        }
        assert!(!import.room_plans[0].contains(4.0, 1.0) && import.room_plans[1].contains(4.0, 1.0));

        // Metres, Y up, floor at 0; the plan's 600 × 300 cm (plus half-walls) spans X and Z,
        // and the 12 cm deep window model sticks out of the 10 cm north wall by 1 cm.
        let (lo, hi) = scene.bounds();
        assert!((lo.x + 0.05).abs() < 1e-4 && (hi.x - 6.05).abs() < 1e-4, "{lo} {hi}");
        assert!((lo.z + 0.06).abs() < 1e-4 && (hi.z - 3.05).abs() < 1e-4, "{lo} {hi}");
        assert!(lo.y.abs() < 1e-6 && (hi.y - 2.5).abs() < 1e-4, "{lo} {hi}");

        // The chair: 80 × 85 × 90 cm scaled, standing on the floor around (4.5, 1.5).
        let tris =
            |o: usize| (0..scene.triangles.len()).filter(move |&t| scene.triangle_object[t] as usize == o);
        let mut clo = Vec3::splat(f32::INFINITY);
        let mut chi = Vec3::splat(f32::NEG_INFINITY);
        for t in tris(chairs[0]) {
            for v in scene.triangle(t) {
                clo = clo.min(v);
                chi = chi.max(v);
            }
        }
        assert!(clo.y.abs() < 1e-5 && (chi.y - 0.85).abs() < 1e-5, "{clo} {chi}");
        let c = (clo + chi) / 2.0;
        assert!((c.x - 4.5).abs() < 1e-4 && (c.z - 1.5).abs() < 1e-4, "{c}");
        // The `seat` material is recoloured red by the home; `frame` keeps the default grey.
        let colors: Vec<[f32; 3]> =
            tris(chairs[0]).map(|t| scene.materials[scene.triangle_material[t] as usize].color).collect();
        assert!(colors.contains(&[1.0, 0.0, 0.0]) && colors.contains(&DEFAULT_COLOR), "{colors:?}");
        // The bookcase's `color` paints all of it, 20 cm above the floor.
        assert!(
            tris(bookcase[0])
                .all(|t| scene.materials[scene.triangle_material[t] as usize].color == [0.0, 0.0, 1.0])
        );

        // The doorway is open: a ray along X at 1 m height crosses the middle wall at z = 1.5
        // but not at z = 0.5.
        let bvh = crate::Bvh::build(scene);
        let hit = |z: f32| bvh.cast(&crate::Ray { origin: Vec3::new(1.0, 1.0, z), dir: Vec3::X }, 0.0, 10.0);
        assert!(hit(1.5).is_none_or(|h| h.t > 3.0), "the door is cut and open");
        assert!(hit(0.5).is_some_and(|h| (h.t - 1.95).abs() < 1e-3), "the wall stands beside it");
        assert!(hit(1.07).is_some_and(|h| (h.t - 1.94).abs() < 1e-3), "the frame's jamb (12 cm deep)");

        // The two rooms are one navigable region through the door.
        let grid = crate::NavGrid::build(scene, &bvh, crate::NavGridConfig::default()).unwrap();
        assert!(grid.is_navigable(1.5, 1.5) && grid.is_navigable(4.0, 0.6), "both rooms navigable");
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn bare_home_xml_reads_models_beside_it() {
        let dir = temp_path("bare", "d");
        std::fs::create_dir_all(dir.join("models")).unwrap();
        let xml = dir.join("Home.xml");
        std::fs::write(&xml, HOME_XML).unwrap();
        std::fs::write(dir.join("models/cube.obj"), CUBE_OBJ).unwrap();
        std::fs::write(dir.join("cube.obj"), CUBE_OBJ).unwrap();
        let scene = crate::import::load_scene_file(&xml).unwrap();
        assert_eq!(objects_of(&scene, |o| o.class == Some(ObjectClass::Chair)).len(), 1);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn corrupt_zip_is_an_error_naming_the_file() {
        let mut bytes = std::fs::read(good_home()).unwrap();
        let n = bytes.len();
        bytes.truncate(n - 30);
        let path = temp_path("corrupt", "sh3d");
        std::fs::write(&path, &bytes).unwrap();
        let err = load_sh3d(&path).unwrap_err().to_string();
        assert!(err.contains(&path.display().to_string()) && err.contains("zip"), "{err}");

        let no_home = write_home("nohome", &[("Home", b"\xac\xed", false)]);
        let err = load_sh3d(&no_home).unwrap_err().to_string();
        assert!(err.contains("no Home.xml"), "{err}");
        std::fs::remove_file(&path).ok();
        std::fs::remove_file(&no_home).ok();
    }

    #[test]
    fn missing_attributes_and_bad_xml_name_file_and_line() {
        let bad = HOME_XML.replace("xStart='600' yStart='0'", "yStart='0'");
        let path = write_home("noattr", &[("Home.xml", bad.as_bytes(), true)]);
        let err = load_sh3d(&path).unwrap_err().to_string();
        assert!(
            err.contains(&path.display().to_string()) && err.contains("line 4") && err.contains("xStart"),
            "{err}"
        );
        let bad = HOME_XML.replace("width='80' depth='90'", "depth='90'");
        let path2 = write_home("nowidth", &[("Home.xml", bad.as_bytes(), true)]);
        let err = load_sh3d(&path2).unwrap_err().to_string();
        assert!(err.contains("width") && err.contains("pieceOfFurniture"), "{err}");
        let path3 = write_home("badxml", &[("Home.xml", b"<home><wall></home>", true)]);
        let err = load_sh3d(&path3).unwrap_err().to_string();
        assert!(err.contains("not valid XML"), "{err}");
        let bad = HOME_XML.replace("angle='0.5'", "angle='NaN'");
        let path4 = write_home("nan", &[("Home.xml", bad.as_bytes(), true)]);
        assert!(load_sh3d(&path4).unwrap_err().to_string().contains("not a finite number"));
        for p in [path, path2, path3, path4] {
            std::fs::remove_file(&p).ok();
        }
    }

    #[test]
    fn missing_model_skips_the_piece_with_a_warning() {
        // No jar is consulted for names it does not hold; `models/cube.obj` is absent.
        let path = write_home(
            "nomodel",
            &[
                ("Home.xml", HOME_XML.as_bytes(), true),
                ("cube.obj", CUBE_OBJ.as_bytes(), true),
                ("door.obj", door_obj().as_bytes(), true),
            ],
        );
        let import = import_sh3d(&path, &Sh3dOptions::default()).unwrap();
        assert_eq!(import.pieces, 2, "only the door and the window");
        assert_eq!(import.warnings.len(), 2, "{:?}", import.warnings);
        assert!(
            import.warnings[0].contains("models/cube.obj not found")
                && import.warnings[0].contains("Armchair")
        );
        let broken = write_home(
            "badmodel",
            &[
                ("Home.xml", HOME_XML.as_bytes(), true),
                ("cube.obj", CUBE_OBJ.as_bytes(), true),
                ("door.obj", door_obj().as_bytes(), true),
                ("models/cube.obj", b"v 0 0 0\nf 1 2 3\n", true),
            ],
        );
        let import = import_sh3d(&broken, &Sh3dOptions::default()).unwrap();
        assert_eq!(import.warnings.len(), 2, "{:?}", import.warnings);
        std::fs::remove_file(&path).ok();
        std::fs::remove_file(&broken).ok();
    }

    #[test]
    fn levels_are_chosen_by_area_or_name() {
        let xml = "<home wallHeight='250'>
  <level id='l0' name='Ground' elevation='0' height='250'/>
  <level id='l1' name='Upstairs' elevation='262' height='240'/>
  <room level='l0'><point x='0' y='0'/><point x='100' y='0'/><point x='100' y='100'/></room>
  <room level='l1'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='400'/><point x='0' y='400'/></room>
</home>";
        let path = temp_path("levels", "xml");
        std::fs::write(&path, xml).unwrap();
        let import = import_sh3d(&path, &Sh3dOptions::default()).unwrap();
        assert_eq!(import.level.as_deref(), Some("Upstairs"));
        assert!((import.scene.bounds().1.y - 2.4).abs() < 1e-5, "the ceiling at the level's height");
        let import = import_sh3d(&path, &Sh3dOptions { level: Some("l0".into()) }).unwrap();
        assert_eq!(import.level.as_deref(), Some("Ground"));
        let err = import_sh3d(&path, &Sh3dOptions { level: Some("Attic".into()) }).unwrap_err().to_string();
        assert!(err.contains("no level \"Attic\"") && err.contains("Ground, Upstairs"), "{err}");
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn arc_walls_are_segmented_on_their_arc() {
        let xml = "<home><wall xStart='0' yStart='0' xEnd='200' yEnd='0' thickness='10' height='250' arcExtent='1.5707964'/>
  <room><point x='0' y='0'/><point x='200' y='0'/><point x='100' y='100'/></room></home>";
        let path = temp_path("arc", "xml");
        std::fs::write(&path, xml).unwrap();
        let import = import_sh3d(&path, &Sh3dOptions::default()).unwrap();
        assert_eq!(import.walls, 18, "90° in 5° steps");
        // Every wall vertex is within half the thickness of the circle through both ends.
        let r = 100.0 * std::f32::consts::SQRT_2 / CM_PER_M;
        let scene = &import.scene;
        let walls = objects_of(scene, |o| o.name.starts_with("wall"));
        for t in (0..scene.triangles.len()).filter(|&t| walls.contains(&(scene.triangle_object[t] as usize)))
        {
            for v in scene.triangle(t) {
                let d = [Vec2::new(1.0, 1.0), Vec2::new(1.0, -1.0)]
                    .map(|c| (Vec2::new(v.x, v.z).distance(c) - r).abs())
                    .into_iter()
                    .fold(f32::INFINITY, f32::min);
                assert!(d < 0.051, "{v}");
            }
        }
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn class_keywords() {
        let c = |name: &str, id: &str| class_from_sh3d(name, Some(id), None);
        assert_eq!(c("Armchair", "eTeks#armchair"), Some(ObjectClass::Chair));
        assert_eq!(c("Corner sofa", "eTeks#cornerSofa"), Some(ObjectClass::Couch));
        assert_eq!(c("Fridge & Freezer", "eTeks#fridgeFreezer"), Some(ObjectClass::Refrigerator));
        assert_eq!(c("Bedside table", "eTeks#bedsideTable"), None);
        assert_eq!(c("Table", "eTeks#bedsideTable"), Some(ObjectClass::DiningTable));
        assert_eq!(c("TV unit", "eTeks#tvUnit"), None);
        assert_eq!(c("Flat TV", "eTeks#flatTV"), Some(ObjectClass::Tv));
        assert_eq!(c("Cooker", "eTeks#cooker"), Some(ObjectClass::Oven));
        assert_eq!(c("Washbasin with cabinet", "x"), Some(ObjectClass::Sink));
        assert_eq!(c("Toilet unit", "x"), Some(ObjectClass::Toilet));
        assert_eq!(c("Bunk bed", "x"), Some(ObjectClass::Bed));
        assert_eq!(c("Plant", "x"), Some(ObjectClass::PottedPlant));
        assert_eq!(c("Flowers", "x"), Some(ObjectClass::Vase));
        assert_eq!(c("Bookcase", "eTeks#bookcase"), None);
        assert_eq!(c("Wardrobe", "eTeks#wardrobe"), None);
        assert_eq!(class_from_sh3d("Thing", None, Some("Kitchen microwave")), Some(ObjectClass::Microwave));
    }

    #[test]
    fn triangulation_of_an_l_shaped_room() {
        let l = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)]
            .map(|(x, y)| Vec2::new(x, y));
        for pts in [l.to_vec(), l.iter().rev().copied().collect()] {
            let tris = triangulate(&pts);
            assert_eq!(tris.len(), 4);
            let area: f32 = tris.iter().map(|t| polygon_area(&[pts[t[0]], pts[t[1]], pts[t[2]]])).sum();
            assert!((area - 3.0).abs() < 1e-5, "{area}");
        }
    }

    #[test]
    fn example_home_names_are_checked() {
        let err = import_example_home("Castle", &Sh3dOptions::default()).unwrap_err().to_string();
        assert!(err.starts_with("scene sh3d:Castle: not one of") && err.contains("sh3d:Studio"), "{err}");
        if !sh3d_install_dir().join(JAR_NAME).is_file() {
            let err = import_example_home("Studio", &Sh3dOptions::default()).unwrap_err().to_string();
            assert!(err.contains("scripts/setup-sh3d.sh"), "{err}");
        }
    }
}
