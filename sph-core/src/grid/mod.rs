//! Uniform cell grid for neighbour search, rebuilt each step by re-sorting
//! the previous order (counting sort when too much moved).
//!
//! Cells are at least half a support radius wide, so every neighbour of a
//! particle lies within two cells of its own along each axis (`5^D` cells;
//! with half-support cells about 30 % fewer candidates are tested than with
//! support-wide cells and their `3^D` block). The grid
//! stores, per cell, a contiguous range of particle indices (`cell_start`
//! and `sorted`, CSR-like); neighbours are visited cell by cell in a fixed
//! order, so any pass built on it is deterministic whatever the number of
//! threads. Along a periodic axis (any of them) the images across the
//! boundary are visited with the shift `±L` of that axis added to `r_ab`
//! (a [`Shift`] per run of candidates). Along the fastest grid axis a row
//! of cells is split at the boundary; along the others the rows wrap. A
//! periodic length of at least 3 support radii (6 cells) keeps every cell
//! once in a particle's `5^D` block. When the slowest axis is periodic the
//! forward pairs of the last layers reach the first ones, and the banded
//! passes run as one band (see `sweep::plan_bands`).
//!
//! The cells are ordered with one axis slowest: the pair sweep cuts its
//! parallel bands of one or two cell layers along it (see `sweep`). It is the
//! last axis (y in 2-D, z in 3-D) unless a 3-D grid without periodic x is
//! given another ([`with_slow_axis`](NeighbourGrid::with_slow_axis)); the
//! solver gives the axis the fluid spans the most cells along at the start.
//! A shallow 3-D flow (DualSPHysics' CaseDambreak: water 0.4 × 0.67 × 0.3 m,
//! cells 0.035 m) has only eight or nine layers along z, and two threads
//! share four or five bands badly; across the tank (y, 19 layers, each
//! with the same share of the flow) they share them evenly: 90 % parallel
//! efficiency on two threads against 83 % along z, 83 % along x.

use crate::parts::{keep_pool_awake, part_len, run_parts, store_changed};
use nalgebra::SVector;

/// Neighbour grid over a fixed rectangular domain.
#[derive(Debug, Clone)]
pub struct NeighbourGrid<const D: usize> {
    /// Physical axis of each grid axis (fastest first): grid axis `g` is
    /// physical axis `axes[g]`; `lo`, `inv_cell` and `dims` are per grid axis.
    axes: [usize; D],
    lo: SVector<f64, D>,
    inv_cell: SVector<f64, D>,
    dims: [usize; D],
    /// Period (m) along each grid axis, 0 where it does not wrap.
    period: [f64; D],
    support2: f64,
    /// Cell layers per band of the banded passes (see `sweep::plan_bands`).
    band_layers: usize,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    rank: Vec<u32>,
    /// Scratch of the re-sort: (cell, storage index) keys in sorted order.
    keys: Vec<u64>,
}

/// The first particle found outside the grid's domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutsideGrid {
    /// Particle index.
    pub particle: usize,
}

impl<const D: usize> NeighbourGrid<D> {
    /// A grid over `[lo, hi]` for a kernel of radius `support_radius` (m).
    /// With `periodic_x`, the x axis wraps with period `hi.x − lo.x`.
    pub fn new(
        lo: SVector<f64, D>,
        hi: SVector<f64, D>,
        support_radius: f64,
        periodic_x: bool,
    ) -> Self {
        Self::with_slow_axis(lo, hi, support_radius, periodic_x, D - 1)
    }

    /// As [`with_slow_axis`](Self::with_slow_axis) with a periodic x only.
    pub fn with_slow_axis(
        lo: SVector<f64, D>,
        hi: SVector<f64, D>,
        support_radius: f64,
        periodic_x: bool,
        slow: usize,
    ) -> Self {
        let mut periodic = [false; D];
        periodic[0] = periodic_x;
        Self::with_periodic(lo, hi, support_radius, periodic, slow)
    }

    /// A grid over `[lo, hi]` periodic along each physical axis `d` with
    /// `periodic[d]` (period `hi[d] − lo[d]`), the cells ordered with
    /// physical axis `slow` slowest (the other two keeping their order) in
    /// 3-D without periodic x; elsewhere, or for `slow ≥ D`, the last axis
    /// is slowest.
    pub fn with_periodic(
        lo: SVector<f64, D>,
        hi: SVector<f64, D>,
        support_radius: f64,
        periodic: [bool; D],
        slow: usize,
    ) -> Self {
        let mut n_of = [1usize; D];
        for (d, n) in n_of.iter_mut().enumerate() {
            let len = hi[d] - lo[d];
            *n = ((len / (0.5 * support_radius)).floor() as usize).max(1);
        }
        let axes = Self::axis_order(slow, periodic[0]);
        let mut dims = [1usize; D];
        let mut lo_g = SVector::<f64, D>::zeros();
        let mut inv_cell = SVector::<f64, D>::zeros();
        for (g, &d) in axes.iter().enumerate() {
            dims[g] = n_of[d];
            lo_g[g] = lo[d];
            inv_cell[g] = n_of[d] as f64 / (hi[d] - lo[d]);
        }
        let period = std::array::from_fn(|g| {
            let d = axes[g];
            if periodic[d] {
                hi[d] - lo[d]
            } else {
                0.0
            }
        });
        let lo = lo_g;
        Self {
            axes,
            lo,
            inv_cell,
            dims,
            period,
            support2: support_radius * support_radius,
            band_layers: 2,
            cell_of: Vec::new(),
            cell_start: Vec::new(),
            sorted: Vec::new(),
            rank: Vec::new(),
            keys: Vec::new(),
        }
    }

    /// The cells a grid over `[lo, hi]` for `support_radius` has (cells of
    /// at least half the support along each axis, at least one), counted in
    /// `f64` before anything is allocated: [`build`](Self::build) allocates
    /// one index per cell, and cell numbers are 32-bit, so a usable grid
    /// has at most `u32::MAX` cells.
    pub fn cells_for(lo: &SVector<f64, D>, hi: &SVector<f64, D>, support_radius: f64) -> f64 {
        (0..D)
            .map(|d| ((hi[d] - lo[d]) / (0.5 * support_radius)).floor().max(1.0))
            .product()
    }

    /// The physical axis of each grid axis, fastest first: `slow` last in
    /// 3-D without periodic x, else the identity.
    fn axis_order(slow: usize, periodic_x: bool) -> [usize; D] {
        let mut axes: [usize; D] = std::array::from_fn(|d| d);
        if D == 3 && !periodic_x && slow < D {
            for (g, d) in (0..D).filter(|&d| d != slow).enumerate() {
                axes[g] = d;
            }
            axes[D - 1] = slow;
        }
        axes
    }

    /// The axis a fluid spanning `[lo, hi]` (m) covers the most cells of,
    /// for cells of at least half `support_radius` (ties: the later axis).
    pub fn widest_axis(lo: &SVector<f64, D>, hi: &SVector<f64, D>, support_radius: f64) -> usize {
        (0..D)
            .max_by_key(|&d| {
                (
                    ((hi[d] - lo[d]).max(0.0) / (0.5 * support_radius)) as usize,
                    d,
                )
            })
            .unwrap_or(D - 1)
    }

    /// The physical axis of each grid axis, fastest first (see the module
    /// doc); [`dims`](Self::dims) and cell coordinates are per grid axis.
    pub fn axes(&self) -> [usize; D] {
        self.axes
    }

    /// Number of cells along each grid axis (fastest first, see
    /// [`axes`](Self::axes)).
    pub fn dims(&self) -> [usize; D] {
        self.dims
    }

    /// Total number of cells.
    pub fn cell_count(&self) -> usize {
        self.dims.iter().product()
    }

    #[inline(always)]
    fn coords_of(&self, p: &SVector<f64, D>) -> Option<[usize; D]> {
        let mut c = [0usize; D];
        for d in 0..D {
            let t = (p[self.axes[d]] - self.lo[d]) * self.inv_cell[d];
            if t.is_nan() || t < 0.0 {
                return None;
            }
            let i = t as usize;
            // A particle exactly on the upper face belongs to the last cell.
            if i >= self.dims[d] {
                if t <= self.dims[d] as f64 * (1.0 + 1e-12) {
                    c[d] = self.dims[d] - 1;
                    continue;
                }
                return None;
            }
            c[d] = i;
        }
        Some(c)
    }

    #[inline(always)]
    fn linear(&self, c: &[usize; D]) -> usize {
        let mut idx = 0;
        for d in (0..D).rev() {
            idx = idx * self.dims[d] + c[d];
        }
        idx
    }

    /// Rebuilds the grid for `positions`: particles sorted by cell, in
    /// storage order inside a cell (the order of a stable counting sort).
    ///
    /// Between two steps few particles change cell, so the previous order
    /// is first re-sorted by insertion (key: cell, then storage index),
    /// which costs about one pass when little has moved; when that would
    /// take more than a few passes' worth of moves (first build, particle
    /// count changed, storage permuted without
    /// [`storage_now_in_cell_order`](Self::storage_now_in_cell_order)), a
    /// counting sort is used instead.
    /// Both give the same order.
    pub fn build(&mut self, positions: &[SVector<f64, D>]) -> Result<(), OutsideGrid> {
        let n = positions.len();
        let mut cell_of = std::mem::take(&mut self.cell_of);
        cell_of.resize(n, 0);
        // Cut as every pass of a step is (see `parts`).
        let len = part_len(n);
        let bad = run_parts(cell_of.chunks_mut(len).enumerate(), |(c, chunk)| {
            let first = c * len;
            let mut bad = None;
            for (j, out) in chunk.iter_mut().enumerate() {
                match self.coords_of(&positions[first + j]) {
                    Some(cc) => *out = self.linear(&cc) as u32,
                    None => {
                        bad.get_or_insert(first + j);
                    }
                }
            }
            bad
        })
        .into_iter()
        .flatten()
        .flatten()
        .min();
        self.cell_of = cell_of;
        if let Some(particle) = bad {
            return Err(OutsideGrid { particle });
        }
        if keep_pool_awake(|| self.resort(n)) {
            return Ok(());
        }
        let ncell = self.cell_count();
        // Counts of cell c at c + 2: after the running sum, entry c + 1 is
        // the start of cell c, and serves as its cursor in the scatter,
        // which leaves it at the start of cell c + 1. No copy of the starts.
        self.cell_start.clear();
        self.cell_start.resize(ncell + 2, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 2] += 1;
        }
        // Running sum in a register (no store-to-load chain through memory).
        let mut sum = 0u32;
        for start in self.cell_start.iter_mut() {
            sum += *start;
            *start = sum;
        }
        self.sorted.resize(n, 0);
        self.rank.resize(n, 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cell_start[c as usize + 1];
            self.sorted[*slot as usize] = i as u32;
            self.rank[i] = *slot;
            *slot += 1;
        }
        Ok(())
    }

    /// Insertion sort of the previous order by (cell, storage index), then
    /// the cell starts and ranks; `false` (order left a permutation, grid
    /// not finished) when the previous order does not fit or the moves
    /// exceed the budget.
    fn resort(&mut self, n: usize) -> bool {
        if self.sorted.len() != n || self.rank.len() != n {
            return false;
        }
        let ncell = self.cell_count();
        // The keys in the previous order, gathered once: the sort then
        // compares neighbours in one contiguous array.
        let cell_of = &self.cell_of;
        let keys = &mut self.keys;
        keys.clear();
        keys.extend(
            self.sorted
                .iter()
                .map(|&i| ((cell_of[i as usize] as u64) << 32) | i as u64),
        );
        // About four passes' worth of element moves.
        let mut budget = 4 * n + 64;
        for k in 1..n {
            let kx = keys[k];
            if keys[k - 1] <= kx {
                continue;
            }
            let mut j = k - 1;
            while j > 0 && keys[j - 1] > kx {
                j -= 1;
            }
            if k - j > budget {
                return false;
            }
            budget -= k - j;
            keys.copy_within(j..k, j + 1);
            keys[j] = kx;
        }
        // Sorted order, ranks and cell starts in one sequential pass:
        // `cell_start[c]` is the first sorted index with a cell ≥ c.
        self.cell_start.resize(ncell + 2, 0);
        let (sorted, rank, starts) = (&mut self.sorted, &mut self.rank, &mut self.cell_start);
        let mut c = 0usize;
        // Only the entries that changed are written (see `store_changed`).
        let set = store_changed::<u32>;
        for (k, (&key, s)) in keys.iter().zip(sorted.iter_mut()).enumerate() {
            let i = key as u32;
            set(s, i);
            set(&mut rank[i as usize], k as u32);
            let ck = (key >> 32) as usize;
            if c <= ck {
                // The previous starts are non-decreasing: when both ends of
                // the cells c..=ck already hold k, all of them do.
                let k = k as u32;
                if starts[c] != k || starts[ck] != k {
                    starts[c..=ck].fill(k);
                }
                c = ck + 1;
            }
        }
        // Likewise every start after the last particle's cell is n once the
        // first of them is.
        if starts[c] != n as u32 {
            starts[c..].fill(n as u32);
        }
        true
    }

    /// Tells the grid that storage was just permuted into its cell order
    /// ([`cell_order`](Self::cell_order)): the previous order becomes the
    /// identity, so the next [`build`](Self::build) re-sorts cheaply instead
    /// of falling back to the counting sort.
    pub fn storage_now_in_cell_order(&mut self) {
        for (k, s) in self.sorted.iter_mut().enumerate() {
            *s = k as u32;
        }
    }

    /// Particle indices in cell order: reordering storage by this puts
    /// neighbours next to each other in memory.
    pub fn cell_order(&self) -> &[u32] {
        &self.sorted
    }

    /// Calls `f(b, r_ab, r²)` for every particle `b` (including `a` itself)
    /// with `|r_ab|² < support²`, `r_ab = r_a − r_b` (periodic image
    /// included). The visiting order is fixed by the grid.
    #[inline(always)]
    pub fn for_each_neighbour<F: FnMut(usize, SVector<f64, D>, f64)>(
        &self,
        positions: &[SVector<f64, D>],
        a: usize,
        mut f: F,
    ) {
        let pa = positions[a];
        self.for_each_near(positions, &pa, &mut f);
    }

    /// As [`for_each_neighbour`](Self::for_each_neighbour) for an arbitrary
    /// point (used by probes); `r_ab = point − r_b`.
    #[inline(always)]
    pub fn for_each_near<F: FnMut(usize, SVector<f64, D>, f64)>(
        &self,
        positions: &[SVector<f64, D>],
        pa: &SVector<f64, D>,
        f: &mut F,
    ) {
        self.for_each_segment(pa, |k0, k1, shift| {
            let origin = shift.origin(pa);
            for &b in &self.sorted[k0..k1] {
                let b = b as usize;
                let mut r = origin - positions[b];
                r[0] += shift.x();
                let r2 = r.norm_squared();
                if r2 < self.support2 {
                    f(b, r, r2);
                }
            }
        });
    }

    /// Calls `f(k0, k1, shift)` for each contiguous run `k0..k1` of
    /// candidate neighbours of a point in [`sorted`](Self::sorted) order
    /// (at most `3·5^(D−1)` runs), with the [`Shift`] to add to `r_ab` for
    /// periodic images. Hot loops iterate these runs directly.
    #[inline(always)]
    pub fn for_each_segment<F: FnMut(usize, usize, Shift)>(&self, pa: &SVector<f64, D>, f: F) {
        if let Some(ca) = self.coords_of(pa) {
            self.for_each_segment_of_cell(&ca, f);
        }
    }

    /// The runs of [`for_each_segment`](Self::for_each_segment) for any
    /// point in the cell with coordinates `ca`.
    #[inline(always)]
    pub fn for_each_segment_of_cell<F: FnMut(usize, usize, Shift)>(
        &self,
        ca: &[usize; D],
        mut f: F,
    ) {
        // Rows of cells over the higher dimensions (offsets −2..=2); within
        // a row, cells x−2..x+2 are contiguous in the sorted array.
        let rows = 5usize.pow(D as u32 - 1);
        for row in 0..rows {
            if let Some((c, shift, _)) = self.row_of(ca, row) {
                self.row_segments(&c, ca[0], shift, &mut f);
            }
        }
    }

    /// The cell coordinates of row `code` around cell `ca` (its offsets
    /// −2..=2 along grid axes `1..D` as base-5 digits, the fastest first),
    /// wrapped across periodic axes, with the shift of that image and the
    /// last nonzero offset (the slowest axis's that moves); `None` past a
    /// non-periodic edge.
    #[inline(always)]
    fn row_of(&self, ca: &[usize; D], code: usize) -> Option<([usize; D], Shift, isize)> {
        let mut c = *ca;
        let mut code = code;
        let mut shift = Shift::NONE;
        let mut lead = 0isize;
        for d in 1..D {
            let off = (code % 5) as isize - 2;
            code /= 5;
            if off != 0 {
                lead = off;
            }
            let n = self.dims[d] as isize;
            let mut v = ca[d] as isize + off;
            if v < 0 || v >= n {
                let len = self.period[d];
                if len == 0.0 {
                    return None;
                }
                // Below the first layer: the images of the last ones,
                // shifted by −L, so r_ab gets +L (and −L above the last).
                let (wrapped, sh) = if v < 0 { (v + n, len) } else { (v - n, -len) };
                v = wrapped;
                shift.0[self.axes[d]] = sh;
            }
            c[d] = v as usize;
        }
        Some((c, shift, lead))
    }

    /// The runs of one row of cells `row` (its x coordinate ignored): cells
    /// `x − 2 ..= x + 2`, split across a periodic boundary, each with the
    /// row's `shift` (and the split's along the fastest axis).
    #[inline(always)]
    fn row_segments<F: FnMut(usize, usize, Shift)>(
        &self,
        row: &[usize; D],
        x: usize,
        shift: Shift,
        f: &mut F,
    ) {
        let nx = self.dims[0] as isize;
        let x0 = x as isize - 2;
        let x1 = x as isize + 2;
        let lo = x0.max(0) as usize;
        let hi = x1.min(nx - 1) as usize;
        let len = self.period[0];
        if len == 0.0 {
            self.segment(row, lo, hi, shift, f);
        } else {
            // nx >= 6 (period >= 3 support radii): no cell twice.
            let axis = self.axes[0];
            if x0 < 0 {
                // Images of the last columns, shifted by −L: r_ab gets +L.
                let s = shift.with(axis, len);
                self.segment(row, (nx + x0) as usize, (nx - 1) as usize, s, f);
            }
            self.segment(row, lo, hi, shift, f);
            if x1 >= nx {
                self.segment(row, 0, (x1 - nx) as usize, shift.with(axis, -len), f);
            }
        }
    }

    /// Runs of the *forward* candidates of the particle at sorted index
    /// `k_a` in cell `ca`, for sweeps that evaluate each pair once: the
    /// particles after it in its own cell and cells x+1, x+2 of its row
    /// ([`own_row_forward_into`](Self::own_row_forward_into)), and every
    /// row whose offset (read from the slowest axis down) is positive
    /// ([`forward_rows_into`](Self::forward_rows_into), the same for every
    /// particle of a cell). Every unordered pair within the support is
    /// visited from exactly one of its two particles.
    pub fn forward_segments_into(&self, k_a: usize, ca: &[usize; D], out: &mut Runs) {
        let mut rows = Runs::default();
        self.own_row_forward_into(k_a, ca, out);
        self.forward_rows_into(ca, &mut rows);
        for &(k0, k1, shift) in rows.as_slice() {
            out.push(k0 as usize, k1 as usize, shift);
        }
    }

    /// The own-row part of [`forward_segments_into`](Self::forward_segments_into)
    /// (cleared first).
    #[inline(always)]
    pub fn own_row_forward_into(&self, k_a: usize, ca: &[usize; D], out: &mut Runs) {
        out.clear();
        let nx = self.dims[0] as isize;
        let x1 = ca[0] as isize + 2;
        let mut c1 = *ca;
        c1[0] = x1.min(nx - 1) as usize;
        let end = self.cell_start[self.linear(&c1) + 1] as usize;
        if end > k_a + 1 {
            out.push(k_a + 1, end, Shift::NONE);
        }
        let len = self.period[0];
        if len != 0.0 && x1 >= nx {
            let s = Shift::NONE.with(self.axes[0], -len);
            self.segment(ca, 0, (x1 - nx) as usize, s, &mut |k0, k1, shift| {
                out.push(k0, k1, shift)
            });
        }
    }

    /// The forward rows of cell `ca` (cleared first): see
    /// [`forward_segments_into`](Self::forward_segments_into).
    #[inline(always)]
    pub fn forward_rows_into(&self, ca: &[usize; D], out: &mut Runs) {
        out.clear();
        let mut push = |k0: usize, k1: usize, shift: Shift| out.push(k0, k1, shift);
        let rows = 5usize.pow(D as u32 - 1);
        for row in 0..rows {
            // Digits run from the fastest axis to the slowest: the last
            // nonzero one decides the direction.
            if let Some((c, shift, lead)) = self.row_of(ca, row) {
                if lead > 0 {
                    self.row_segments(&c, ca[0], shift, &mut push);
                }
            }
        }
    }

    /// Calls `f(cell, ca, k0, k1)` for every non-empty cell of the layers
    /// `z0..z1` of the slowest axis, in cell order: its linear index,
    /// coordinates and range `k0..k1` in [`sorted`](Self::sorted).
    #[inline(always)]
    pub fn for_each_cell_in_layers<F: FnMut(usize, &[usize; D], usize, usize)>(
        &self,
        z0: usize,
        z1: usize,
        mut f: F,
    ) {
        let per_layer: usize = self.dims[..D - 1].iter().product();
        let mut c = [0usize; D];
        for z in z0..z1.min(self.dims[D - 1]) {
            c[D - 1] = z;
            for d in 0..D - 1 {
                c[d] = 0;
            }
            let first = z * per_layer;
            // An empty layer (the air above the flow) in one test.
            if self.cell_start[first] == self.cell_start[first + per_layer] {
                continue;
            }
            for cell in first..first + per_layer {
                let (k0, k1) = (
                    self.cell_start[cell] as usize,
                    self.cell_start[cell + 1] as usize,
                );
                if k1 > k0 {
                    f(cell, &c, k0, k1);
                }
                // Next cell of the layer (odometer over the fast axes).
                for d in 0..D - 1 {
                    c[d] += 1;
                    if c[d] < self.dims[d] {
                        break;
                    }
                    c[d] = 0;
                }
            }
        }
    }

    /// Cell coordinates of linear cell index `cell`.
    #[inline(always)]
    pub fn cell_coords(&self, cell: usize) -> [usize; D] {
        let mut c = [0usize; D];
        let mut rest = cell;
        for d in 0..D {
            c[d] = rest % self.dims[d];
            rest /= self.dims[d];
        }
        c
    }

    /// Linear cell index of every particle (storage order), from the last
    /// [`build`](Self::build).
    #[inline(always)]
    pub fn cell_of(&self) -> &[u32] {
        &self.cell_of
    }

    /// Position of every particle (storage order) in
    /// [`sorted`](Self::sorted): `sorted[rank[i]] == i`.
    #[inline(always)]
    pub fn rank(&self) -> &[u32] {
        &self.rank
    }

    /// Sorted index of the first particle in layer `z` of the slowest axis
    /// (cells with coordinate `z` along axis `D − 1`); `layer_start(layers())`
    /// is the particle count.
    #[inline(always)]
    pub fn layer_start(&self, z: usize) -> usize {
        let per_layer: usize = self.dims[..D - 1].iter().product();
        self.cell_start[(z * per_layer).min(self.cell_count())] as usize
    }

    /// Number of cell layers along the slowest grid axis (`D − 1`, the
    /// physical axis `axes()[D − 1]`).
    #[inline(always)]
    pub fn layers(&self) -> usize {
        self.dims[D - 1]
    }

    /// Cell layers along the slowest axis that the box `[lo, hi]` (m)
    /// touches.
    pub fn layers_spanned(&self, lo: &SVector<f64, D>, hi: &SVector<f64, D>) -> usize {
        let axis = self.axes[D - 1];
        let span = (hi[axis] - lo[axis]).max(0.0) * self.inv_cell[D - 1];
        if span.is_finite() {
            (span.floor() as usize + 1).min(self.layers())
        } else {
            self.layers()
        }
    }

    /// Cell layers per band of the banded passes: 2 (two colours, the
    /// default) or 1 (three colours); see `sweep::plan_bands`.
    pub fn band_layers(&self) -> usize {
        self.band_layers
    }

    /// Sets [`band_layers`](Self::band_layers) (1 or 2; other values are
    /// taken as 2).
    pub fn set_band_layers(&mut self, layers: usize) {
        self.band_layers = if layers == 1 { 1 } else { 2 };
    }

    #[inline(always)]
    fn segment<F: FnMut(usize, usize, Shift)>(
        &self,
        row: &[usize; D],
        x_lo: usize,
        x_hi: usize,
        shift: Shift,
        f: &mut F,
    ) {
        let mut c0 = *row;
        c0[0] = x_lo;
        let mut c1 = *row;
        c1[0] = x_hi;
        let start = self.cell_start[self.linear(&c0)] as usize;
        let end = self.cell_start[self.linear(&c1) + 1] as usize;
        if end > start {
            f(start, end, shift);
        }
    }

    /// The runs of [`NeighbourGrid::for_each_segment`] written into `out`
    /// (cleared first), so that a hot loop can walk them without a
    /// callback.
    #[inline(always)]
    pub fn segments_into(&self, pa: &SVector<f64, D>, out: &mut Runs) {
        out.clear();
        self.for_each_segment(pa, |k0, k1, shift| out.push(k0, k1, shift));
    }

    /// Particle indices sorted by cell (what the segments index into).
    #[inline(always)]
    pub fn sorted(&self) -> &[u32] {
        &self.sorted
    }

    /// Period along x (m), if periodic.
    #[inline(always)]
    pub fn periodic_length(&self) -> Option<f64> {
        self.period_along(0)
    }

    /// Period along physical axis `axis` (m), if periodic.
    #[inline(always)]
    pub fn period_along(&self, axis: usize) -> Option<f64> {
        let g = self.axes.iter().position(|&d| d == axis)?;
        (self.period[g] != 0.0).then_some(self.period[g])
    }

    /// Whether the slowest grid axis (the bands' axis) is periodic: forward
    /// pairs of its last layers then reach its first ones.
    #[inline(always)]
    pub fn wraps_slowest(&self) -> bool {
        self.period[D - 1] != 0.0
    }

    /// Squared support radius (m²).
    #[inline(always)]
    pub fn support_squared(&self) -> f64 {
        self.support2
    }
}

/// Most runs one particle can have: 5² rows in 3-D (each wrapped, not
/// split, across a periodic boundary of a slower axis), each split in
/// three across a periodic boundary of the fastest.
pub const MAX_RUNS: usize = 75;

/// The periodic image of a run of candidates: the shift (m) added to
/// `r_ab = x_a − x_b` along each physical axis (x, y, z; zero along the
/// axes it does not cross). The pair loops add the x shift to each pair's
/// `r_ab` and the others to `x_a` once per run
/// ([`origin`](Self::origin)): `r_ab = (origin − x_b) + shift_x`, so that
/// runs without a y or z image give the bits they gave before those axes
/// could be periodic.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Shift(pub [f64; 3]);

impl Shift {
    /// No image.
    pub const NONE: Shift = Shift([0.0; 3]);

    /// The shift along x (m), added to each pair's `r_ab.x`.
    #[inline(always)]
    pub fn x(&self) -> f64 {
        self.0[0]
    }

    /// Whether the run is no image (zero along every axis).
    #[inline(always)]
    pub fn is_none(&self) -> bool {
        self.0 == [0.0; 3]
    }

    /// This shift with `value` (m) along physical axis `axis`.
    #[inline(always)]
    pub fn with(mut self, axis: usize, value: f64) -> Self {
        self.0[axis] = value;
        self
    }

    /// `x_a` moved by the shift along every axis but x (unchanged where it
    /// is zero): the point the run's `r_ab` are measured from.
    #[inline(always)]
    pub fn origin<const D: usize>(&self, xa: &SVector<f64, D>) -> SVector<f64, D> {
        let mut o = *xa;
        for d in 1..D.min(3) {
            if self.0[d] != 0.0 {
                o[d] += self.0[d];
            }
        }
        o
    }
}

/// A fixed-capacity list of candidate runs `(k0, k1, shift)`: sorted-array
/// range `k0..k1` and the [`Shift`] added to `r_ab` for periodic images.
/// One per worker task, reused from particle to particle (no allocation).
#[derive(Debug, Clone, Copy)]
pub struct Runs {
    len: usize,
    runs: [(u32, u32, Shift); MAX_RUNS],
}

impl Default for Runs {
    fn default() -> Self {
        Self {
            len: 0,
            runs: [(0, 0, Shift::NONE); MAX_RUNS],
        }
    }
}

impl Runs {
    /// Empties the list.
    #[inline(always)]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Appends run `k0..k1` with its periodic `shift`.
    #[inline(always)]
    pub(crate) fn push(&mut self, k0: usize, k1: usize, shift: Shift) {
        self.runs[self.len] = (k0 as u32, k1 as u32, shift);
        self.len += 1;
    }

    /// The runs.
    #[inline(always)]
    pub fn as_slice(&self) -> &[(u32, u32, Shift)] {
        &self.runs[..self.len]
    }
}

/// O(N²) reference search: every pair `(a, b)` (including `a == b`) with
/// `|r_a − r_b|² < support²`, periodic in x with period `periodic_length`.
/// For tests and debugging only.
pub fn brute_force_pairs<const D: usize>(
    positions: &[SVector<f64, D>],
    support_radius: f64,
    periodic_length: Option<f64>,
) -> Vec<(usize, usize)> {
    let mut periods = [None; D];
    periods[0] = periodic_length;
    brute_force_pairs_periodic(positions, support_radius, periods)
}

/// [`brute_force_pairs`] periodic along each axis `d` with a period
/// `periods[d]` (m).
pub fn brute_force_pairs_periodic<const D: usize>(
    positions: &[SVector<f64, D>],
    support_radius: f64,
    periods: [Option<f64>; D],
) -> Vec<(usize, usize)> {
    let s2 = support_radius * support_radius;
    let mut out = Vec::new();
    for a in 0..positions.len() {
        for b in 0..positions.len() {
            let mut r = positions[a] - positions[b];
            for (d, period) in periods.iter().enumerate() {
                if let Some(l) = *period {
                    // Nearest image along that axis.
                    r[d] -= l * (r[d] / l).round();
                }
            }
            if r.norm_squared() < s2 {
                out.push((a, b));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests;
