//! The inverse sensor model (paper §III-B; docs/protocol.md, "Maps"), in two passes: one observation
//! first marks, per cell, what it saw there ([`Marks`]: free, obstacle return, any return, the
//! classes of its returns), then each touched cell gets one log-odds update per channel. Marking
//! before updating makes an observation count once per cell however many pixels land there, so a
//! near wall hit by thirty pixels is not thirty times as certain as a far one hit by two, and it
//! lets the fast panorama path and the per-pixel reference produce the same map.
//!
//! Per return, with the sensor at S and the return at P (both in the body frame, Y up):
//! - the part of the segment S→P whose height lies in the obstacle band is seen through: its
//!   cells are free (for a camera at the top of the band: from the agent to the return, or to
//!   where the ray drops below the band), ending half a cell diagonal short of an obstacle return;
//!   for panoramas the free part covers the column's azimuth sector, for other clouds the
//!   segment's line (see [`PanoramaScratch::mark_panorama`], [`marks_from_points`]);
//! - a return inside the band marks its cell occupied; a return below it (the floor) marks its
//!   cell free; a return above it (high walls, the ceiling) says nothing about obstacles;
//! - a return with a class marks that class in its cell, at any height (the paper sums the point
//!   cloud over height, so a vase on a table gives the cell both classes);
//! - a return beyond `max_range_m` is not a hit; its ray is traced as free up to that range.
//!
//! Then per touched cell: occupancy rises if any obstacle return fell in it, else falls if it was
//! seen free (an obstacle return wins over free space of the same observation); each class rises
//! if a return of that class fell in it, else falls, for every cell seen at all.
//!
//! Open question, semantics kept for now: free space is decided per ray, not per cell column, so
//! a ray that passes under a table top (inside the band, below the top) sees the cells under the
//! table free although the top above it, in the same cells and in the band, blocks the agent;
//! only an obstacle return of the same observation in the cell (the top's edge, a leg) wins.
//! Under-table cells can therefore read free where the agent cannot go.
//!
//! The parts: `marks` (the marks, the per-return rules, the point-cloud reference path), `polar`
//! (cells as a sensor sees them), `panorama` and `pinhole` (the two image paths), `geometry` (fast
//! planar arithmetic).
//!
//! [`Marks`]: marks::Marks

mod geometry;
mod marks;
mod panorama;
mod pinhole;
mod polar;

#[cfg(test)]
mod tests;

pub(crate) use geometry::Rigid2;
pub(crate) use marks::marks_from_points;
pub(crate) use panorama::{PanoramaScratch, marks_from_panorama_reference};
pub(crate) use pinhole::{PinholeScratch, marks_from_pinhole_reference};
