//! A* on a local map (paper §III-D: "we can plan a path to the subgoal from the current position by
//! using the A* algorithm").
//!
//! The map's cells are free, occupied or unknown. Occupied cells are inflated by the agent's
//! radius (exact Euclidean distance, so the agent's centre may go wherever its disc fits);
//! unknown cells may be crossed — the agent has only seen part of its surroundings — but cost
//! `unknown_cost` times as much as free ones, so plans prefer what was seen. 8-connected, octile
//! heuristic (admissible for these costs, every step costing at least its length).

use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use tlo2m_core::{FloorPoint, LocalGrid};

/// What a cell of the planning grid is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CellState {
    /// Seen free.
    Free,
    /// Seen occupied.
    Occupied,
    /// Never seen.
    Unknown,
}

/// Planner settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlannerConfig {
    /// Agent radius: occupied cells are grown by it, metres.
    pub agent_radius_m: f64,
    /// Cost of crossing an unknown cell relative to a free one (≥ 1).
    pub unknown_cost: f64,
    /// Extra relative cost of a cell within `clearance_margin_m` beyond the radius of an obstacle,
    /// at the radius itself (falls linearly to 0 at the margin): keeps plans off walls.
    pub wall_penalty: f64,
    /// Width of the band beyond the radius where `wall_penalty` applies, metres.
    pub clearance_margin_m: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self { agent_radius_m: 0.18, unknown_cost: 3.0, wall_penalty: 2.0, clearance_margin_m: 0.1 }
    }
}

/// A planned path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Path {
    /// Cell centres from start to goal, in the map's body frame.
    pub waypoints: Vec<FloorPoint>,
    /// Euclidean length along the waypoints, metres.
    pub length_m: f64,
    /// Accumulated cost (free metres count 1, unknown ones `unknown_cost`, …).
    pub cost: f64,
    /// How many waypoints lie in unknown cells.
    pub unknown_cells: usize,
}

/// Distance (metres) from every cell centre to the nearest occupied cell centre
/// (`f64::INFINITY` when nothing is occupied): the exact separable squared EDT of Felzenszwalb &
/// Huttenlocher (2012), linear in the cells. Every value is an integer number of cells squared
/// before the square root, so it equals the brute-force minimum (`obstacle_distance_brute_force`, the tests' oracle)
/// bit for bit.
fn obstacle_distance(grid: &LocalGrid, cells: &[CellState]) -> Vec<f64> {
    let (w, h) = (grid.width, grid.height);
    let g = row_distances(grid, cells);
    let mut out = vec![f64::INFINITY; w * h];
    // Per column, the lower envelope of the parabolas `(r − rr)² + g(rr)²` of its finite sites.
    let mut sites: Vec<(f64, f64)> = Vec::with_capacity(h); // (rr, g(rr)²)
    let mut bounds: Vec<f64> = Vec::with_capacity(h + 1);
    for c in 0..w {
        sites.clear();
        bounds.clear();
        for rr in 0..h {
            let gc = g[rr * w + c];
            if !gc.is_finite() {
                continue;
            }
            let (q, fq) = (rr as f64, gc * gc);
            // Drop the sites whose parabola the new one undercuts from their left boundary on.
            while let Some(&(v, fv)) = sites.last() {
                let s = ((fq + q * q) - (fv + v * v)) / (2.0 * (q - v));
                if bounds.last().is_some_and(|&z| s <= z) {
                    sites.pop();
                    bounds.pop();
                } else {
                    bounds.push(s);
                    break;
                }
            }
            sites.push((q, fq));
        }
        if sites.is_empty() {
            continue;
        }
        // `bounds[i]` separates sites i and i + 1.
        let mut k = 0;
        for r in 0..h {
            let x = r as f64;
            while k < bounds.len() && bounds[k] < x {
                k += 1;
            }
            let (v, fv) = sites[k];
            let d = x - v;
            out[r * w + c] = (d * d + fv).sqrt() * grid.cell_m();
        }
    }
    out
}

/// Per row, the distance in columns from each cell to the nearest occupied cell of its row.
fn row_distances(grid: &LocalGrid, cells: &[CellState]) -> Vec<f64> {
    let w = grid.width;
    let mut g = vec![f64::INFINITY; grid.len()];
    for (row, g) in cells.chunks_exact(w).zip(g.chunks_exact_mut(w)) {
        let mut last: Option<usize> = None;
        for c in 0..w {
            if row[c] == CellState::Occupied {
                last = Some(c);
            }
            if let Some(l) = last {
                g[c] = (c - l) as f64;
            }
        }
        let mut next: Option<usize> = None;
        for c in (0..w).rev() {
            if row[c] == CellState::Occupied {
                next = Some(c);
            }
            if let Some(n) = next {
                g[c] = g[c].min((n - c) as f64);
            }
        }
    }
    g
}

/// The EDT's oracle: min over rows of (row offset² + column distance²), O(w · h²).
#[cfg(test)]
fn obstacle_distance_brute_force(grid: &LocalGrid, cells: &[CellState]) -> Vec<f64> {
    let (w, h) = (grid.width, grid.height);
    let g = row_distances(grid, cells);
    let mut out = vec![f64::INFINITY; w * h];
    for c in 0..w {
        for r in 0..h {
            let mut best = f64::INFINITY;
            for rr in 0..h {
                let gc = g[rr * w + c];
                if gc.is_finite() {
                    let dr = r as f64 - rr as f64;
                    best = best.min(dr * dr + gc * gc);
                }
            }
            out[r * w + c] = best.sqrt() * grid.cell_m();
        }
    }
    out
}

/// Per-cell traversal cost factor (≥ 1), `None` where the agent's disc does not fit.
pub fn inflate(grid: &LocalGrid, cells: &[CellState], config: &PlannerConfig) -> Vec<Option<f64>> {
    let dist = obstacle_distance(grid, cells);
    let margin = config.clearance_margin_m.max(1e-9);
    cells
        .iter()
        .zip(&dist)
        .map(|(state, &d)| {
            if d < config.agent_radius_m {
                return None;
            }
            let base = if *state == CellState::Unknown { config.unknown_cost.max(1.0) } else { 1.0 };
            let near = ((config.agent_radius_m + margin - d) / margin).clamp(0.0, 1.0);
            Some(base + config.wall_penalty.max(0.0) * near)
        })
        .collect()
}

const NEIGHBOURS: [(i64, i64); 8] = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)];

fn octile(a: (i64, i64), b: (i64, i64)) -> f64 {
    let (dx, dz) = ((a.0 - b.0).abs() as f64, (a.1 - b.1).abs() as f64);
    dx.max(dz) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dz)
}

/// Plans from `start` to `goal` (body-frame metres of the map). The start may lie where the
/// agent's disc does not fit (it is there already, the map may be wrong); the goal is moved to
/// the nearest reachable cell within the agent's radius when it does not fit. `None` when the goal
/// is outside the map or unreachable.
pub fn plan(
    grid: &LocalGrid,
    cells: &[CellState],
    start: FloorPoint,
    goal: FloorPoint,
    config: &PlannerConfig,
) -> Option<Path> {
    plan_with(grid, cells, start, goal, config, true)
}

fn plan_with(
    grid: &LocalGrid,
    cells: &[CellState],
    start: FloorPoint,
    goal: FloorPoint,
    config: &PlannerConfig,
    heuristic: bool,
) -> Option<Path> {
    if cells.len() != grid.len() {
        return None;
    }
    let cost = inflate(grid, cells, config);
    search(grid, &cost, start, goal, config, heuristic)
}

/// Dijkstra on the same costs: the reference that A* is tested against.
pub fn dijkstra_reference(
    grid: &LocalGrid,
    cells: &[CellState],
    start: FloorPoint,
    goal: FloorPoint,
    config: &PlannerConfig,
) -> Option<Path> {
    plan_with(grid, cells, start, goal, config, false)
}

fn search(
    grid: &LocalGrid,
    cost: &[Option<f64>],
    start: FloorPoint,
    goal: FloorPoint,
    config: &PlannerConfig,
    heuristic: bool,
) -> Option<Path> {
    let (w, h) = (grid.width as i64, grid.height as i64);
    let s = grid.cell_of(start.x, start.z)?;
    let g0 = grid.cell_of(goal.x, goal.z)?;
    let idx = |c: i64, r: i64| (r * w + c) as usize;
    let (sc, sr) = (s.0 as i64, s.1 as i64);
    // A goal inside an inflated obstacle moves to the nearest fitting cell within the radius.
    let reach = (config.agent_radius_m / grid.cell_m()).ceil() as i64;
    let (gc, gr) = {
        let (gc, gr) = (g0.0 as i64, g0.1 as i64);
        if cost[idx(gc, gr)].is_some() {
            (gc, gr)
        } else {
            let mut best: Option<(i64, (i64, i64))> = None;
            for dr in -reach..=reach {
                for dc in -reach..=reach {
                    let (c, r) = (gc + dc, gr + dr);
                    if c >= 0 && r >= 0 && c < w && r < h && cost[idx(c, r)].is_some() {
                        let d2 = dc * dc + dr * dr;
                        if d2 <= reach * reach && best.is_none_or(|(b, _)| d2 < b) {
                            best = Some((d2, (c, r)));
                        }
                    }
                }
            }
            best?.1
        }
    };
    let n = grid.len();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![u32::MAX; n];
    let mut heap = BinaryHeap::new();
    let start_i = idx(sc, sr);
    g[start_i] = 0.0;
    let hval = |c: i64, r: i64| if heuristic { octile((c, r), (gc, gr)) } else { 0.0 };
    // Costs are non-negative: their bit patterns order like the values.
    heap.push(Reverse((hval(sc, sr).to_bits(), start_i as u32)));
    let goal_i = idx(gc, gr);
    while let Some(Reverse((_, i))) = heap.pop() {
        let i = i as usize;
        if i == goal_i {
            break;
        }
        let (c, r) = ((i as i64) % w, (i as i64) / w);
        for (dc, dr) in NEIGHBOURS {
            let (nc, nr) = (c + dc, r + dr);
            if nc < 0 || nr < 0 || nc >= w || nr >= h {
                continue;
            }
            let j = idx(nc, nr);
            let Some(f) = cost[j] else { continue };
            let step = if dc != 0 && dr != 0 { std::f64::consts::SQRT_2 } else { 1.0 };
            let ng = g[i] + step * f;
            if ng < g[j] - 1e-12 {
                g[j] = ng;
                parent[j] = i as u32;
                heap.push(Reverse(((ng + hval(nc, nr)).to_bits(), j as u32)));
            }
        }
    }
    if !g[goal_i].is_finite() {
        return None;
    }
    let mut cells_path = vec![goal_i];
    let mut cur = goal_i;
    while cur != start_i {
        cur = parent[cur] as usize;
        cells_path.push(cur);
    }
    cells_path.reverse();
    let waypoints: Vec<FloorPoint> =
        cells_path.iter().map(|&i| grid.center(i % grid.width, i / grid.width).into()).collect();
    let length_m = waypoints.windows(2).map(|p| p[0].distance(p[1])).sum();
    let unknown_cells =
        cells_path.iter().filter(|&&i| cost[i].is_some_and(|f| f >= config.unknown_cost.max(1.0))).count();
    Some(Path { waypoints, length_m, cost: g[goal_i] * grid.cell_m(), unknown_cells })
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::Rng;

    fn random_map(rng: &mut Rng, grid: &LocalGrid) -> Vec<CellState> {
        let mut cells = vec![CellState::Free; grid.len()];
        for _ in 0..12 {
            let (c0, r0) = (rng.below(grid.width), rng.below(grid.height));
            let (cw, rh) = (1 + rng.below(8), 1 + rng.below(8));
            for r in r0..(r0 + rh).min(grid.height) {
                for c in c0..(c0 + cw).min(grid.width) {
                    cells[r * grid.width + c] = CellState::Occupied;
                }
            }
        }
        for _ in 0..6 {
            let (c0, r0) = (rng.below(grid.width), rng.below(grid.height));
            for r in r0..(r0 + 10).min(grid.height) {
                for c in c0..(c0 + 10).min(grid.width) {
                    if cells[r * grid.width + c] == CellState::Free {
                        cells[r * grid.width + c] = CellState::Unknown;
                    }
                }
            }
        }
        cells
    }

    #[test]
    fn seeded_astar_costs_equal_dijkstra() {
        let grid = LocalGrid::new(48, 48, 0.05);
        let cfg = PlannerConfig { agent_radius_m: 0.1, ..Default::default() };
        let mut rng = Rng::new(21);
        let mut found = 0;
        for _ in 0..60 {
            let cells = random_map(&mut rng, &grid);
            let p = |rng: &mut Rng| FloorPoint::new(rng.uniform(-1.1, 1.1), rng.uniform(-1.1, 1.1));
            let (a, b) = (p(&mut rng), p(&mut rng));
            let x = plan(&grid, &cells, a, b, &cfg);
            let y = dijkstra_reference(&grid, &cells, a, b, &cfg);
            match (x, y) {
                (Some(x), Some(y)) => {
                    found += 1;
                    assert!((x.cost - y.cost).abs() < 1e-9, "A* {} vs Dijkstra {}", x.cost, y.cost);
                }
                (None, None) => {}
                (x, y) => panic!("A* {x:?} vs Dijkstra {y:?}"),
            }
        }
        assert!(found > 20, "{found}");
    }

    #[test]
    fn linear_edt_equals_the_brute_force_one() {
        // Seeded random grids from empty to dense, odd sizes, one occupied cell, none.
        let mut rng = tlo2m_core::Rng::new(17);
        for (i, &(w, h)) in [(1, 1), (7, 3), (3, 9), (33, 17), (64, 64), (128, 128)].iter().enumerate() {
            let grid = LocalGrid::new(w, h, 0.05);
            for density in [0.0, 0.001, 0.02, 0.2, 0.7, 1.0] {
                let mut cells: Vec<CellState> = (0..grid.len())
                    .map(|_| if rng.unit() < density { CellState::Occupied } else { CellState::Free })
                    .collect();
                if density == 0.001 && i % 2 == 0 {
                    cells.iter_mut().for_each(|c| *c = CellState::Free);
                    let k = rng.below(cells.len());
                    cells[k] = CellState::Occupied;
                }
                let fast = obstacle_distance(&grid, &cells);
                let slow = obstacle_distance_brute_force(&grid, &cells);
                for (k, (a, b)) in fast.iter().zip(&slow).enumerate() {
                    assert!(a.to_bits() == b.to_bits(), "{w}×{h} density {density} cell {k}: {a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn inflation_and_unknown_costs() {
        let grid = LocalGrid::new(60, 60, 0.05);
        let mut cells = vec![CellState::Free; grid.len()];
        // A wall across x = 0 with a 0.5 m gap at z ∈ [1.0, 1.5).
        for r in 0..grid.height {
            let (_, z) = grid.center(30, r);
            if !(1.0..1.5).contains(&z) {
                cells[r * grid.width + 30] = CellState::Occupied;
            }
        }
        let cfg = PlannerConfig::default();
        let p = plan(&grid, &cells, FloorPoint::new(-1.0, 0.0), FloorPoint::new(1.0, 0.0), &cfg).unwrap();
        // Through the gap, never within the radius of the wall.
        assert!(p.waypoints.iter().any(|w| w.z > 1.0 && w.x.abs() < 0.05));
        let inflated = inflate(&grid, &cells, &cfg);
        for (i, wp) in p.waypoints.iter().enumerate() {
            let (c, r) = grid.cell_of(wp.x, wp.z).unwrap();
            assert!(inflated[r * grid.width + c].is_some(), "waypoint {i} inside an inflated wall");
        }
        // A gap narrower than the agent (0.3 m < 0.36 m) closes the way.
        for r in 0..grid.height {
            let (_, z) = grid.center(30, r);
            if !(1.0..1.3).contains(&z) {
                cells[r * grid.width + 30] = CellState::Occupied;
            }
        }
        assert!(plan(&grid, &cells, FloorPoint::new(-1.0, 0.0), FloorPoint::new(1.0, 0.0), &cfg).is_none());
        // Unknown space is crossed only when it pays: a detour through free space of less than
        // `unknown_cost` times the straight unknown line is preferred.
        let mut fog = vec![CellState::Free; grid.len()];
        for r in 0..grid.height {
            for c in 20..40 {
                let (_, z) = grid.center(c, r);
                if z.abs() < 1.0 {
                    fog[r * grid.width + c] = CellState::Unknown;
                }
            }
        }
        let p = plan(&grid, &fog, FloorPoint::new(-1.2, 0.0), FloorPoint::new(1.2, 0.0), &cfg).unwrap();
        assert_eq!(p.unknown_cells, 0, "detour around the fog: {}", p.length_m);
        let p = plan(
            &grid,
            &fog,
            FloorPoint::new(-1.2, 0.0),
            FloorPoint::new(1.2, 0.0),
            &PlannerConfig { unknown_cost: 1.0, ..cfg },
        )
        .unwrap();
        assert!(p.unknown_cells > 0 && p.length_m < 2.5);
    }

    #[test]
    fn bad_requests_return_none() {
        let grid = LocalGrid::new(20, 20, 0.05);
        let cells = vec![CellState::Free; grid.len()];
        assert!(
            plan(
                &grid,
                &cells,
                FloorPoint::new(0.0, 0.0),
                FloorPoint::new(5.0, 0.0),
                &PlannerConfig::default()
            )
            .is_none()
        );
        assert!(
            plan(
                &grid,
                &cells[..10],
                FloorPoint::new(0.0, 0.0),
                FloorPoint::new(0.1, 0.0),
                &PlannerConfig::default()
            )
            .is_none()
        );
    }
}
