//! A scene file with its parameters evaluated, and the readers of its
//! values that every section uses: numbers, vectors, required and optional
//! keys, each error naming the value's key path. The sections' own readers
//! are `impl Case` blocks in their files (`config`, `materials`, `items`,
//! `outputs`, `references`); this file uses only `expr` and the parent's
//! types.

use super::expr::{Num, Params};
use super::{SceneFile, SceneFileError};
use crate::core::MemoryLimit;
use std::path::Path;

/// A file with its parameters evaluated.
pub struct Case<'a> {
    pub(super) file: &'a SceneFile,
    pub(super) path: &'a Path,
    params: Params,
}

impl<'a> Case<'a> {
    /// Evaluates the parameters of `file`.
    pub fn new(file: &'a SceneFile, path: &'a Path) -> Result<Self, SceneFileError> {
        let err = |message| SceneFileError {
            file: path.to_path_buf(),
            message,
        };
        let mut params = Params::evaluate(&file.parameters).map_err(err)?;
        // `t_end` may be used by the other values (snapshot instants).
        let t_end = params
            .eval(&file.run.t_end)
            .map_err(|e| err(format!("run.t_end: {e}")))?;
        params.define("t_end", t_end);
        Ok(Self { file, path, params })
    }

    /// An error of this file.
    pub(super) fn err(&self, message: impl Into<String>) -> SceneFileError {
        SceneFileError {
            file: self.path.to_path_buf(),
            message: message.into(),
        }
    }

    /// The value of the number `n` at `key`.
    pub(super) fn num(&self, key: &str, n: &Num) -> Result<f64, SceneFileError> {
        self.params
            .eval(n)
            .map_err(|e| self.err(format!("{key}: {e}")))
    }

    /// The value at `key`, `default` when absent.
    pub(super) fn opt(
        &self,
        key: &str,
        n: &Option<Num>,
        default: f64,
    ) -> Result<f64, SceneFileError> {
        n.as_ref().map_or(Ok(default), |n| self.num(key, n))
    }

    /// The vector of `D` values at `key`.
    pub(super) fn vector<const D: usize>(
        &self,
        key: &str,
        v: &[Num],
    ) -> Result<[f64; D], SceneFileError> {
        if v.len() != D {
            return Err(self.err(format!(
                "{key}: {} values for a {D}-D scene, expected {D}",
                v.len()
            )));
        }
        let mut out = [0.0; D];
        for (d, n) in v.iter().enumerate() {
            out[d] = self.num(&format!("{key}[{d}]"), n)?;
        }
        Ok(out)
    }

    /// The value at `key`, refused when absent.
    pub(super) fn required(&self, key: &str, n: &Option<Num>) -> Result<f64, SceneFileError> {
        let n = n
            .as_ref()
            .ok_or_else(|| self.err(format!("{key}: missing")))?;
        self.num(key, n)
    }

    /// The end time (s).
    pub fn t_end(&self) -> Result<f64, SceneFileError> {
        let t = self.num("run.t_end", &self.file.run.t_end)?;
        if t > 0.0 {
            Ok(t)
        } else {
            Err(self.err(format!("run.t_end must be > 0 s, got {t}")))
        }
    }

    /// The memory limit of `solver.memory_limit`.
    pub(super) fn memory_limit(&self) -> Result<MemoryLimit, SceneFileError> {
        match &self.file.solver.memory_limit {
            None => Ok(MemoryLimit::default()),
            Some(t) => t
                .parse()
                .map_err(|e| self.err(format!("solver.memory_limit: {e}"))),
        }
    }
}
