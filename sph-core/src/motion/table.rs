//! A translation given as a time series (a gate opening along a measured
//! law, a paddle signal from a wave generator).

use super::{check_finite, require, Motion, Pose};
use crate::error::SceneError;
use nalgebra::SVector;

/// Piecewise-linear displacements of a time series: the rows `(t_k, x_k)`
/// (s, m), the positions taken relative to the first row, so the wall is at
/// its built place until `t_0`, moves at `(x_{k+1} − x_k)/(t_{k+1} − t_k)`
/// between rows, and stays at `x_last − x_0` after the last row.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedMotion<const D: usize> {
    times: Vec<f64>,
    positions: Vec<SVector<f64, D>>,
}

impl<const D: usize> TabulatedMotion<D> {
    /// The series of `times` (s, strictly increasing) and `positions` (m),
    /// at least two rows; refused by name and value otherwise.
    pub fn new(times: Vec<f64>, positions: Vec<SVector<f64, D>>) -> Result<Self, SceneError> {
        let m = Self { times, positions };
        m.check()?;
        Ok(m)
    }

    /// The times of the rows (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }
}

impl<const D: usize> Motion<D> for TabulatedMotion<D> {
    fn pose(&self, t: f64) -> Pose<D> {
        let (ts, xs) = (&self.times, &self.positions);
        let n = ts.len();
        if t < ts[0] {
            return Pose::identity();
        }
        if t >= ts[n - 1] {
            return Pose::translation(xs[n - 1] - xs[0], SVector::zeros());
        }
        // The row k with t_k ≤ t < t_{k+1}.
        let k = ts.partition_point(|&tk| tk <= t) - 1;
        let slope = (xs[k + 1] - xs[k]) / (ts[k + 1] - ts[k]);
        Pose::translation(xs[k] - xs[0] + slope * (t - ts[k]), slope)
    }

    fn window(&self) -> (f64, Option<f64>) {
        (self.times[0], self.times.last().copied())
    }

    fn check(&self) -> Result<(), SceneError> {
        let n = self.times.len();
        require(
            n >= 2 && self.positions.len() == n,
            "motion.table",
            "at least two rows, each a time and a position",
            n as f64,
        )?;
        check_finite(
            "motion.table time",
            "finite (s)",
            self.times.iter().copied(),
        )?;
        check_finite(
            "motion.table position",
            "finite (m)",
            self.positions.iter().flat_map(|x| x.iter().copied()),
        )?;
        for w in self.times.windows(2) {
            require(
                w[1] > w[0],
                "motion.table time",
                "strictly increasing",
                w[1],
            )?;
        }
        Ok(())
    }
}
