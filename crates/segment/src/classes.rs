//! From a model's class indices to tlo2m's class ids.

use crate::error::{Result, SegmentError};
use tlo2m_core::{NUM_CLASSES, ObjectClass};

/// Number of classes of a COCO-trained YOLO model (the 80 detection categories, 0-based).
pub const COCO_CLASSES: usize = 80;

/// The class id (0 = none, 1..=14, docs/protocol.md, "Sensor") each of a model's class indices stands for.
///
/// [`ClassMap::coco`] is the map of COCO-trained models: the 14 indices of docs/protocol.md, "Sensor"
/// (56 chair … 75 vase, [`ObjectClass::coco_index`]) to their classes, every other COCO class
/// (person, cat, book, …) to 0, so that its instances are dropped and paint nothing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ClassMap {
    ids: Vec<u8>,
}

impl ClassMap {
    /// The map of an 80-class COCO model.
    pub fn coco() -> Self {
        let ids = (0..COCO_CLASSES)
            .map(|k| u8::try_from(k).ok().and_then(ObjectClass::from_coco_index).map_or(0, ObjectClass::id))
            .collect();
        Self { ids }
    }

    /// A map for a model trained on other classes: `ids[k]` is the class id (0..=14) of the
    /// model's class `k`.
    pub fn from_ids(ids: Vec<u8>) -> Result<Self> {
        if ids.is_empty() {
            return Err(SegmentError::Config {
                name: "class map",
                value: "[]".into(),
                message: "needs one class id per model class".into(),
            });
        }
        if let Some(bad) = ids.iter().find(|&&c| c as usize > NUM_CLASSES) {
            return Err(SegmentError::Config {
                name: "class map",
                value: bad.to_string(),
                message: format!("class ids are 0 (none) or 1..={NUM_CLASSES}"),
            });
        }
        Ok(Self { ids })
    }

    /// Number of model classes the map covers (the `nc` the model must have).
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// True for a map of no classes (never made by the constructors).
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The class id of model class `k`; 0 for a class that is not ours or out of range.
    pub fn id(&self, k: usize) -> u8 {
        self.ids.get(k).copied().unwrap_or(0)
    }
}

impl Default for ClassMap {
    fn default() -> Self {
        Self::coco()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coco_map_is_protocols_table() {
        let map = ClassMap::coco();
        assert_eq!(map.len(), 80);
        let ours: Vec<(usize, u8)> = (0..80).filter(|&k| map.id(k) != 0).map(|k| (k, map.id(k))).collect();
        let expected: Vec<(usize, u8)> =
            [56, 57, 58, 59, 60, 61, 62, 63, 68, 69, 71, 72, 74, 75].into_iter().zip(1..=14).collect();
        assert_eq!(ours, expected);
        assert_eq!(map.id(0), 0, "person is not one of ours");
        assert_eq!(map.id(73), 0, "book is not one of ours");
        assert_eq!(map.id(80), 0, "out of range");
    }

    #[test]
    fn custom_maps_are_checked() {
        assert!(ClassMap::from_ids(vec![0, 3, 14]).is_ok());
        assert!(matches!(ClassMap::from_ids(vec![15]), Err(SegmentError::Config { .. })));
        assert!(ClassMap::from_ids(Vec::new()).is_err());
    }
}
