//! Axis-aligned grids on the floor plane, stored as flat `Vec<T>` indexed `row * width + col`.
//! Column grows with world X, row grows with world Z.

use serde::{Deserialize, Serialize};

/// Placement of a floor grid in the world: cell (col, row) covers
/// `[min_x + col·cell_m, min_x + (col+1)·cell_m) × [min_z + row·cell_m, …)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// World X of the grid's lower edge, metres.
    pub min_x: f64,
    /// World Z of the grid's lower edge, metres.
    pub min_z: f64,
    /// Cell edge, metres.
    pub cell_m: f64,
    /// Number of columns (along X).
    pub width: usize,
    /// Number of rows (along Z).
    pub height: usize,
}

impl GridSpec {
    /// A grid covering `[min_x, max_x] × [min_z, max_z]` with cells of `cell_m`.
    pub fn covering(min_x: f64, min_z: f64, max_x: f64, max_z: f64, cell_m: f64) -> Self {
        let width = (((max_x - min_x) / cell_m).ceil() as usize).max(1);
        let height = (((max_z - min_z) / cell_m).ceil() as usize).max(1);
        Self { min_x, min_z, cell_m, width, height }
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True for a grid without cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell holding world point (x, z), `None` outside the grid.
    pub fn cell_of(&self, x: f64, z: f64) -> Option<(usize, usize)> {
        let c = ((x - self.min_x) / self.cell_m).floor();
        let r = ((z - self.min_z) / self.cell_m).floor();
        if c >= 0.0 && r >= 0.0 && (c as usize) < self.width && (r as usize) < self.height {
            Some((c as usize, r as usize))
        } else {
            None
        }
    }

    /// Flat index of a cell.
    pub fn index(&self, col: usize, row: usize) -> usize {
        row * self.width + col
    }

    /// The (col, row) of a flat index.
    pub fn cell_from_index(&self, i: usize) -> (usize, usize) {
        (i % self.width, i / self.width)
    }

    /// World (x, z) of a cell's centre.
    pub fn center(&self, col: usize, row: usize) -> (f64, f64) {
        (self.min_x + (col as f64 + 0.5) * self.cell_m, self.min_z + (row as f64 + 0.5) * self.cell_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_round_trip() {
        let g = GridSpec::covering(-2.0, -1.0, 3.0, 4.0, 0.05);
        assert_eq!(g.width, 100);
        assert_eq!(g.height, 100);
        for (c, r) in [(0, 0), (99, 99), (10, 57)] {
            let (x, z) = g.center(c, r);
            assert_eq!(g.cell_of(x, z), Some((c, r)));
            assert_eq!(g.cell_from_index(g.index(c, r)), (c, r));
        }
        assert_eq!(g.cell_of(-2.01, 0.0), None);
        assert_eq!(g.cell_of(0.0, 4.01), None);
    }
}
