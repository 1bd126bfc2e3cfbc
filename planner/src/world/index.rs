//! Which obstacles can be near a place: a uniform grid of cells over the world box, each cell
//! listing the obstacles whose bounding boxes overlap it, so that a map of thousands of
//! obstacles costs each question only the obstacles around it.
//!
//! What must hold: [`ObstacleIndex::near`] returns every obstacle whose bounding box comes
//! within `reach` of the queried box (it may return more, never fewer), so the exact answers
//! built on it ([`crate::world::World::body_clearances_in`]) are those of a check against
//! every obstacle. A query that leaves the indexed region (the world box and a border) falls
//! back to every obstacle, and a world of few obstacles is not indexed at all.

use crate::geometry::Point;
use crate::world::Obstacle;

/// Below this many obstacles every question looks at all of them.
const INDEXED_FROM: usize = 24;
/// Side of a cell (m).
const CELL: f64 = 0.5;
/// How far the indexed region reaches beyond the world box (m).
const BORDER: f64 = 2.0;
/// The most cells per axis (a world box of kilometres gets coarser cells).
const MAX_CELLS_PER_AXIS: usize = 2048;

/// The obstacles of a world by place.
#[derive(Clone, Debug)]
pub struct ObstacleIndex {
    boxes: Vec<(Point, Point)>,
    grid: Option<Grid>,
}

#[derive(Clone, Debug)]
struct Grid {
    origin: Point,
    cell: [f64; 2],
    size: [usize; 2],
    /// Obstacle indices per cell, row-major in `y`.
    cells: Vec<Vec<u32>>,
}

impl Grid {
    /// The cell range covering `[lo, hi]`, or `None` when it leaves the grid.
    fn range(&self, lo: Point, hi: Point) -> Option<[std::ops::RangeInclusive<usize>; 2]> {
        let axis = |d: usize| {
            let a = ((lo[d] - self.origin[d]) / self.cell[d]).floor();
            let b = ((hi[d] - self.origin[d]) / self.cell[d]).floor();
            (a >= 0.0 && b < self.size[d] as f64).then_some(a as usize..=b as usize)
        };
        Some([axis(0)?, axis(1)?])
    }
}

impl ObstacleIndex {
    /// Indexes `obstacles` over the world box `world_y x world_z`.
    pub fn new(obstacles: &[Obstacle], world_y: [f64; 2], world_z: [f64; 2]) -> Self {
        let boxes: Vec<(Point, Point)> =
            obstacles.iter().map(|o| o.polygon.bounding_box()).collect();
        let finite = [world_y, world_z].iter().flatten().all(|v| v.is_finite());
        if boxes.len() < INDEXED_FROM || !finite {
            return Self { boxes, grid: None };
        }
        let origin = [world_y[0] - BORDER, world_z[0] - BORDER];
        let extent = [
            world_y[1] - world_y[0] + 2.0 * BORDER,
            world_z[1] - world_z[0] + 2.0 * BORDER,
        ];
        let size = extent.map(|e| ((e / CELL).ceil() as usize).clamp(1, MAX_CELLS_PER_AXIS));
        let cell = [extent[0] / size[0] as f64, extent[1] / size[1] as f64];
        let mut grid = Grid {
            origin,
            cell,
            size,
            cells: vec![Vec::new(); size[0] * size[1]],
        };
        for (i, (lo, hi)) in boxes.iter().enumerate() {
            // Clipped to the grid: a query inside the grid only meets the part inside it.
            let clip = |p: Point| {
                [
                    p[0].clamp(origin[0], origin[0] + extent[0] * (1.0 - 1e-12)),
                    p[1].clamp(origin[1], origin[1] + extent[1] * (1.0 - 1e-12)),
                ]
            };
            let outside = hi[0] < origin[0]
                || hi[1] < origin[1]
                || lo[0] > origin[0] + extent[0]
                || lo[1] > origin[1] + extent[1];
            if outside {
                continue;
            }
            if let Some([ys, zs]) = grid.range(clip(*lo), clip(*hi)) {
                for iy in ys {
                    for iz in zs.clone() {
                        grid.cells[iy * size[1] + iz].push(i as u32);
                    }
                }
            }
        }
        Self {
            boxes,
            grid: Some(grid),
        }
    }

    /// Number of obstacles.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// Into `out` (cleared first), in increasing order: every obstacle whose bounding box
    /// comes within `reach` of the box `[lo, hi]` (and possibly a few more).
    pub fn near(&self, lo: Point, hi: Point, reach: f64, out: &mut Vec<usize>) {
        out.clear();
        let (qlo, qhi) = (
            [lo[0] - reach, lo[1] - reach],
            [hi[0] + reach, hi[1] + reach],
        );
        let within = |i: usize| {
            let (a, b) = self.boxes[i];
            a[0] <= qhi[0] && b[0] >= qlo[0] && a[1] <= qhi[1] && b[1] >= qlo[1]
        };
        let cells = self
            .grid
            .as_ref()
            .and_then(|g| Some((g, g.range(qlo, qhi)?)));
        match cells {
            Some((grid, [ys, zs])) => {
                for iy in ys {
                    for iz in zs.clone() {
                        for &i in &grid.cells[iy * grid.size[1] + iz] {
                            if within(i as usize) {
                                out.push(i as usize);
                            }
                        }
                    }
                }
                out.sort_unstable();
                out.dedup();
            }
            None => out.extend((0..self.boxes.len()).filter(|&i| within(i))),
        }
    }

    /// The distance between the box `[lo, hi]` and obstacle `i`'s bounding box (a lower
    /// bound of the distance to the obstacle itself).
    pub fn box_distance(&self, i: usize, lo: Point, hi: Point) -> f64 {
        let (a, b) = self.boxes[i];
        let dy = (a[0] - hi[0]).max(lo[0] - b[0]).max(0.0);
        let dz = (a[1] - hi[1]).max(lo[1] - b[1]).max(0.0);
        dy.hypot(dz)
    }
}
