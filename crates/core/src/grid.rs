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

/// The geometry of an agent-centred local map (an O2M, a matching input): `width × height`
/// square cells of `cell_m`, laid in the body frame of the map's reference pose (X right, Z
/// backwards, so the agent faces −Z, towards row 0). Column `c` covers body x in
/// `[(c − width/2)·cell_m, (c + 1 − width/2)·cell_m)`, row `r` covers body z in
/// `[(r − height/2)·cell_m, …)`: the reference pose sits at the corner shared by the four central
/// cells. Values are stored row-major, `r * width + c`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LocalGrid {
    /// Columns (along body X).
    pub width: usize,
    /// Rows (along body Z).
    pub height: usize,
    /// Cell edge in millimetres (an integer, so that the type is `Eq` and exact on disk).
    pub cell_mm: u32,
}

impl LocalGrid {
    /// A grid of `width × height` cells of `cell_m` metres (rounded to a millimetre).
    pub fn new(width: usize, height: usize, cell_m: f64) -> Self {
        Self { width, height, cell_mm: (cell_m * 1000.0).round().max(1.0) as u32 }
    }

    /// Cell edge, metres.
    pub fn cell_m(&self) -> f64 {
        self.cell_mm as f64 / 1000.0
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True for a grid without cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Continuous cell coordinates (col, row) of a body-frame point (x, z): cell (c, r)'s centre
    /// is at (c + ½, r + ½).
    pub fn cell_coords(&self, x: f64, z: f64) -> (f64, f64) {
        let s = self.cell_m();
        (x / s + self.width as f64 / 2.0, z / s + self.height as f64 / 2.0)
    }

    /// The cell holding body-frame point (x, z), `None` outside the grid.
    pub fn cell_of(&self, x: f64, z: f64) -> Option<(usize, usize)> {
        let (c, r) = self.cell_coords(x, z);
        let (c, r) = (c.floor(), r.floor());
        (c >= 0.0 && r >= 0.0 && (c as usize) < self.width && (r as usize) < self.height)
            .then_some((c as usize, r as usize))
    }

    /// Body-frame (x, z) of a cell's centre.
    pub fn center(&self, col: usize, row: usize) -> (f64, f64) {
        let s = self.cell_m();
        ((col as f64 + 0.5 - self.width as f64 / 2.0) * s, (row as f64 + 0.5 - self.height as f64 / 2.0) * s)
    }
}

#[cfg(test)]
mod local_grid_tests {
    use super::*;

    #[test]
    fn origin_is_at_the_centre_corner() {
        let g = LocalGrid::new(128, 128, 0.05);
        assert_eq!(g.cell_of(0.0, 0.0), Some((64, 64)));
        assert_eq!(g.cell_of(-0.001, -0.001), Some((63, 63)));
        assert_eq!(g.center(64, 64), (0.025, 0.025));
        assert_eq!(g.cell_of(3.2, 0.0), None);
        assert_eq!(g.cell_of(-3.2, 0.0), Some((0, 64)));
        let (c, r) = g.center(10, 100);
        assert_eq!(g.cell_of(c, r), Some((10, 100)));
    }
}
