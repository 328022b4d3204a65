//! The 14 object classes of the paper, in its order, with their COCO ids.

use serde::{Deserialize, Serialize};

/// Number of object classes (the paper's 14).
pub const NUM_CLASSES: usize = 14;

/// One of the paper's 14 object classes. The numeric id (1..=14) is the value stored in semantic
/// images; 0 there means "no class".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
#[allow(missing_docs)]
pub enum ObjectClass {
    Chair = 1,
    Couch = 2,
    PottedPlant = 3,
    Bed = 4,
    DiningTable = 5,
    Toilet = 6,
    Tv = 7,
    Laptop = 8,
    Microwave = 9,
    Oven = 10,
    Sink = 11,
    Refrigerator = 12,
    Clock = 13,
    Vase = 14,
}

impl ObjectClass {
    /// All classes in id order.
    pub const ALL: [ObjectClass; NUM_CLASSES] = [
        Self::Chair,
        Self::Couch,
        Self::PottedPlant,
        Self::Bed,
        Self::DiningTable,
        Self::Toilet,
        Self::Tv,
        Self::Laptop,
        Self::Microwave,
        Self::Oven,
        Self::Sink,
        Self::Refrigerator,
        Self::Clock,
        Self::Vase,
    ];

    /// The id stored in semantic images, 1..=14.
    pub fn id(self) -> u8 {
        self as u8
    }

    /// Index into per-class arrays, 0..14.
    pub fn index(self) -> usize {
        self as usize - 1
    }

    /// The class with semantic id `id` (1..=14); `None` for 0 and anything above 14.
    pub fn from_id(id: u8) -> Option<Self> {
        Self::ALL.get((id as usize).checked_sub(1)?).copied()
    }

    /// Snake-case name, as used in scene files and JSON (`potted_plant`, `dining_table`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::Chair => "chair",
            Self::Couch => "couch",
            Self::PottedPlant => "potted_plant",
            Self::Bed => "bed",
            Self::DiningTable => "dining_table",
            Self::Toilet => "toilet",
            Self::Tv => "tv",
            Self::Laptop => "laptop",
            Self::Microwave => "microwave",
            Self::Oven => "oven",
            Self::Sink => "sink",
            Self::Refrigerator => "refrigerator",
            Self::Clock => "clock",
            Self::Vase => "vase",
        }
    }

    /// Parses a class name: case-insensitive, spaces or hyphens allowed for underscores.
    pub fn from_name(name: &str) -> Option<Self> {
        let norm: String = name
            .trim()
            .chars()
            .map(|c| if c == ' ' || c == '-' { '_' } else { c.to_ascii_lowercase() })
            .collect();
        Self::ALL.into_iter().find(|c| c.name() == norm)
    }

    /// The 0-based COCO category index a COCO-trained detector reports for this class
    /// (docs/protocol.md, "Sensor": 56, 57, 58, 59, 60, 61, 62, 63, 68, 69, 71, 72, 74, 75).
    pub fn coco_index(self) -> u8 {
        const COCO: [u8; NUM_CLASSES] = [56, 57, 58, 59, 60, 61, 62, 63, 68, 69, 71, 72, 74, 75];
        COCO[self.index()]
    }

    /// The class a 0-based COCO index stands for, if it is one of ours.
    pub fn from_coco_index(coco: u8) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.coco_index() == coco)
    }

    /// A distinct display colour (sRGB) for figures and colourised semantic images.
    pub fn color(self) -> [u8; 3] {
        const PALETTE: [[u8; 3]; NUM_CLASSES] = [
            [230, 25, 75],  // chair
            [60, 180, 75],  // couch
            [34, 120, 34],  // potted plant
            [67, 99, 216],  // bed
            [245, 130, 48], // dining table
            [145, 30, 180], // toilet
            [70, 240, 240], // tv
            [240, 50, 230], // laptop
            [188, 246, 12], // microwave
            [128, 0, 0],    // oven
            [0, 128, 128],  // sink
            [154, 99, 36],  // refrigerator
            [255, 225, 25], // clock
            [0, 0, 128],    // vase
        ];
        PALETTE[self.index()]
    }
}

impl std::fmt::Display for ObjectClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The class an object of a scene file carries by its name (docs/protocol.md, "User scenes"): the name
/// (spaces as `_`, any case) is a class name, or starts with one followed by `_`, `.`, `-` or a
/// digit. `chair_3`, `Potted_Plant.001` and `tv-living` carry a class; `tvstand` and `armchair` do not.
pub fn class_from_object_name(name: &str) -> Option<ObjectClass> {
    let norm: String =
        name.trim().chars().map(|c| if c == ' ' { '_' } else { c.to_ascii_lowercase() }).collect();
    // Longest name first, so that a class whose name prefixes another's could not shadow it.
    let mut classes = ObjectClass::ALL;
    classes.sort_by_key(|c| std::cmp::Reverse(c.name().len()));
    classes.into_iter().find(|c| {
        norm.strip_prefix(c.name()).is_some_and(|rest| match rest.chars().next() {
            None => true,
            Some(ch) => matches!(ch, '_' | '.' | '-') || ch.is_ascii_digit(),
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip() {
        for c in ObjectClass::ALL {
            assert_eq!(ObjectClass::from_id(c.id()), Some(c));
            assert_eq!(ObjectClass::from_name(c.name()), Some(c));
            assert_eq!(ObjectClass::from_coco_index(c.coco_index()), Some(c));
        }
        assert_eq!(ObjectClass::from_id(0), None);
        assert_eq!(ObjectClass::from_id(15), None);
    }

    #[test]
    fn naming_rule_of_the_protocol() {
        assert_eq!(class_from_object_name("chair_3"), Some(ObjectClass::Chair));
        assert_eq!(class_from_object_name("Potted_Plant.001"), Some(ObjectClass::PottedPlant));
        assert_eq!(class_from_object_name("potted plant"), Some(ObjectClass::PottedPlant));
        assert_eq!(class_from_object_name("tv-living"), Some(ObjectClass::Tv));
        assert_eq!(class_from_object_name("TV2"), Some(ObjectClass::Tv));
        assert_eq!(class_from_object_name("DINING_TABLE"), Some(ObjectClass::DiningTable));
        assert_eq!(class_from_object_name("tvstand"), None);
        assert_eq!(class_from_object_name("armchair"), None);
        assert_eq!(class_from_object_name("wall"), None);
        assert_eq!(class_from_object_name(""), None);
    }
}
