//! Sparsity patterns: the fixed `(row, col)` lists IPOPT gets, built by emitting entries in
//! evaluation order; duplicates are merged, and `slots` maps every emitted entry to its place,
//! so values can be accumulated in the same order later.
//!
//! Only structurally nonzero entries enter a pattern. The evaluation code emits whole local
//! blocks (every state coordinate of a site, every variable of an interval), many of whose
//! entries vanish identically (positions enter the dynamics linearly, the load box does not
//! turn with the quadrotor, `||A' lambda||^2` has no state derivative, ...). Every entry is an
//! analytic function of the variables and multipliers, so one that is zero at
//! [`GENERIC_POINTS`] independent pseudo-random points is zero everywhere; those entries get no
//! slot and are never sent to IPOPT (about 40% fewer nonzeros in the KKT matrix that MUMPS
//! factors). `tests/nlp_derivatives.rs` compares the patterned derivatives with dense finite
//! differences at another point, so an entry wrongly left out fails there.

use std::collections::{HashMap, HashSet};

/// Generic points at which an entry must vanish to be left out of a pattern.
pub(super) const GENERIC_POINTS: u64 = 2;

/// Accumulates sparse entries into a fixed pattern, merging duplicates.
#[derive(Default)]
pub(super) struct Pattern {
    pub(super) entries: Vec<(usize, usize)>,
    index: HashMap<(usize, usize), usize>,
    /// For each emitted entry, in emission order, its slot (`None`: structurally zero).
    slots: Vec<Option<usize>>,
}

impl Pattern {
    /// The pattern of the entries in `nonzero`, in the order `emit` emits them; `emit` is run
    /// once and calls its sink with every entry the evaluation emits, in evaluation order.
    pub(super) fn build(
        nonzero: &HashSet<(usize, usize)>,
        emit: impl FnOnce(&mut dyn FnMut(usize, usize)),
    ) -> Self {
        let mut pattern = Self::default();
        emit(&mut |row, col| {
            if !nonzero.contains(&(row, col)) {
                pattern.slots.push(None);
                return;
            }
            let next = pattern.entries.len();
            let slot = *pattern.index.entry((row, col)).or_insert(next);
            if slot == next {
                pattern.entries.push((row, col));
            }
            pattern.slots.push(Some(slot));
        });
        pattern
    }

    /// Sums values emitted in evaluation order into `values` (one per pattern entry).
    pub(super) fn accumulate(
        &self,
        values: &mut [f64],
        visit: impl FnOnce(&mut dyn FnMut(usize, usize, f64)),
    ) {
        values.fill(0.0);
        let mut i = 0;
        visit(&mut |_, _, v| {
            if let Some(slot) = self.slots[i] {
                values[slot] += v;
            }
            i += 1;
        });
    }
}

/// A pseudo-random point of `n` variables (splitmix64 of `seed`): every variable in
/// `[0.2, 1.2]`, away from the special values (zero, multiples of pi/2) at which an entry can
/// vanish by accident.
pub(super) fn generic_point(n: usize, seed: u64) -> Vec<f64> {
    let mut state = seed;
    (0..n)
        .map(|_| {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut x = state;
            x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            x ^= x >> 31;
            0.2 + (x >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}
