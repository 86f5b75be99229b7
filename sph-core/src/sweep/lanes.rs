//! What the one pair loop (`pair.rs`) needs of a float and of its SIMD
//! vector, and the arrays it reads ([`PairArrays`]): [`SweepFloat`] for
//! the scalar, [`PairLanes`] for the vector (with [`LaneMask`] for its
//! comparison masks), implemented for `f64` on [`F64Lanes`] (two lanes, or
//! eight where the build targets AVX-512) and for `f32` on [`f32x8`].
//! Touches the `f64` packing of `forces` (its loads and separation) and
//! the kernels' lane functions, nothing of the bands or the sums.
//!
//! Where the precisions differ beyond the width, the difference is a
//! method of [`PairLanes`]: the separation `r_ab` (the `f32` one formed
//! in `f64` and rounded once, see `single.rs`), the δ-SPH density
//! difference (`f32` reads the rounded excesses `ρ − ρ0`), the order of
//! the lanes' sum. Another vector width (one chosen at run time) is one
//! more implementation of [`PairLanes`] on its vector type.

use crate::forces::{self, Packed, PackedRun};
use nalgebra::SVector;
use sph_kernels::{f32x8, F64Lanes, Kernel};
use std::ops::{Add, AddAssign, BitAnd, BitAndAssign, Div, Mul, Neg, Sub, SubAssign};

/// A float of the sweep's arrays and sums (`f64` or `f32`).
pub(crate) trait SweepFloat:
    Copy
    + Send
    + Sync
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// `x` rounded to this float (exact for `f64`).
    fn from_f64(x: f64) -> Self;
    /// A neighbour count.
    fn from_count(n: u32) -> Self;
    /// The larger of the two.
    fn max(self, other: Self) -> Self;
}

impl SweepFloat for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const TWO: Self = 2.0;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn from_count(n: u32) -> Self {
        n as f64
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
}

impl SweepFloat for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const TWO: Self = 2.0;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn from_count(n: u32) -> Self {
        n as f32
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f32::max(self, other)
    }
}

/// A comparison mask of the lane vector `V`.
pub(crate) trait LaneMask<V>: Copy + BitAnd<Output = Self> + BitAndAssign {
    /// Whether any lane is set.
    fn any(self) -> bool;
    /// Whether every lane is set.
    fn all(self) -> bool;
    /// Number of lanes set.
    fn count(self) -> u32;
    /// `if_true` in the set lanes, `if_false` in the others.
    fn select(self, if_true: V, if_false: V) -> V;
    /// 1 in the set lanes, 0 in the others.
    fn ones(self) -> V;
}

/// A SIMD vector of the pair loop: [`LANES`](Self::LANES) candidates of
/// one particle at a time, in the float [`Scalar`](Self::Scalar).
pub(crate) trait PairLanes:
    Copy
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + AddAssign
    + SubAssign
{
    /// The float of a lane.
    type Scalar: SweepFloat;
    /// The mask of a comparison.
    type Mask: LaneMask<Self>;
    /// The lanes as an array.
    type Array: AsRef<[Self::Scalar]>;
    /// Number of lanes.
    const LANES: usize;
    /// All lanes 0.
    const ZERO: Self;
    /// All lanes 1.
    const ONE: Self;
    /// All lanes `x`.
    fn splat(x: Self::Scalar) -> Self;
    /// Lanes `k..k + LANES` of `s` (padded past its particles).
    fn load(s: &[Self::Scalar], k: usize) -> Self;
    /// Stores the lanes into `s` (`LANES` long).
    fn store(self, s: &mut [Self::Scalar]);
    /// The lanes as an array.
    fn to_array(self) -> Self::Array;
    /// Square root of each lane.
    fn sqrt(self) -> Self;
    /// Smaller of each pair of lanes.
    fn fast_min(self, other: Self) -> Self;
    /// Lanes `≥ other`.
    fn simd_ge(self, other: Self) -> Self::Mask;
    /// Lanes `= other`.
    fn simd_eq(self, other: Self) -> Self::Mask;
    /// Sum of the lanes, in this width's fixed order.
    fn hsum(self) -> Self::Scalar;
    /// Smallest lane.
    fn hmin(self) -> Self::Scalar;
    /// The kernel's `F = (1/r) dW/dr` at each lane's distance, 1/m^(D+2).
    fn f_lanes<K: Kernel<D>, const D: usize>(kernel: &K, r: Self) -> Self;
    /// The kernel's `W` at each lane's distance, 1/m^D.
    fn w_lanes<K: Kernel<D>, const D: usize>(kernel: &K, r: Self) -> Self;
    /// `r_ab = x_a − x_b` (with the periodic `shift` along x), `|r_ab|²` and
    /// the mask of the candidates `k..k + rem` inside the support
    /// (`|r_ab|² < support2`), from the `f64` positions.
    fn separation<const D: usize>(
        p: &PairArrays<'_, Self::Scalar, D>,
        pos_a: &SVector<f64, D>,
        k: usize,
        rem: usize,
        shift: f64,
        support2: f64,
    ) -> ([Self; D], Self, Self::Mask);
    /// Particle `ka`'s side of the δ-SPH density difference (its density
    /// `rho_a`, or what this precision reads instead).
    fn density_ref<const D: usize>(
        p: &PairArrays<'_, Self::Scalar, D>,
        ka: usize,
        rho_a: Self,
    ) -> Self;
    /// The δ-SPH density difference `ρ_b − ρ_a` of the candidates at `k`
    /// (densities `rho_b`), from `ref_a` of [`density_ref`](Self::density_ref).
    fn density_difference<const D: usize>(
        p: &PairArrays<'_, Self::Scalar, D>,
        k: usize,
        rho_b: Self,
        ref_a: Self,
    ) -> Self;
}

/// The arrays the pair loop reads, in cell order, all of one length (one
/// bounds check per chunk): the `f64` packing and the quantities in the
/// sweep's float `T`.
pub(crate) struct PairArrays<'a, T, const D: usize> {
    /// The `f64` packing (its fluid counts; its positions and lanes for
    /// the `f64` separation).
    pub fluid: PackedRun<'a, D>,
    /// Position components (`f64` whatever `T`), m.
    pub pos: [&'a [f64]; D],
    /// Velocity components, m/s.
    pub vel: [&'a [T]; D],
    /// Velocity in the viscous terms, m/s.
    pub visc_vel: [&'a [T]; D],
    /// Volume m/ρ, m^D.
    pub volume: &'a [T],
    /// Pressure, Pa.
    pub pressure: &'a [T],
    /// Density, kg/m^D.
    pub density: &'a [T],
    /// `ρ − ρ0` of the particle's phase (0 on walls), kg/m^D: read by
    /// the `f32` δ-SPH term only (empty in `f64`).
    pub excess: &'a [T],
    /// 1/density.
    pub inv_density: &'a [T],
    /// Mass, kg.
    pub mass: &'a [T],
    /// Effective dynamic viscosity, Pa·s.
    pub viscosity: &'a [T],
    /// α c0 of the particle's phase, m/s.
    pub alpha_c: &'a [T],
    /// Phase index, or the wall tag.
    pub tag: &'a [T],
    // ---- Kernel-gradient correction (issue 39, item 3) ----
    /// Component `(d, e)` of each particle's correction matrix `L`
    /// (the same array for `(e, d)`); empty slices while it is off.
    pub corr: [[&'a [T]; D]; D],
}

/// The correction arrays `c` (`D(D+1)/2` of them, or none) as the full
/// `D × D` of [`PairArrays::corr`], each over its first `e` entries.
#[inline(always)]
pub(crate) fn correction_slices<T, const D: usize>(c: &[Vec<T>], e: usize) -> [[&[T]; D]; D] {
    std::array::from_fn(|d| {
        std::array::from_fn(|f| {
            if c.is_empty() {
                &[][..]
            } else {
                &c[crate::gradient_correction::sym::<D>(d, f)][..e]
            }
        })
    })
}

/// Where a band's pair loop takes its [`PairArrays`] from. The band
/// builds them itself ([`arrays`](Self::arrays) is inlined into it), so
/// that the compiler sees every array cut to one length: one bounds check
/// per chunk serves them all.
pub(crate) trait PairSource<T, const D: usize>: Sync {
    /// The arrays of the first `n` particles, all over `n + LANES − 1`
    /// entries.
    fn arrays(&self, n: usize) -> PairArrays<'_, T, D>;
}

/// The `f64` arrays: the packing itself.
impl<const D: usize> PairSource<f64, D> for Packed<D> {
    #[inline(always)]
    fn arrays(&self, n: usize) -> PairArrays<'_, f64, D> {
        let pk = self.lanes(n);
        PairArrays {
            pos: pk.pos,
            vel: pk.vel,
            visc_vel: pk.visc_vel,
            volume: pk.volume,
            pressure: pk.pressure,
            density: pk.density,
            excess: &[],
            inv_density: pk.inv_density,
            mass: pk.mass,
            viscosity: pk.viscosity,
            alpha_c: pk.alpha_c,
            tag: pk.tag,
            corr: correction_slices(&self.correction, n + forces::LANES - 1),
            fluid: pk,
        }
    }
}

/// The methods of [`PairLanes`] that are the `wide` vector `$v`'s own,
/// and the kernel's lane functions `$f` (F) and `$w` (W) at its width.
macro_rules! wide_lanes {
    ($v:ty, $f:ident, $w:ident) => {
        #[inline(always)]
        fn f_lanes<K: Kernel<D>, const D: usize>(kernel: &K, r: Self) -> Self {
            kernel.$f(r)
        }
        #[inline(always)]
        fn w_lanes<K: Kernel<D>, const D: usize>(kernel: &K, r: Self) -> Self {
            kernel.$w(r)
        }
        #[inline(always)]
        fn splat(x: Self::Scalar) -> Self {
            <$v>::splat(x)
        }
        #[inline(always)]
        fn store(self, s: &mut [Self::Scalar]) {
            s.copy_from_slice(self.as_array());
        }
        #[inline(always)]
        fn to_array(self) -> Self::Array {
            <$v>::to_array(self)
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            <$v>::sqrt(self)
        }
        #[inline(always)]
        fn fast_min(self, other: Self) -> Self {
            <$v>::fast_min(self, other)
        }
        #[inline(always)]
        fn simd_ge(self, other: Self) -> Self {
            <$v>::simd_ge(self, other)
        }
        #[inline(always)]
        fn simd_eq(self, other: Self) -> Self {
            <$v>::simd_eq(self, other)
        }
    };
}

/// [`LaneMask`] for the `wide` vector `$v`, whose comparisons give a
/// vector of all-ones and all-zeros lanes.
macro_rules! wide_mask {
    ($v:ty) => {
        impl LaneMask<$v> for $v {
            #[inline(always)]
            fn any(self) -> bool {
                <$v>::any(self)
            }
            #[inline(always)]
            fn all(self) -> bool {
                <$v>::all(self)
            }
            #[inline(always)]
            fn count(self) -> u32 {
                self.to_bitmask().count_ones()
            }
            #[inline(always)]
            fn select(self, if_true: Self, if_false: Self) -> Self {
                <$v>::select(self, if_true, if_false)
            }
            #[inline(always)]
            fn ones(self) -> Self {
                self & <$v>::ONE
            }
        }
    };
}

/// The `f64` lanes: [`forces`]' loads, separation and lane sum.
impl PairLanes for F64Lanes {
    type Scalar = f64;
    type Mask = F64Lanes;
    type Array = [f64; forces::LANES];
    const LANES: usize = forces::LANES;
    const ZERO: Self = F64Lanes::ZERO;
    const ONE: Self = F64Lanes::ONE;
    wide_lanes!(F64Lanes, f_lanes, w_lanes);
    #[inline(always)]
    fn load(s: &[f64], k: usize) -> Self {
        forces::load(s, k)
    }
    /// In lane order from 0 ([`forces::hsum`]).
    #[inline(always)]
    fn hsum(self) -> f64 {
        forces::hsum(self)
    }
    #[inline(always)]
    fn hmin(self) -> f64 {
        forces::hmin(self)
    }
    /// [`forces::separation`], in `f64` throughout.
    #[inline(always)]
    fn separation<const D: usize>(
        p: &PairArrays<'_, f64, D>,
        pos_a: &SVector<f64, D>,
        k: usize,
        rem: usize,
        shift: f64,
        support2: f64,
    ) -> ([Self; D], Self, Self) {
        forces::separation(&p.fluid, pos_a, k, rem, shift, support2)
    }
    /// `ρ_a` itself.
    #[inline(always)]
    fn density_ref<const D: usize>(_: &PairArrays<'_, f64, D>, _: usize, rho_a: Self) -> Self {
        rho_a
    }
    /// `ρ_b − ρ_a`.
    #[inline(always)]
    fn density_difference<const D: usize>(
        _: &PairArrays<'_, f64, D>,
        _: usize,
        rho_b: Self,
        ref_a: Self,
    ) -> Self {
        rho_b - ref_a
    }
}

wide_mask!(F64Lanes);

/// Width of the single-precision pair loop.
const F32_LANES: usize = 8;

/// Lanes `0..rem` set (all when `rem ≥ 8`).
#[inline(always)]
fn lane_mask_f32(rem: usize) -> f32x8 {
    f32x8::new([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]).simd_lt(f32x8::splat(rem as f32))
}

/// The `f32` lanes, eight at a time (see `single.rs` for why eight).
impl PairLanes for f32x8 {
    type Scalar = f32;
    type Mask = f32x8;
    type Array = [f32; F32_LANES];
    const LANES: usize = F32_LANES;
    const ZERO: Self = f32x8::ZERO;
    const ONE: Self = f32x8::ONE;
    wide_lanes!(f32x8, f_lanes_f32, w_lanes_f32);
    #[inline(always)]
    fn load(s: &[f32], k: usize) -> Self {
        let a: [f32; F32_LANES] = s[k..k + F32_LANES].try_into().expect("padded array");
        f32x8::new(a)
    }
    /// Pairwise, in a fixed tree.
    #[inline(always)]
    fn hsum(self) -> f32 {
        let a = self.to_array();
        ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
    }
    #[inline(always)]
    fn hmin(self) -> f32 {
        let a = self.to_array();
        a.iter().fold(f32::INFINITY, |m, &x| m.min(x))
    }
    /// `r_ab` in `f64`, rounded once (see `single.rs`).
    #[inline(always)]
    fn separation<const D: usize>(
        p: &PairArrays<'_, f32, D>,
        pos_a: &SVector<f64, D>,
        k: usize,
        rem: usize,
        shift: f64,
        support2: f64,
    ) -> ([Self; D], Self, Self) {
        let mut r = [f32x8::ZERO; D];
        for d in 0..D {
            let xb: [f64; F32_LANES] = p.pos[d][k..k + F32_LANES].try_into().expect("padded");
            let sh = if d == 0 { shift } else { 0.0 };
            r[d] = f32x8::new(xb.map(|x| (pos_a[d] - x + sh) as f32));
        }
        let mut r2 = r[0] * r[0];
        for d in 1..D {
            r2 += r[d] * r[d];
        }
        let mut active = r2.simd_lt(f32x8::splat(support2 as f32));
        if rem < F32_LANES {
            active &= lane_mask_f32(rem);
        }
        (r, r2, active)
    }
    /// The rounded excess `ρ_a − ρ0` (see `single::round_packed`).
    #[inline(always)]
    fn density_ref<const D: usize>(p: &PairArrays<'_, f32, D>, ka: usize, _: Self) -> Self {
        f32x8::splat(p.excess[ka])
    }
    /// The difference of the rounded excesses, `(ρ_b − ρ0) − (ρ_a − ρ0)`.
    #[inline(always)]
    fn density_difference<const D: usize>(
        p: &PairArrays<'_, f32, D>,
        k: usize,
        _: Self,
        ref_a: Self,
    ) -> Self {
        Self::load(p.excess, k) - ref_a
    }
}

wide_mask!(f32x8);
