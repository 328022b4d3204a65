//! The paper's Fig. 1 for a memory: the fused O2M of the path coloured by the most likely class,
//! with the nodes, the edges and the start drawn over it.

use crate::{Memory, Result};
use tlo2m_core::Se2;
use tlo2m_mapping::{MAX_PX_PER_CELL, MapImage, Overlay, o2m_image_with};

/// Colours of the overlay: nodes (cyan), edges (blue), the start (dark blue).
const NODE_SRGB: [u8; 3] = [0, 200, 220];
const EDGE_SRGB: [u8; 3] = [40, 90, 230];
const START_SRGB: [u8; 3] = [10, 20, 160];

/// Cells of the fused map at most (its side is capped so that a long walk still draws).
const MAX_CELLS: usize = 2048;

impl Memory {
    /// Draws the memory like the paper's Fig. 1, `px_per_cell` pixels per map cell (1 to
    /// [`MAX_PX_PER_CELL`]); `None` for a memory without nodes; an error when the image would
    /// pass the memory budget ([`tlo2m_core::budget`]: a long walk at many pixels a cell).
    pub fn image(&self, px_per_cell: usize) -> Result<Option<MapImage>> {
        let Some((fused, walk_from_map)) = self.path_map(MAX_CELLS)? else {
            return Ok(None);
        };
        let s = px_per_cell.clamp(1, MAX_PX_PER_CELL);
        let (w, h) = (fused.grid().width * s, fused.grid().height * s);
        tlo2m_core::budget::bytes_usize(|| format!("a {w} × {h} px map image ({s} px a cell)"), &[w, h, 3])?;
        let to_map = |p: Se2| {
            let q = walk_from_map.inverse().compose(&p);
            (q.x, q.z)
        };
        let mut overlay = Overlay {
            origin_marker: false,
            legend: vec![
                ("node".into(), NODE_SRGB),
                ("edge".into(), EDGE_SRGB),
                ("start".into(), START_SRGB),
            ],
            ..Overlay::default()
        };
        for e in &self.edges {
            overlay.lines.push((to_map(self.nodes[e.from].pose), to_map(self.nodes[e.to].pose), EDGE_SRGB));
        }
        for n in &self.nodes {
            overlay.dots.push((to_map(n.pose), 0.12, NODE_SRGB));
        }
        overlay.dots.push((to_map(self.nodes[0].pose), 0.16, START_SRGB));
        Ok(Some(o2m_image_with(&fused, px_per_cell, &overlay)))
    }
}
