//! The detector model: what a COCO-trained Mask R-CNN would report for a panorama, made from the
//! renderer's ground-truth class and instance masks (docs/protocol.md, "Sensor").
//!
//! The paper ran Mask R-CNN on its RGB images; rendering realistically enough for a real network is
//! out of scope, so [`Detector::Model`] degrades the ground truth the way such a detector errs, per
//! visible instance, with its own random stream (so one object's fate does not depend on which
//! other objects are in view):
//!
//! 1. **Misses.** An instance of angular area `A` (square degrees) and median range `d` is
//!    detected with probability
//!    `max_recall · σ(area_slope · ln(A / half_recall_area_deg2) − distance_logit_per_m · max(0, d − distance_free_m))`.
//!    Size is measured in angle, not pixels, so the rates do not change with the panorama's
//!    resolution. The distance term stands for what angular size alone misses at range (fewer
//!    visible details, more partial occlusion and clutter around far objects).
//! 2. **Confusions.** A detected instance is reported as a look-alike class (a fixed table,
//!    [`confusable_with`]) with probability `confusion_prob`.
//! 3. **Mask borders.** Its mask is eroded (`erode_prob`) or dilated (`dilate_prob`) by one
//!    pixel in the 4-neighbourhood; erosion is skipped where it would remove more than
//!    `max_erosion_loss` of the mask (Mask R-CNN's coarse 28 × 28 masks blur borders, they do
//!    not shrink small objects to nothing). The panorama wraps horizontally: column `W − 1`
//!    neighbours column 0; the top and bottom rows have no neighbours beyond the image.
//! 4. **False positives.** A visible clutter instance (unlabelled furniture: cabinets, wardrobes,
//!    shelves, boxes) of at least `false_positive_min_area_deg2` is labelled with probability
//!    `clutter_false_positive_prob`, wholly or (`false_positive_part_prob`) only its upper or
//!    lower half, with a class drawn from [`CLUTTER_FALSE_POSITIVE_CLASSES`]; and with
//!    probability `spurious_blob_prob` per frame a small blob of a small-object class
//!    ([`SPURIOUS_BLOB_CLASSES`]) appears on some surface.
//!
//! [`Detector::Oracle`] returns the ground truth. [`DetectorStats`] measures what a detector did
//! over many frames, with COCO's size buckets.
//!
//! # Default rates
//!
//! COCO's buckets are in pixels of ~640 × 480 photos with a ~60° horizontal field of view
//! (≈ 10.7 px/°): small < 32² px ≈ 3° × 3° = 9 deg², large > 96² px ≈ 9° × 9° = 81 deg². One pixel
//! of the default 256 × 64 panorama is 1.41° × 1.41° ≈ 2 deg² at the horizon, so small objects
//! cover 1–4 pixels and large ones more than ~40. Mask R-CNN (R50-FPN) recalls on COCO roughly
//! 0.3–0.5 of small, 0.6–0.8 of medium and 0.7–0.95 of large objects (AR over IoU 0.5:0.95 at
//! the low end, at IoU 0.5 at the high end), and the indoor classes here (chair, potted plant,
//! vase, clock) are among its weaker ones. The defaults (`half_recall_area_deg2` = 4,
//! `area_slope` = 1.2, `max_recall` = 0.98, no distance penalty up to 3 m, then 0.15 logit/m)
//! give detection probabilities:
//!
//! | area (deg²)      | 2    | 4    | 9    | 20   | 50   | 81   | 200  | 400  |
//! |------------------|------|------|------|------|------|------|------|------|
//! | range ≤ 3 m      | 0.30 | 0.49 | 0.71 | 0.86 | 0.94 | 0.95 | 0.97 | 0.98 |
//! | range 6 m        | 0.21 | 0.38 | 0.62 | 0.80 | 0.91 | 0.94 | 0.97 | 0.97 |
//! | range 9 m        | 0.15 | 0.28 | 0.51 | 0.72 | 0.88 | 0.92 | 0.96 | 0.97 |
//!
//! so small objects are missed 30–85 % of the time, medium ones 5–50 %, large near ones 2–5 %.
//! Other defaults: confusion 6 % (COCO error analyses attribute a few per cent of detections to
//! similar classes), erosion 25 % and dilation 25 % of instances, clutter false positives on 8 %
//! of clutter instances of at least 20 deg² (half of them partial), a spurious blob in 5 % of
//! frames. The unit tests pin these numbers.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use tlo2m_core::{Equirect, NUM_CLASSES, ObjectClass, Pinhole, Rng};

use crate::scene::{ObjectKind, Scene};

/// Upper bound (exclusive) of COCO's "small" bucket, square degrees (32² px at ≈ 10.7 px/°).
pub const SMALL_MAX_AREA_DEG2: f64 = 9.0;
/// Upper bound (exclusive) of COCO's "medium" bucket, square degrees (96² px at ≈ 10.7 px/°).
pub const MEDIUM_MAX_AREA_DEG2: f64 = 81.0;

/// Fraction of an instance's pixels that one output class must cover for [`DetectorStats`] to
/// count the instance as detected (as that class); a stand-in for COCO's IoU ≥ 0.5 match.
pub const DETECTED_MIN_FRACTION: f64 = 0.5;
/// Fraction of a clutter instance's pixels that must carry some class for [`DetectorStats`] to
/// count a false positive (lower than [`DETECTED_MIN_FRACTION`]: a partial label is an error too).
pub const FALSE_POSITIVE_MIN_FRACTION: f64 = 0.25;

/// Classes a clutter instance is mistaken for, with their probabilities. The model only knows the
/// object is unlabelled furniture (cabinets, wardrobes, shelves, boxes), so the distribution is
/// over what such boxy furniture looks like: tall fronts → refrigerator, low cabinets with doors →
/// oven, boxes on shelves → microwave, dark panels and bookshelves → tv, counter and desk tops →
/// dining table, and now and then a seat.
pub const CLUTTER_FALSE_POSITIVE_CLASSES: [(ObjectClass, f64); 7] = [
    (ObjectClass::Refrigerator, 0.25),
    (ObjectClass::Oven, 0.15),
    (ObjectClass::Microwave, 0.15),
    (ObjectClass::Tv, 0.15),
    (ObjectClass::DiningTable, 0.15),
    (ObjectClass::Chair, 0.10),
    (ObjectClass::Couch, 0.05),
];

/// Classes of spurious blobs, with their probabilities: the small-object classes a detector
/// hallucinates on texture (a round pattern → clock, a vertical one → vase or plant …).
pub const SPURIOUS_BLOB_CLASSES: [(ObjectClass, f64); 6] = [
    (ObjectClass::Vase, 0.25),
    (ObjectClass::Clock, 0.20),
    (ObjectClass::PottedPlant, 0.20),
    (ObjectClass::Laptop, 0.15),
    (ObjectClass::Tv, 0.10),
    (ObjectClass::Chair, 0.10),
];

/// The look-alike classes a detected instance of `class` may be reported as, with their
/// probabilities given a confusion (empty: the class is not confused, only missed). Pairs that
/// share shape and context: seats (chair ↔ couch ↔ bed), screens (tv ↔ laptop, tv ↔ microwave),
/// kitchen appliances (microwave ↔ oven ← refrigerator), bathroom ceramics (sink ↔ toilet), and
/// pots (potted plant ↔ vase). Dining tables and clocks have no look-alike among the 14.
pub fn confusable_with(class: ObjectClass) -> &'static [(ObjectClass, f64)] {
    use ObjectClass::*;
    match class {
        Chair => &[(Couch, 1.0)],
        Couch => &[(Chair, 0.6), (Bed, 0.4)],
        PottedPlant => &[(Vase, 1.0)],
        Bed => &[(Couch, 1.0)],
        DiningTable => &[],
        Toilet => &[(Sink, 1.0)],
        Tv => &[(Laptop, 0.6), (Microwave, 0.4)],
        Laptop => &[(Tv, 1.0)],
        Microwave => &[(Oven, 0.7), (Tv, 0.3)],
        Oven => &[(Microwave, 1.0)],
        Sink => &[(Toilet, 1.0)],
        Refrigerator => &[(Oven, 1.0)],
        Clock => &[],
        Vase => &[(PottedPlant, 1.0)],
    }
}

/// Parameters of [`Detector::Model`]; the defaults and why they were chosen are in the module docs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DetectorConfig {
    /// Angular area (deg²) at which a near instance is detected with probability
    /// `max_recall / 2`. Default 4 (two pixels of the default panorama).
    pub half_recall_area_deg2: f64,
    /// Slope of the detection logit per unit of `ln(area)`. Default 1.2.
    pub area_slope: f64,
    /// Detection probability of arbitrarily large, near instances. Default 0.98.
    pub max_recall: f64,
    /// Range (m) up to which distance costs nothing. Default 3.
    pub distance_free_m: f64,
    /// Detection logit lost per metre of median range beyond `distance_free_m`. Default 0.15.
    pub distance_logit_per_m: f64,
    /// Probability that a detected instance is reported as a look-alike class. Default 0.06.
    pub confusion_prob: f64,
    /// Probability that a detected instance's mask is eroded by one pixel. Default 0.25.
    pub erode_prob: f64,
    /// Probability that a detected instance's mask is dilated by one pixel. Default 0.25.
    pub dilate_prob: f64,
    /// Largest fraction of a mask that erosion may remove; beyond it the mask is kept whole.
    /// Default 0.5.
    pub max_erosion_loss: f64,
    /// Probability that a visible clutter instance is labelled. Default 0.08.
    pub clutter_false_positive_prob: f64,
    /// Smallest angular area (deg²) of a clutter instance that can be labelled. Default 20.
    pub false_positive_min_area_deg2: f64,
    /// Probability that a clutter false positive covers only the upper or lower half of the
    /// instance rather than all of it. Default 0.5.
    pub false_positive_part_prob: f64,
    /// Probability per frame of a small spurious blob. Default 0.05.
    pub spurious_blob_prob: f64,
    /// Factor on every miss rate: an instance is missed with probability
    /// `min(1, miss_rate_factor · (1 − p))` for the detection probability `p` of step 1. Default 1
    /// (left out of a config that has it); 2 for [`DetectorConfig::degraded`].
    #[serde(skip_serializing_if = "is_one")]
    pub miss_rate_factor: f64,
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

impl Default for DetectorConfig {
    fn default() -> Self {
        Self {
            half_recall_area_deg2: 4.0,
            area_slope: 1.2,
            max_recall: 0.98,
            distance_free_m: 3.0,
            distance_logit_per_m: 0.15,
            confusion_prob: 0.06,
            erode_prob: 0.25,
            dilate_prob: 0.25,
            max_erosion_loss: 0.5,
            clutter_false_positive_prob: 0.08,
            false_positive_min_area_deg2: 20.0,
            false_positive_part_prob: 0.5,
            spurious_blob_prob: 0.05,
            miss_rate_factor: 1.0,
        }
    }
}

impl DetectorConfig {
    /// A worse detector (the fault `--detector degraded`): the default rates with every miss
    /// rate doubled and confusions twice as likely (0.12).
    pub fn degraded() -> Self {
        let base = Self::default();
        Self { miss_rate_factor: 2.0, confusion_prob: 2.0 * base.confusion_prob, ..base }
    }

    /// Probability that an instance of angular area `area_deg2` at median range `range_m` is
    /// detected (step 1 of the module docs).
    pub fn detection_probability(&self, area_deg2: f64, range_m: f64) -> f64 {
        if area_deg2.is_nan() || area_deg2 <= 0.0 {
            return 0.0;
        }
        let size_logit =
            self.area_slope * (area_deg2 / self.half_recall_area_deg2.max(f64::MIN_POSITIVE)).ln();
        let distance_logit = self.distance_logit_per_m * (range_m - self.distance_free_m).max(0.0);
        let p = self.max_recall / (1.0 + (distance_logit - size_logit).exp());
        let p = 1.0 - (self.miss_rate_factor * (1.0 - p)).min(1.0);
        if p.is_nan() { 0.0 } else { p.clamp(0.0, 1.0) }
    }
}

/// The geometry of a rendered image: a panorama (its columns wrap around) or a pinhole view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FrameGeometry {
    /// An equirectangular panorama.
    Panorama(Equirect),
    /// A pinhole image.
    Pinhole(Pinhole),
}

impl From<Equirect> for FrameGeometry {
    fn from(camera: Equirect) -> Self {
        Self::Panorama(camera)
    }
}

impl FrameGeometry {
    /// Columns.
    pub fn width(&self) -> usize {
        match self {
            Self::Panorama(c) => c.width,
            Self::Pinhole(c) => c.width,
        }
    }

    /// Rows.
    pub fn height(&self) -> usize {
        match self {
            Self::Panorama(c) => c.height,
            Self::Pinhole(c) => c.height,
        }
    }

    /// Solid angle of each pixel, square degrees, row-major.
    fn pixel_areas_deg2(&self) -> Vec<f64> {
        match self {
            Self::Panorama(c) => {
                let rows = row_areas_deg2(c);
                rows.iter().flat_map(|&a| std::iter::repeat_n(a, c.width)).collect()
            }
            Self::Pinhole(c) => {
                // dΩ = dA cos³θ / f²: the pixel's area over its distance squared, foreshortened.
                let deg2_per_sr = (180.0 / std::f64::consts::PI).powi(2);
                let (fx, fy) = (f64::from(c.fx), f64::from(c.fy));
                (0..c.height)
                    .flat_map(|j| (0..c.width).map(move |i| (i, j)))
                    .map(|(i, j)| {
                        let x = (i as f64 + 0.5 - f64::from(c.cx)) / fx;
                        let y = (j as f64 + 0.5 - f64::from(c.cy)) / fy;
                        deg2_per_sr / (fx * fy) * (1.0 + x * x + y * y).powf(-1.5)
                    })
                    .collect()
            }
        }
    }

    /// The 4-neighbours of pixel `i`: left and right wrap around a panorama's seam and stop at
    /// a pinhole image's edge, up and down stop at the edge.
    fn neighbours4(&self, i: usize) -> impl Iterator<Item = usize> + use<> {
        let (w, h) = (self.width(), self.height());
        let wraps = matches!(self, Self::Panorama(_));
        let (u, v) = (i % w, i / w);
        let left = if wraps { Some(v * w + (u + w - 1) % w) } else { (u > 0).then(|| i - 1) };
        let right = if wraps { Some(v * w + (u + 1) % w) } else { (u + 1 < w).then_some(i + 1) };
        let up = (v > 0).then(|| i - w);
        let down = (v + 1 < h).then_some(i + w);
        [left, right, up, down].into_iter().flatten()
    }
}

/// What the renderer knows about one image: its geometry and per-pixel ground truth, all
/// `width × height` long, row-major (`v * width + u`).
///
/// Slices shorter than that are read as if padded with zeros (no return, no class, nothing), so
/// a caller's mistake degrades the output rather than panicking.
#[derive(Clone, Copy, Debug)]
pub struct GroundTruthFrame<'a> {
    /// The image's geometry (sets each pixel's solid angle and its neighbours).
    pub camera: FrameGeometry,
    /// Range along each pixel's ray, metres; 0 where nothing was hit.
    pub depth_m: &'a [f32],
    /// Ground-truth class id of each pixel (0 none, 1..=14).
    pub class_gt: &'a [u8],
    /// Instance of each pixel: 0 nothing, otherwise object id + 1 (an index into
    /// [`Scene::objects`] plus one).
    pub instance_gt: &'a [u32],
    /// Per object id: whether it is clutter (see [`clutter_flags`]); missing entries are not.
    pub is_clutter: &'a [bool],
}

/// Per object of `scene`: whether it is [`ObjectKind::Clutter`], for [`GroundTruthFrame::is_clutter`].
pub fn clutter_flags(scene: &Scene) -> Vec<bool> {
    scene.objects.iter().map(|o| o.kind == ObjectKind::Clutter).collect()
}

/// The detector applied to ground-truth masks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Detector {
    /// Ground truth, unchanged.
    Oracle,
    /// The Mask R-CNN-like model of the module docs.
    Model(DetectorConfig),
    /// No detector at all: every pixel unlabelled (the O2M keeps occupancy only).
    Off,
}

impl Default for Detector {
    /// The model with its default rates.
    fn default() -> Self {
        Self::Model(DetectorConfig::default())
    }
}

impl Detector {
    /// Per-pixel class ids (0 none, 1..=14) that the detector reports for `frame`; deterministic
    /// given `rng`'s state. Ids above 14 in the ground truth are read as 0.
    pub fn detect(&self, frame: &GroundTruthFrame, rng: &mut Rng) -> Vec<u8> {
        match self {
            Self::Oracle => {
                let n = frame.camera.width() * frame.camera.height();
                (0..n).map(|i| sanitized_class(frame.class_gt.get(i).copied().unwrap_or(0))).collect()
            }
            Self::Model(config) => detect_model(config, frame, rng),
            Self::Off => vec![0; frame.camera.width() * frame.camera.height()],
        }
    }
}

fn sanitized_class(id: u8) -> u8 {
    if ObjectClass::from_id(id).is_some() { id } else { 0 }
}

/// One visible instance of a frame.
struct Instance {
    id: u32,
    /// Its pixels, in raster order.
    pixels: Vec<usize>,
    area_deg2: f64,
    /// Median range over its pixels with a return, metres (0 if none).
    median_range_m: f64,
    /// Majority ground-truth class, if any of its pixels carries one.
    class: Option<ObjectClass>,
}

/// The visible instances of a frame in order of first appearance (raster order), so that the
/// result does not depend on hash order.
fn instances_of(frame: &GroundTruthFrame) -> Vec<Instance> {
    let area = frame.camera.pixel_areas_deg2();
    let mut index_of: HashMap<u32, usize> = HashMap::new();
    let mut pixels: Vec<(u32, Vec<usize>, [u32; NUM_CLASSES + 1], f64)> = Vec::new();
    for (i, &pixel_area) in area.iter().enumerate() {
        let id = frame.instance_gt.get(i).copied().unwrap_or(0);
        if id == 0 {
            continue;
        }
        let k = *index_of.entry(id).or_insert_with(|| {
            pixels.push((id, Vec::new(), [0; NUM_CLASSES + 1], 0.0));
            pixels.len() - 1
        });
        let entry = &mut pixels[k];
        entry.1.push(i);
        entry.2[sanitized_class(frame.class_gt.get(i).copied().unwrap_or(0)) as usize] += 1;
        entry.3 += pixel_area;
    }
    pixels
        .into_iter()
        .map(|(id, pixels, class_counts, area_deg2)| {
            let mut ranges: Vec<f32> = pixels
                .iter()
                .filter_map(|&i| frame.depth_m.get(i).copied())
                .filter(|d| d.is_finite() && *d > 0.0)
                .collect();
            let median_range_m = if ranges.is_empty() {
                0.0
            } else {
                let mid = ranges.len() / 2;
                *ranges.select_nth_unstable_by(mid, f32::total_cmp).1 as f64
            };
            let (best, count) = (1..=NUM_CLASSES)
                .map(|c| (c, class_counts[c]))
                .max_by_key(|&(c, n)| (n, std::cmp::Reverse(c)))
                .unwrap_or((0, 0));
            let class = if count > 0 { ObjectClass::from_id(best as u8) } else { None };
            Instance { id, pixels, area_deg2, median_range_m, class }
        })
        .collect()
}

/// Solid angle of one pixel of each row, square degrees: `Δazimuth · (sin e_top − sin e_bottom)`.
fn row_areas_deg2(camera: &Equirect) -> Vec<f64> {
    let deg2_per_sr = (180.0 / std::f64::consts::PI).powi(2);
    let d_az = std::f64::consts::TAU / camera.width.max(1) as f64;
    let top = camera.elev_top_rad as f64;
    let span = (camera.elev_top_rad - camera.elev_bottom_rad) as f64;
    let h = camera.height.max(1) as f64;
    (0..camera.height)
        .map(|v| {
            let e0 = top - v as f64 * span / h;
            let e1 = top - (v + 1) as f64 * span / h;
            (d_az * (e0.sin() - e1.sin())).abs() * deg2_per_sr
        })
        .collect()
}

/// The pixels of `pixels` (all of instance `id`) whose 4-neighbours all belong to `id`.
fn eroded(pixels: &[usize], id: u32, instance_gt: &[u32], camera: &FrameGeometry) -> Vec<usize> {
    pixels
        .iter()
        .copied()
        .filter(|&i| camera.neighbours4(i).all(|j| instance_gt.get(j).copied().unwrap_or(0) == id))
        .collect()
}

/// A class drawn from a weighted list.
fn pick(rng: &mut Rng, weighted: &[(ObjectClass, f64)]) -> Option<ObjectClass> {
    let total: f64 = weighted.iter().map(|(_, p)| p.max(0.0)).sum();
    if weighted.is_empty() || total <= 0.0 {
        return None;
    }
    let mut x = rng.unit() * total;
    for &(class, p) in weighted {
        x -= p.max(0.0);
        if x < 0.0 {
            return Some(class);
        }
    }
    weighted.last().map(|&(c, _)| c)
}

fn detect_model(config: &DetectorConfig, frame: &GroundTruthFrame, rng: &mut Rng) -> Vec<u8> {
    let (w, h) = (frame.camera.width(), frame.camera.height());
    let mut out = vec![0u8; w * h];
    // One draw from the caller's stream seeds every instance's own stream.
    let frame_seed = rng.next_u64();
    let mut dilations: Vec<(Vec<usize>, u8)> = Vec::new();
    for instance in instances_of(frame) {
        let mut irng = Rng::derived(frame_seed, u64::from(instance.id));
        if let Some(class) = instance.class {
            if !irng.chance(config.detection_probability(instance.area_deg2, instance.median_range_m)) {
                continue;
            }
            let reported = if irng.chance(config.confusion_prob) {
                pick(&mut irng, confusable_with(class)).unwrap_or(class)
            } else {
                class
            };
            let border = irng.unit();
            let mut mask = instance.pixels;
            if border < config.erode_prob {
                let kept = eroded(&mask, instance.id, frame.instance_gt, &frame.camera);
                if kept.len() as f64 >= (1.0 - config.max_erosion_loss) * mask.len() as f64 {
                    mask = kept;
                }
            }
            for &i in &mask {
                out[i] = reported.id();
            }
            if border >= config.erode_prob && border < config.erode_prob + config.dilate_prob {
                dilations.push((mask, reported.id()));
            }
        } else if frame.is_clutter.get(instance.id as usize - 1).copied().unwrap_or(false)
            && instance.area_deg2 >= config.false_positive_min_area_deg2
            && irng.chance(config.clutter_false_positive_prob)
        {
            let Some(class) = pick(&mut irng, &CLUTTER_FALSE_POSITIVE_CLASSES) else {
                continue;
            };
            let mut mask = instance.pixels;
            if irng.chance(config.false_positive_part_prob) {
                // Rows split at the median row: pixels are in raster order, so it is the middle one's.
                let median_row = mask[mask.len() / 2] / w;
                let upper = irng.chance(0.5);
                mask.retain(|&i| (i / w < median_row) == upper);
            }
            for &i in &mask {
                out[i] = class.id();
            }
        }
    }
    // Dilation after all masks are drawn, and only onto unlabelled pixels, so that a grown border
    // never eats another detection.
    for (mask, class) in &dilations {
        let grown: Vec<usize> =
            mask.iter().flat_map(|&i| frame.camera.neighbours4(i)).filter(|&j| out[j] == 0).collect();
        for j in grown {
            out[j] = *class;
        }
    }
    if rng.chance(config.spurious_blob_prob) {
        spurious_blob(frame, &mut out, rng);
    }
    out
}

/// Paints a plus-shaped blob of a small-object class on an unlabelled pixel with a return.
fn spurious_blob(frame: &GroundTruthFrame, out: &mut [u8], rng: &mut Rng) {
    /// Tries to find a suitable centre before giving up (a frame of sky and detections has none).
    const TRIES: usize = 16;
    let (w, h) = (frame.camera.width(), frame.camera.height());
    let Some(class) = pick(rng, &SPURIOUS_BLOB_CLASSES) else {
        return;
    };
    for _ in 0..TRIES {
        let i = rng.below(w * h);
        if out.get(i) == Some(&0) && frame.depth_m.get(i).is_some_and(|d| *d > 0.0) {
            for j in std::iter::once(i).chain(frame.camera.neighbours4(i)) {
                if out[j] == 0 {
                    out[j] = class.id();
                }
            }
            return;
        }
    }
}

/// COCO's object size buckets, in angular area (see [`SMALL_MAX_AREA_DEG2`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SizeBucket {
    /// Below 9 deg².
    Small,
    /// 9 to 81 deg².
    Medium,
    /// 81 deg² and above.
    Large,
}

impl SizeBucket {
    /// The bucket of an angular area, square degrees.
    pub fn of_area_deg2(area_deg2: f64) -> Self {
        if area_deg2 < SMALL_MAX_AREA_DEG2 {
            Self::Small
        } else if area_deg2 < MEDIUM_MAX_AREA_DEG2 {
            Self::Medium
        } else {
            Self::Large
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Counts of what a detector did over frames, accumulated by [`DetectorStats::add_frame`].
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DetectorStats {
    /// Visible labelled instances per [`SizeBucket`] (small, medium, large).
    pub instances: [u64; 3],
    /// Of those, how many were detected: one class covers at least [`DETECTED_MIN_FRACTION`] of
    /// the instance's pixels.
    pub detected: [u64; 3],
    /// Detected instances reported with a wrong class.
    pub confused: u64,
    /// Visible clutter instances.
    pub clutter_instances: u64,
    /// Clutter instances with at least [`FALSE_POSITIVE_MIN_FRACTION`] of their pixels labelled.
    pub clutter_false_positives: u64,
    /// Pixels without a ground-truth class.
    pub unlabelled_pixels: u64,
    /// Of those, pixels the detector labelled.
    pub false_positive_pixels: u64,
}

/// Rates summarising [`DetectorStats`] (NaN where nothing was counted).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetectorRates {
    /// Fraction of small instances detected, whatever the class.
    pub recall_small: f64,
    /// Fraction of medium instances detected, whatever the class.
    pub recall_medium: f64,
    /// Fraction of large instances detected, whatever the class.
    pub recall_large: f64,
    /// Fraction of detections reported with a wrong class.
    pub confusion_rate: f64,
    /// Fraction of visible clutter instances (partly) labelled.
    pub false_positive_rate: f64,
    /// Fraction of unlabelled pixels labelled (false-positive instances, spurious blobs, grown
    /// borders).
    pub false_positive_pixel_rate: f64,
}

impl DetectorStats {
    /// Adds one frame: its ground truth and the detector's output for it.
    pub fn add_frame(&mut self, frame: &GroundTruthFrame, detected: &[u8]) {
        let output = |i: usize| sanitized_class(detected.get(i).copied().unwrap_or(0)) as usize;
        for instance in instances_of(frame) {
            let mut counts = [0u64; NUM_CLASSES + 1];
            for &i in &instance.pixels {
                counts[output(i)] += 1;
            }
            let n = instance.pixels.len() as f64;
            if let Some(class) = instance.class {
                let bucket = SizeBucket::of_area_deg2(instance.area_deg2).index();
                self.instances[bucket] += 1;
                let (best, best_count) = (1..=NUM_CLASSES)
                    .map(|c| (c, counts[c]))
                    .max_by_key(|&(c, k)| (k, std::cmp::Reverse(c)))
                    .unwrap_or((0, 0));
                if best_count as f64 >= DETECTED_MIN_FRACTION * n {
                    self.detected[bucket] += 1;
                    if best != class.id() as usize {
                        self.confused += 1;
                    }
                }
            } else if frame.is_clutter.get(instance.id as usize - 1).copied().unwrap_or(false) {
                self.clutter_instances += 1;
                let labelled: u64 = counts[1..].iter().sum();
                if labelled as f64 >= FALSE_POSITIVE_MIN_FRACTION * n {
                    self.clutter_false_positives += 1;
                }
            }
        }
        for i in 0..frame.camera.width() * frame.camera.height() {
            if sanitized_class(frame.class_gt.get(i).copied().unwrap_or(0)) == 0 {
                self.unlabelled_pixels += 1;
                if output(i) != 0 {
                    self.false_positive_pixels += 1;
                }
            }
        }
    }

    /// The rates of the counts so far.
    pub fn rates(&self) -> DetectorRates {
        let ratio = |a: u64, b: u64| {
            if b == 0 { f64::NAN } else { a as f64 / b as f64 }
        };
        DetectorRates {
            recall_small: ratio(self.detected[0], self.instances[0]),
            recall_medium: ratio(self.detected[1], self.instances[1]),
            recall_large: ratio(self.detected[2], self.instances[2]),
            confusion_rate: ratio(self.confused, self.detected.iter().sum()),
            false_positive_rate: ratio(self.clutter_false_positives, self.clutter_instances),
            false_positive_pixel_rate: ratio(self.false_positive_pixels, self.unlabelled_pixels),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic frame: a wall (instance 1, structure) at `wall_m` behind everything, plus
    /// rectangles painted in order. Owns its arrays.
    struct Synthetic {
        camera: Equirect,
        depth: Vec<f32>,
        class: Vec<u8>,
        instance: Vec<u32>,
        clutter: Vec<bool>,
    }

    impl Synthetic {
        fn new(camera: Equirect, wall_m: f32) -> Self {
            let n = camera.width * camera.height;
            Self {
                camera,
                depth: vec![wall_m; n],
                class: vec![0; n],
                instance: vec![1; n],
                clutter: vec![false],
            }
        }

        /// Paints a `cols × rows` rectangle with its top-left corner at (u0, v0), wrapping horizontally; returns its
        /// instance id.
        fn rect(
            &mut self,
            (u0, v0): (usize, usize),
            (cols, rows): (usize, usize),
            range_m: f32,
            class: Option<ObjectClass>,
            clutter: bool,
        ) -> u32 {
            self.clutter.push(clutter);
            let id = self.clutter.len() as u32;
            let w = self.camera.width;
            for v in v0..(v0 + rows).min(self.camera.height) {
                for du in 0..cols {
                    let i = v * w + (u0 + du) % w;
                    self.depth[i] = range_m;
                    self.class[i] = class.map_or(0, ObjectClass::id);
                    self.instance[i] = id;
                }
            }
            id
        }

        fn frame(&self) -> GroundTruthFrame<'_> {
            GroundTruthFrame {
                camera: self.camera.into(),
                depth_m: &self.depth,
                class_gt: &self.class,
                instance_gt: &self.instance,
                is_clutter: &self.clutter,
            }
        }
    }

    /// A random cluttered frame: small, medium and large labelled objects and clutter boxes.
    fn random_frame(rng: &mut Rng) -> Synthetic {
        let mut s = Synthetic::new(Equirect::default(), 6.0);
        for _ in 0..12 {
            let (cols, rows, range) = match rng.below(3) {
                0 => (1 + rng.below(2), 1 + rng.below(2), rng.uniform(1.0, 8.0) as f32),
                1 => (3 + rng.below(4), 3 + rng.below(4), rng.uniform(1.0, 5.0) as f32),
                _ => (8 + rng.below(10), 8 + rng.below(10), rng.uniform(0.8, 2.5) as f32),
            };
            let (u, v) = (rng.below(256), rng.below(64 - rows));
            let clutter = rng.chance(0.3);
            let class = if clutter { None } else { Some(ObjectClass::ALL[rng.below(NUM_CLASSES)]) };
            s.rect((u, v), (cols, rows), range, class, clutter);
        }
        s
    }

    #[test]
    fn oracle_is_identity() {
        let mut rng = Rng::new(1);
        for _ in 0..10 {
            let s = random_frame(&mut rng);
            assert_eq!(Detector::Oracle.detect(&s.frame(), &mut rng), s.class);
        }
    }

    #[test]
    fn the_degraded_detector_misses_twice_as_often_and_the_off_one_reports_nothing() {
        let (base, worse) = (DetectorConfig::default(), DetectorConfig::degraded());
        for (area, range) in [(2.0, 3.0), (9.0, 3.0), (81.0, 6.0), (400.0, 1.0)] {
            let (p, q) = (base.detection_probability(area, range), worse.detection_probability(area, range));
            assert!(
                ((1.0 - q) - (2.0 * (1.0 - p)).min(1.0)).abs() < 1e-12,
                "{area} deg² at {range} m: {p} {q}"
            );
        }
        assert_eq!(worse.confusion_prob, 2.0 * base.confusion_prob);
        // Only the two rates change; the default serialises as before (no factor written).
        assert_eq!(
            DetectorConfig { miss_rate_factor: 1.0, confusion_prob: base.confusion_prob, ..worse },
            base
        );
        assert!(!serde_json::to_string(&base).unwrap().contains("miss_rate_factor"));
        let (mut rng, mut counts) = (Rng::new(3), [DetectorStats::default(), DetectorStats::default()]);
        for _ in 0..200 {
            let s = random_frame(&mut rng);
            for (d, stats) in [Detector::default(), Detector::Model(worse.clone())].iter().zip(&mut counts) {
                stats.add_frame(&s.frame(), &d.detect(&s.frame(), &mut rng.clone()));
            }
            assert!(Detector::Off.detect(&s.frame(), &mut rng).iter().all(|&c| c == 0));
        }
        let (r, w) = (counts[0].rates(), counts[1].rates());
        assert!(w.recall_small < r.recall_small && w.recall_medium < r.recall_medium, "{r:?} {w:?}");
        assert!(w.confusion_rate > 1.5 * r.confusion_rate, "{r:?} {w:?}");
    }

    #[test]
    fn rates_on_synthetic_frames_match_the_documented_ones() {
        let detector = Detector::default();
        let mut stats = DetectorStats::default();
        let mut rng = Rng::new(7);
        for _ in 0..400 {
            let s = random_frame(&mut rng);
            let out = detector.detect(&s.frame(), &mut rng);
            assert!(out.iter().all(|&c| c <= NUM_CLASSES as u8));
            stats.add_frame(&s.frame(), &out);
        }
        let r = stats.rates();
        assert!(stats.instances.iter().all(|&n| n > 300), "{stats:?}");
        assert!((0.2..0.8).contains(&(1.0 - r.recall_small)), "small-object miss rate {r:?}");
        assert!(r.recall_medium > r.recall_small && r.recall_large > r.recall_medium, "{r:?}");
        assert!(r.recall_large > 0.9, "{r:?}");
        assert!((0.01..0.12).contains(&r.confusion_rate), "{r:?}");
        assert!((0.01..0.2).contains(&r.false_positive_rate), "{r:?}");
        assert!(r.false_positive_pixel_rate > 0.0 && r.false_positive_pixel_rate < 0.05, "{r:?}");
    }

    #[test]
    fn large_near_objects_are_detected() {
        let detector = Detector::default();
        let mut stats = DetectorStats::default();
        let mut rng = Rng::new(11);
        for k in 0..500 {
            let mut s = Synthetic::new(Equirect::default(), 5.0);
            s.rect((k % 256, 20), (12, 12), 1.5, Some(ObjectClass::Couch), false);
            let out = detector.detect(&s.frame(), &mut rng);
            stats.add_frame(&s.frame(), &out);
        }
        assert_eq!(stats.instances[SizeBucket::Large.index()], 500);
        assert!(stats.rates().recall_large > 0.9, "{stats:?}");
    }

    #[test]
    fn documented_probabilities() {
        let c = DetectorConfig::default();
        let table = [
            (2.0, 3.0, 0.30),
            (4.0, 3.0, 0.49),
            (9.0, 3.0, 0.71),
            (81.0, 3.0, 0.95),
            (400.0, 3.0, 0.98),
            (4.0, 6.0, 0.38),
            (9.0, 9.0, 0.51),
            (81.0, 9.0, 0.92),
        ];
        for (area, range, p) in table {
            let got = c.detection_probability(area, range);
            assert!((got - p).abs() < 0.006, "area {area} range {range}: {got}");
        }
        assert_eq!(c.detection_probability(0.0, 1.0), 0.0);
        assert_eq!(c.detection_probability(f64::NAN, 1.0), 0.0);
        let weights: f64 = CLUTTER_FALSE_POSITIVE_CLASSES.iter().map(|(_, p)| p).sum();
        assert!((weights - 1.0).abs() < 1e-12);
        let weights: f64 = SPURIOUS_BLOB_CLASSES.iter().map(|(_, p)| p).sum();
        assert!((weights - 1.0).abs() < 1e-12);
        for class in ObjectClass::ALL {
            let table = confusable_with(class);
            assert!(table.iter().all(|&(c, _)| c != class));
            assert!(table.is_empty() || (table.iter().map(|(_, p)| p).sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn same_seed_same_output() {
        let s = random_frame(&mut Rng::new(5));
        let detector = Detector::default();
        let a = detector.detect(&s.frame(), &mut Rng::new(99));
        let b = detector.detect(&s.frame(), &mut Rng::new(99));
        assert_eq!(a, b);
        let outputs: Vec<Vec<u8>> = (0..20).map(|k| detector.detect(&s.frame(), &mut Rng::new(k))).collect();
        assert!(outputs.windows(2).any(|p| p[0] != p[1]), "the seed must matter");
    }

    #[test]
    fn pinhole_pixels_neither_wrap_nor_miss_their_solid_angle() {
        let camera = Pinhole::from_hfov(80, 60, 87f32.to_radians());
        let g = FrameGeometry::Pinhole(camera);
        assert_eq!(g.neighbours4(0).collect::<Vec<_>>(), [1, 80]);
        assert_eq!(g.neighbours4(79).collect::<Vec<_>>(), [78, 159]);
        assert_eq!(g.neighbours4(80 * 59).collect::<Vec<_>>(), [80 * 59 + 1, 80 * 58]);
        // The pixels tile the image's solid angle: 4 asin(sin(a/2) sin(b/2)) for a rectangle of
        // field of view a × b.
        let (a, b) = (87f64.to_radians(), 2.0 * (30.0 / camera.fy as f64).atan());
        let exact = 4.0 * ((a / 2.0).sin() * (b / 2.0).sin()).asin() * (180.0 / std::f64::consts::PI).powi(2);
        let total: f64 = g.pixel_areas_deg2().iter().sum();
        assert!((total / exact - 1.0).abs() < 2e-3, "{total} against {exact} deg²");
        // A panorama's pixels wrap, and its areas are its rows'.
        let p = FrameGeometry::from(Equirect::new(16, 6, 45f32.to_radians()));
        assert_eq!(p.neighbours4(0).collect::<Vec<_>>(), [15, 1, 16]);
        let rows = row_areas_deg2(&Equirect::new(16, 6, 45f32.to_radians()));
        assert_eq!(p.pixel_areas_deg2()[16 * 2 + 5], rows[2]);
    }

    #[test]
    fn erosion_wraps_around_the_seam() {
        let camera = Equirect::new(16, 6, 45f32.to_radians());
        let mut s = Synthetic::new(camera, 5.0);
        // Rows 1..=4 all the way round: with the wrap, columns 0 and 15 are interior.
        let id = s.rect((0, 1), (16, 4), 2.0, Some(ObjectClass::Bed), false);
        let pixels: Vec<usize> = (0..16 * 6).filter(|&i| s.instance[i] == id).collect();
        let kept = eroded(&pixels, id, &s.instance, &camera.into());
        let expected: Vec<usize> = (2 * 16..4 * 16).collect();
        assert_eq!(kept, expected);

        // An object straddling the seam, eroded and dilated at the borders of the image.
        let mut s = Synthetic::new(camera, 5.0);
        let id = s.rect((14, 0), (4, 6), 2.0, Some(ObjectClass::Chair), false);
        let pixels: Vec<usize> = (0..16 * 6).filter(|&i| s.instance[i] == id).collect();
        let kept = eroded(&pixels, id, &s.instance, &camera.into());
        let kept_columns: Vec<usize> = kept.iter().map(|i| i % 16).collect();
        assert!(kept_columns.iter().all(|&u| u == 15 || u == 0), "{kept_columns:?}");
        assert_eq!(kept.len(), 12, "top and bottom rows stay: nothing beyond the image");
        let always = DetectorConfig {
            max_recall: 1.0,
            half_recall_area_deg2: 1e-9,
            dilate_prob: 1.0,
            erode_prob: 0.0,
            spurious_blob_prob: 0.0,
            ..Default::default()
        };
        let out = Detector::Model(always).detect(&s.frame(), &mut Rng::new(3));
        for v in 0..6 {
            let row: Vec<u8> = (0..16).map(|u| out[v * 16 + u]).collect();
            let labelled: Vec<usize> = (0..16).filter(|&u| row[u] != 0).collect();
            assert_eq!(labelled, [0, 1, 2, 13, 14, 15], "row {v}: {row:?}");
        }
        // Ragged inputs do not panic.
        let short = GroundTruthFrame {
            depth_m: &[],
            class_gt: &[3],
            instance_gt: &[5, 5],
            is_clutter: &[],
            camera: camera.into(),
        };
        assert_eq!(Detector::default().detect(&short, &mut Rng::new(1)).len(), 96);
        assert_eq!(Detector::Oracle.detect(&short, &mut Rng::new(1))[..2], [3, 0]);
    }
}
