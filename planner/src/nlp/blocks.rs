//! The NLP's collision blocks and rows by what they are: a block's [`BlockKey`] (the same in
//! every NLP of a scenario, whatever else each keeps), its dual and row offsets, the world-box
//! rows by knot and body, and what any constraint row is ([`RowLabel`]).

use super::dynamics::{N_PATH, N_TENSION};
use super::{path_first, ObcaNlp};
use crate::vehicle::PlannedVehicle;

/// An OBCA block by its [`BlockKey`]: its `lambda`s from `lambda`, its four `mu`s from `mu`,
/// its four rows from `row`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KeyedBlock {
    pub key: BlockKey,
    pub lambda: usize,
    pub mu: usize,
    pub row: usize,
}

/// What a constraint row of the NLP is (for the explanation of a failed solve).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RowLabel {
    /// `x_{k+1} - Phi(x_k, u_k, h)`, component `state`.
    Dynamics { interval: usize, state: usize },
    /// A tension row of interval `interval`.
    Tension { interval: usize },
    /// A pitch row of interval `interval`.
    Pitch { interval: usize },
    /// A box-corner row at knot `knot`.
    World { knot: usize },
    /// Row `row` (0: the distance, 1-2: the rotation, 3: the dual norm) of the block of
    /// `body` and `obstacle` at the site of `knots`.
    Obca {
        knots: [(usize, f64); 2],
        body: usize,
        obstacle: usize,
        row: usize,
    },
}

/// A collision block by what it is, the same in every NLP of a scenario whatever else it
/// keeps: the site's two knots and the second one's weight (as bits; 0 for a knot site), the
/// body and the obstacle.
pub type BlockKey = (usize, usize, u64, usize, usize);

/// The [`BlockKey`] of `(site knots, body, obstacle)`.
pub fn block_key(knots: [(usize, f64); 2], body: usize, obstacle: usize) -> BlockKey {
    (knots[0].0, knots[1].0, knots[1].1.to_bits(), body, obstacle)
}

impl<V: PlannedVehicle<NX, NU, NR>, const NX: usize, const NU: usize, const NR: usize>
    ObcaNlp<V, NX, NU, NR>
{
    /// Number of (site, body, obstacle) blocks and their dual offsets, for warm starts and
    /// reports: `(site_state_weights, body, obstacle, lambda_index, mu_index)`.
    pub fn dual_blocks(
        &self,
    ) -> impl Iterator<Item = ([(usize, f64); 2], usize, usize, usize, usize)> + '_ {
        self.blocks.iter().map(|block| {
            (
                self.sites[block.site].knots,
                block.body,
                block.obstacle,
                block.lambda,
                block.mu,
            )
        })
    }

    /// Every OBCA block by its [`BlockKey`], with its dual offsets `(lambda, mu)` and its
    /// first row.
    pub fn keyed_blocks(&self) -> impl Iterator<Item = KeyedBlock> + '_ {
        self.blocks.iter().map(|block| KeyedBlock {
            key: block_key(self.sites[block.site].knots, block.body, block.obstacle),
            lambda: block.lambda,
            mu: block.mu,
            row: block.row,
        })
    }

    /// The first of the 8 world-box rows of every `(interior knot, body)` that has them.
    pub fn world_row_starts(&self) -> impl Iterator<Item = ((usize, usize), usize)> + '_ {
        self.world.iter().flat_map(|wk| {
            wk.bodies
                .iter()
                .enumerate()
                .map(move |(i, &b)| ((wk.knot, b), wk.row + 8 * i))
        })
    }

    /// What constraint row `row` is.
    pub fn row_label(&self, row: usize) -> RowLabel {
        let rows = &self.rows;
        if row < rows.path {
            return RowLabel::Dynamics {
                interval: row / NX,
                state: row % NX,
            };
        }
        if row < rows.world {
            let first = path_first(&self.spec);
            let per = N_PATH - first;
            let r = row - rows.path;
            return if first + r % per < N_TENSION {
                RowLabel::Tension { interval: r / per }
            } else {
                RowLabel::Pitch { interval: r / per }
            };
        }
        if row < rows.obca {
            let knot = self
                .world
                .iter()
                .rev()
                .find(|wk| wk.row <= row)
                .map_or(0, |wk| wk.knot);
            return RowLabel::World { knot };
        }
        let i = (row - rows.obca) / 4;
        let block = &self.blocks[i.min(self.blocks.len().saturating_sub(1))];
        RowLabel::Obca {
            knots: self.sites[block.site].knots,
            body: block.body,
            obstacle: block.obstacle,
            row: (row - rows.obca) % 4,
        }
    }

    /// The `(interior knot, body)` pairs whose box corners have world-box rows.
    pub fn world_rows(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.world
            .iter()
            .flat_map(|wk| wk.bodies.iter().map(move |&b| (wk.knot, b)))
    }
}
