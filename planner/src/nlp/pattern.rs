//! Sparsity patterns: the fixed `(row, col)` lists IPOPT gets, built by emitting entries in
//! evaluation order; duplicates are merged, and `slots` maps every emitted entry to its place,
//! so values can be accumulated in the same order later.

use std::collections::HashMap;

/// Accumulates sparse entries into a fixed pattern, merging duplicates.
#[derive(Default)]
pub(super) struct Pattern {
    pub(super) entries: Vec<(usize, usize)>,
    pub(super) index: HashMap<(usize, usize), usize>,
    /// For each emitted entry, in emission order, its slot.
    pub(super) slots: Vec<usize>,
}

impl Pattern {
    pub(super) fn push(&mut self, row: usize, col: usize) {
        let next = self.entries.len();
        let slot = *self.index.entry((row, col)).or_insert(next);
        if slot == next {
            self.entries.push((row, col));
        }
        self.slots.push(slot);
    }
}
