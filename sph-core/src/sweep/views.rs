//! The sums a sweep writes, seen by its bands: the whole arrays
//! ([`SumArrays`]), a band's part of them ([`View`], split between the
//! bands by `bands::sweep_bands`), that part at one common length
//! ([`RunSums`]) and the vector add into them ([`add_lanes`]). Generic over
//! the float of the sums; touches no particle data.

use super::bands::BandView;
use super::lanes::PairLanes;

/// The per-particle sums of a sweep, whole (cell order, padded past the
/// particles), in the float `T`.
pub(crate) struct SumArrays<'a, T, const D: usize> {
    /// Σ of the force terms without gravity, m/s².
    pub acc: &'a mut [Vec<T>; D],
    /// Density rate, kg/m^D/s.
    pub drho: &'a mut [T],
    /// XSPH velocity correction before ε, m/s.
    pub xs: &'a mut [Vec<T>; D],
    /// Largest |μ_ab| of the pairs evaluated from the particle, m/s.
    pub mu: &'a mut [T],
    /// Neighbour count.
    pub nb: &'a mut [T],
}

impl<T, const D: usize> SumArrays<'_, T, D> {
    /// A view of all of the sums, from sorted index 0.
    pub fn view(&mut self) -> View<'_, T, D> {
        let mut acc = self.acc.iter_mut();
        let mut xs = self.xs.iter_mut();
        View {
            base: 0,
            acc: std::array::from_fn(|_| &mut acc.next().expect("D arrays")[..]),
            drho: &mut self.drho[..],
            xs: std::array::from_fn(|_| &mut xs.next().expect("D arrays")[..]),
            mu: &mut self.mu[..],
            nb: &mut self.nb[..],
        }
    }
}

/// Sub-slices `k0..k1` of the sums of a view (exactly the run).
pub(crate) struct RunSums<'a, T, const D: usize> {
    pub acc: [&'a mut [T]; D],
    pub drho: &'a mut [T],
    pub xs: [&'a mut [T]; D],
    pub mu: &'a mut [T],
    pub nb: &'a mut [T],
}

/// Mutable views of the sums over a range of sorted indices starting at
/// `base`.
pub(crate) struct View<'a, T, const D: usize> {
    pub base: usize,
    acc: [&'a mut [T]; D],
    drho: &'a mut [T],
    xs: [&'a mut [T]; D],
    mu: &'a mut [T],
    nb: &'a mut [T],
}

impl<T: Send, const D: usize> BandView for View<'_, T, D> {
    fn empty() -> Self {
        View::empty()
    }
    fn split_at(self, at: usize) -> (Self, Self) {
        View::split_at(self, at)
    }
}

impl<'a, T, const D: usize> View<'a, T, D> {
    /// All the view's arrays re-sliced to one common length, so that one
    /// bounds check per chunk serves every array.
    #[inline(always)]
    pub fn whole(&mut self) -> RunSums<'_, T, D> {
        let len = self.drho.len();
        let mut acc = self.acc.iter_mut();
        let mut xs = self.xs.iter_mut();
        RunSums {
            acc: std::array::from_fn(|_| &mut acc.next().expect("D arrays")[..len]),
            drho: &mut self.drho[..len],
            xs: std::array::from_fn(|_| &mut xs.next().expect("D arrays")[..len]),
            mu: &mut self.mu[..len],
            nb: &mut self.nb[..len],
        }
    }

    /// A view of nothing.
    fn empty() -> Self {
        View {
            base: 0,
            acc: std::array::from_fn(|_| <&mut [T]>::default()),
            drho: <&mut [T]>::default(),
            xs: std::array::from_fn(|_| <&mut [T]>::default()),
            mu: <&mut [T]>::default(),
            nb: <&mut [T]>::default(),
        }
    }

    /// Splits at sorted index `at` (≥ base).
    fn split_at(self, at: usize) -> (Self, Self) {
        let m = at - self.base;
        let mut acc = self.acc;
        let mut xs = self.xs;
        let mut acc_r: [&'a mut [T]; D] = std::array::from_fn(|_| <&mut [T]>::default());
        let mut xs_r: [&'a mut [T]; D] = std::array::from_fn(|_| <&mut [T]>::default());
        for d in 0..D {
            let (l, r) = std::mem::take(&mut acc[d]).split_at_mut(m);
            acc[d] = l;
            acc_r[d] = r;
            let (l, r) = std::mem::take(&mut xs[d]).split_at_mut(m);
            xs[d] = l;
            xs_r[d] = r;
        }
        let (drho_l, drho_r) = self.drho.split_at_mut(m);
        let (mu_l, mu_r) = self.mu.split_at_mut(m);
        let (nb_l, nb_r) = self.nb.split_at_mut(m);
        (
            View {
                base: self.base,
                acc,
                drho: drho_l,
                xs,
                mu: mu_l,
                nb: nb_l,
            },
            View {
                base: at,
                acc: acc_r,
                drho: drho_r,
                xs: xs_r,
                mu: mu_r,
                nb: nb_r,
            },
        )
    }
}

/// Adds lanes `v` to `s[i..i + rem]` (all of them when `full`). The lanes
/// past a run's end hold exact zeros (their kernel factor is selected to 0
/// and multiplies every contribution), so they are added too, a whole
/// vector at a time, wherever the view extends that far (`full`): a run's
/// last chunk then costs one vector add instead of up to `LANES − 1`
/// scalar ones, each a branch of its own.
#[inline(always)]
pub(crate) fn add_lanes<L: PairLanes>(s: &mut [L::Scalar], i: usize, rem: usize, full: bool, v: L) {
    if full {
        let cur = L::load(s, i);
        (cur + v).store(&mut s[i..i + L::LANES]);
    } else {
        // Not full: a run's last chunk, so rem < LANES.
        debug_assert!(rem < L::LANES);
        let v = v.to_array();
        let v = v.as_ref();
        for l in 0..rem {
            s[i + l] += v[l];
        }
    }
}
