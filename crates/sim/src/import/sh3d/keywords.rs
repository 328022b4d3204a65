//! Names: the keyword tables that give a piece its class and mark a room as outdoors, and the
//! OBJ group names of the parts of a door or window that open.

use tlo2m_core::ObjectClass;

/// Words that make a room a space outside the home (lower-cased name contains one): its floor is
/// walkable but no episode starts or ends on it ([`Scene::outdoor`]), as episodes in the paper's
/// Gibson scans are indoors. `ceilingVisible='false'` does not decide it: the examples also hide
/// the ceilings of double-height living rooms, halls and attics.
///
/// [`Scene::outdoor`]: crate::Scene::outdoor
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

/// Whether an OBJ group is a part of a door or window that opens: Sweet Home 3D names leaves,
/// panes and sliding panels `sweethome3d_opening_on_hinge_N…`, `sweethome3d_window_pane_on_hinge_N…`,
/// `sweethome3d_opening_on_slide_N…` or `sweethome3d_window_pane_on_slide_N…` (the frame, hinges
/// and rails keep other names).
pub(super) fn is_moving_part(group: &str) -> bool {
    let g = group.to_ascii_lowercase();
    g.starts_with("sweethome3d_opening_on_") || g.starts_with("sweethome3d_window_pane_on_")
}
