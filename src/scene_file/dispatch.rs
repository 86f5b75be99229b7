//! The types a file's run is made of: the kernels a file can name
//! ([`NewKernel`]) and `dispatch!`, which calls a generic step for the
//! file's kernel, rheology and dimension. Uses no other file of
//! `scene_file`.

use crate::kernels::{CubicSpline, Kernel, KernelError, WendlandC2};

/// Kernels the file can name.
pub trait NewKernel<const D: usize>: Kernel<D> + Sized {
    /// The kernel of smoothing length `h` (m).
    fn make(h: f64) -> Result<Self, KernelError>;
}

impl<const D: usize> NewKernel<D> for WendlandC2<D> {
    fn make(h: f64) -> Result<Self, KernelError> {
        WendlandC2::new(h)
    }
}

impl<const D: usize> NewKernel<D> for CubicSpline<D> {
    fn make(h: f64) -> Result<Self, KernelError> {
        CubicSpline::new(h)
    }
}

/// Calls `$f::<K, R, D>` for the file's kernel, rheology and dimension: a
/// Newtonian type when no material is Bingham or viscoplastic, so a
/// Newtonian scene skips the strain-rate pass, as the API's would; the
/// viscoplastic type when any material is (its water is Newtonian in it,
/// to the bit), Bingham otherwise.
macro_rules! dispatch {
    ($case:expr, $f:ident ( $($arg:expr),* )) => {{
        use $crate::kernels::{CubicSpline, WendlandC2};
        use $crate::rheology::{Bingham, Newtonian, Viscoplastic};
        let file = $case.file;
        let bingham = file.material.iter().any(|m| m.rheology.model == "bingham");
        let viscoplastic = file.material.iter().any(|m| m.rheology.model == "viscoplastic");
        if bingham && viscoplastic {
            return Err($case
                .err("material: bingham and viscoplastic materials in one scene; write the Bingham one as \
                      viscoplastic (flow_index 1, exponent (alpha - 1) mu / yield_stress)")
                .into());
        }
        let cubic = match file.solver.kernel.as_deref().unwrap_or("wendland") {
            "wendland" => false,
            "cubic" => true,
            o => return Err($case.err(format!("solver.kernel must be \"wendland\" or \"cubic\", got {o:?}")).into()),
        };
        match (file.scene.dimension, cubic, bingham) {
            (2, false, _) if viscoplastic => $f::<WendlandC2<2>, Viscoplastic, 2>($($arg),*),
            (2, true, _) if viscoplastic => $f::<CubicSpline<2>, Viscoplastic, 2>($($arg),*),
            (3, false, _) if viscoplastic => $f::<WendlandC2<3>, Viscoplastic, 3>($($arg),*),
            (3, true, _) if viscoplastic => $f::<CubicSpline<3>, Viscoplastic, 3>($($arg),*),
            (2, false, false) => $f::<WendlandC2<2>, Newtonian, 2>($($arg),*),
            (2, false, true) => $f::<WendlandC2<2>, Bingham, 2>($($arg),*),
            (2, true, false) => $f::<CubicSpline<2>, Newtonian, 2>($($arg),*),
            (2, true, true) => $f::<CubicSpline<2>, Bingham, 2>($($arg),*),
            (3, false, false) => $f::<WendlandC2<3>, Newtonian, 3>($($arg),*),
            (3, false, true) => $f::<WendlandC2<3>, Bingham, 3>($($arg),*),
            (3, true, false) => $f::<CubicSpline<3>, Newtonian, 3>($($arg),*),
            (3, true, true) => $f::<CubicSpline<3>, Bingham, 3>($($arg),*),
            (d, _, _) => Err($case.err(format!("scene.dimension must be 2 or 3, got {d}")).into()),
        }
    }};
}
pub(super) use dispatch;
