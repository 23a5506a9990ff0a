//! Where a cell lives in a field buffer, and how long the runs of cells are that the
//! kernels' threads march along.
//!
//! Every field is a plane of members × rows × `nphi` slots. Within a row the cells
//! sit either in φ order (`Natural`) or run-interleaved (`Interleaved`): the k-th
//! cell of every run side by side, slot k·nchunk + run. A thread marches along its
//! run one cell per step, and neighbouring threads own neighbouring runs, so with the
//! interleaved order a warp's loads and stores at each step of the march — the
//! whole-cell shift's included, since it moves every run by the same amount — fall
//! on neighbouring addresses, the coalesced pattern a GPU's memory wants (FARGO3D's
//! and Idefix's kernels put neighbouring threads on neighbouring cells for the same
//! reason). The physics sees φ indices only: the kernels map them through `cell`
//! (common.wgsl) and the host through `Placement::slot`.

use super::kernels::ROWS_PER_THREAD;
use std::borrow::Cow;

/// The order of the cells within a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    Natural,
    Interleaved,
}

/// Runs and layout of one ensemble's rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Placement {
    pub layout: Layout,
    /// Cells per run.
    pub seg_len: usize,
    /// Runs per row.
    pub nchunk: usize,
    pub nphi: usize,
    /// Threads per workgroup of both kernels (`WG` in the WGSL).
    pub wg: u32,
}

/// Cells per run a software adapter aims at.
const SOFTWARE_RUN: usize = 256;
/// Workgroups per dispatch a software adapter keeps at least, where the grid allows:
/// four per lavapipe thread on a two-core machine (lindblad asks for two per core), so
/// that the last ones to finish leave little idle. At 384×640 with 1 member (576
/// threads), 16 groups of 32 ran 5% faster than 9 of 64.
const MIN_GROUPS: usize = 16;

impl Placement {
    /// Runs for this adapter. A software adapter runs each invocation on a CPU lane
    /// and pays for every run's warm-up (ten columns in the transport) and set-up
    /// (the row's profiles, its mean velocity, the bodies): runs of about 256 cells,
    /// all of one length (a short last run costs a full one's set-up; on one lavapipe
    /// thread at 384×640, runs of 214 cells give 1.30e7 cell updates/s against 1.09e7
    /// for 128 + 128 + 128 + 128 + 128, and at 96×160 one run of 160 gives 1.39e7
    /// against 0.98e7 for 128 + 32), and in φ order: lavapipe runs a workgroup's
    /// lanes eight at a time over the whole march, and there each lane streaming its
    /// own run is the faster order (interleaved measured 0.7× at 384×640). Workgroups
    /// shrink (64 down to 8 threads) until a dispatch has at least `MIN_GROUPS`, so
    /// that a small grid still keeps every CPU core busy. A GPU wants many threads:
    /// short runs, interleaved wherever the runs tile the row exactly with a
    /// power-of-two length (the kernels then split φ indices with a mask and a shift),
    /// otherwise natural, and workgroups of 64.
    pub fn for_adapter(software: bool, nr: usize, nphi: usize, members: usize) -> Placement {
        if software {
            let nchunk = nphi.div_ceil(SOFTWARE_RUN).max(1);
            let natural = |wg| Placement {
                layout: Layout::Natural,
                seg_len: nphi.div_ceil(nchunk),
                nchunk,
                nphi,
                wg,
            };
            let all_groups = |p: &Placement| p.groups(nr as u64) * members.max(1) as u64;
            return [64u32, 32, 16, 8]
                .into_iter()
                .map(natural)
                .find(|p| all_groups(p) >= MIN_GROUPS as u64)
                .unwrap_or(natural(8));
        }
        let seg_len = 16.min(nphi);
        let natural = Placement {
            layout: Layout::Natural,
            seg_len,
            nchunk: nphi.div_ceil(seg_len),
            nphi,
            wg: 64,
        };
        natural.with_layout(Layout::Interleaved).unwrap_or(natural)
    }

    /// Workgroups of one member's dispatch: one thread per run of `ROWS_PER_THREAD`
    /// rows (saturating, for the limits check of any grid).
    pub fn groups(&self, nr: u64) -> u64 {
        nr.div_ceil(ROWS_PER_THREAD as u64)
            .saturating_mul(self.nchunk as u64)
            .div_ceil(self.wg as u64)
    }

    /// The same runs in another layout, if the runs allow it.
    pub fn with_layout(self, layout: Layout) -> Option<Placement> {
        // Interleaving needs runs of a power-of-two length that tile the row exactly.
        let ok = match layout {
            Layout::Natural => true,
            Layout::Interleaved => {
                self.seg_len.is_power_of_two() && self.nchunk * self.seg_len == self.nphi
            }
        };
        ok.then_some(Placement { layout, ..self })
    }

    /// log2 of the run length (the kernels' shift), 0 when not interleaved.
    pub fn seg_shift(&self) -> u32 {
        match self.layout {
            Layout::Natural => 0,
            Layout::Interleaved => self.seg_len.trailing_zeros(),
        }
    }

    /// The slot of column i within its row.
    pub fn slot(&self, i: usize) -> usize {
        match self.layout {
            Layout::Natural => i,
            Layout::Interleaved => (i % self.seg_len) * self.nchunk + i / self.seg_len,
        }
    }

    /// Whole rows (any number of planes) from φ order into this layout: borrowed as
    /// they are in φ order.
    pub fn place<'a>(&self, rows: &'a [f64]) -> Cow<'a, [f64]> {
        if self.layout == Layout::Natural {
            return Cow::Borrowed(rows);
        }
        let mut out = vec![0.0; rows.len()];
        for (row_in, row_out) in rows.chunks(self.nphi).zip(out.chunks_mut(self.nphi)) {
            for (i, &v) in row_in.iter().enumerate() {
                row_out[self.slot(i)] = v;
            }
        }
        Cow::Owned(out)
    }

    /// Back from this layout into φ order (returned as it is in φ order).
    pub fn unplace(&self, stored: Vec<f64>) -> Vec<f64> {
        if self.layout == Layout::Natural {
            return stored;
        }
        let mut out = vec![0.0; stored.len()];
        for (row_in, row_out) in stored.chunks(self.nphi).zip(out.chunks_mut(self.nphi)) {
            for (i, v) in row_out.iter_mut().enumerate() {
                *v = row_in[self.slot(i)];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaving_is_a_permutation_that_puts_neighbouring_runs_side_by_side() {
        let p = Placement::for_adapter(false, 384, 640, 1);
        assert_eq!(
            (p.layout, p.seg_len, p.nchunk),
            (Layout::Interleaved, 16, 40)
        );
        let mut seen = vec![false; 640];
        for i in 0..640 {
            assert!(!std::mem::replace(&mut seen[p.slot(i)], true));
        }
        // The k-th cell of runs r and r + 1 are neighbours in memory.
        assert_eq!(p.slot(3 * 16 + 5) + 1, p.slot(4 * 16 + 5));
        let plane: Vec<f64> = (0..3 * 640).map(|v| v as f64).collect();
        assert_eq!(p.unplace(p.place(&plane).into_owned()), plane);
    }

    #[test]
    fn rows_the_runs_do_not_tile_stay_natural_and_software_adapters_march_natural_rows() {
        let p = Placement::for_adapter(false, 192, 328, 1);
        assert_eq!((p.layout, p.seg_len, p.nchunk), (Layout::Natural, 16, 21));
        assert_eq!(p.with_layout(Layout::Interleaved), None);
        assert_eq!(p.slot(200), 200);
        // A software adapter marches natural rows; the same runs can interleave.
        let q = Placement::for_adapter(true, 384, 640, 1);
        assert_eq!(
            (q.layout, q.seg_len, q.nchunk, q.wg),
            (Layout::Natural, 214, 3, 32)
        );
        assert_eq!(q.with_layout(Layout::Interleaved), None);
        let q = Placement {
            seg_len: 128,
            nchunk: 5,
            ..q
        };
        let q = q.with_layout(Layout::Interleaved).unwrap();
        assert_eq!(q.seg_shift(), 7);
        // A small grid: one run per row, and the smallest workgroups (48 threads: 6).
        let s = Placement::for_adapter(true, 96, 160, 1);
        assert_eq!((s.seg_len, s.nchunk, s.wg), (160, 1, 8));
        // With three members at 384×640 there are threads enough for 27 groups of 64.
        let s = Placement::for_adapter(true, 384, 640, 3);
        assert_eq!(s.wg, 64);
    }
}
