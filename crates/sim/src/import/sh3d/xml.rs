//! Reading `Home.xml`: attribute readers that name the file and line of a bad value, the choice
//! of level, and the import that reads the home's openings, walls, rooms and pieces in turn.

use super::importer::Importer;
use super::models::ModelSource;
use super::walls::Opening;
use super::{CM_PER_M, DEFAULT_WALL_HEIGHT_CM, DOOR_SILL_MAX_CM, Sh3dImport, Sh3dOptions, Sh3dRoom};
use crate::error::{Result, SimError};
use crate::import::polygon::polygon_area;
use crate::scene::{SceneBuilder, srgb_to_linear};
use glam::Vec2;
use roxmltree::{Document, Node};
use std::collections::HashMap;
use std::path::Path;

/// An element's line, for messages.
pub(super) fn line_of(doc: &Document, node: Node) -> u32 {
    doc.text_pos_at(node.range().start).row
}

/// Attribute readers that name the file, line and element of a missing or malformed value.
pub(super) struct Attrs<'a, 'input> {
    pub(super) doc: &'a Document<'input>,
    path: &'a Path,
}

impl Attrs<'_, '_> {
    pub(super) fn error(&self, node: Node, message: String) -> SimError {
        SimError::Parse {
            path: self.path.to_path_buf(),
            message: format!("line {}: <{}>: {message}", line_of(self.doc, node), node.tag_name().name()),
        }
    }

    pub(super) fn opt_f32(&self, node: Node, name: &str) -> Result<Option<f32>> {
        match node.attribute(name) {
            None => Ok(None),
            Some(v) => match v.trim().parse::<f32>() {
                Ok(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(self.error(
                    node,
                    format!("attribute {name}={} is not a finite number", tlo2m_sequence::excerpt(v)),
                )),
            },
        }
    }

    pub(super) fn f32(&self, node: Node, name: &str) -> Result<f32> {
        self.opt_f32(node, name)?
            .ok_or_else(|| self.error(node, format!("missing required attribute {name}")))
    }

    pub(super) fn flag(node: Node, name: &str, default: bool) -> bool {
        node.attribute(name).map_or(default, |v| v == "true")
    }

    /// An `AARRGGBB` (or `RRGGBB`) hex colour as linear RGB; alpha is ignored.
    pub(super) fn color(&self, node: Node, name: &str) -> Result<Option<[f32; 3]>> {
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

pub(super) fn import_xml(
    scene_name: &str,
    path: &Path,
    xml: &[u8],
    models: ModelSource,
    options: &Sh3dOptions,
) -> Result<Sh3dImport> {
    let parse = |message: String| SimError::Parse { path: path.to_path_buf(), message };
    let text = std::str::from_utf8(xml)
        .map_err(|e| parse(format!("Home.xml is not UTF-8: {}", tlo2m_sequence::one_line(e))))?;
    let opts = roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() };
    let doc = Document::parse_with_options(text, opts)
        .map_err(|e| parse(format!("not valid XML: {}", tlo2m_sequence::one_line(e))))?;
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
    let mut scene = builder.build()?;
    scene.warnings = warnings.clone();
    Ok(Sh3dImport {
        scene,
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
pub(super) fn room_points(attrs: &Attrs, room: Node) -> Result<Vec<Vec2>> {
    room.children()
        .filter(|n| n.has_tag_name("point"))
        .map(|p| Ok(Vec2::new(attrs.f32(p, "x")?, attrs.f32(p, "y")?)))
        .collect()
}
