//! `motion = { kind = …, … }` of a moving item: the [`Motion`] each kind
//! builds, its keys checked (a key of another kind is refused by name), its
//! values read with the file's parameters. The kinds and their keys
//! (SI units, angles in radians):
//!
//! | kind | keys |
//! |---|---|
//! | `linear` (default) | `velocity`, `start`, `end` |
//! | `sinusoidal` | `amplitude` (vector), `frequency`, `phase`, `start`, `end` |
//! | `accelerated` | `acceleration` (vector), `ramp`, `start`, `end` |
//! | `rotation` | `centre`, `axis`, `rate` or (`angle_amplitude`, `frequency`, `phase`), `start`, `end` |
//! | `table` | `file` (CSV: a header, then `t, x, y[, z]`, relative to the scene file) |
//! | `piston` | `height`, `period`, `depth`, `order`, `ramp_periods`, `start` |
//! | `flap` | `height`, `period`, `depth`, `hinge`, `ramp_periods`, `start` |
//! | `sequence` | `parts` (motions, in turn) |
//!
//! The wave makers take the scene's gravity. The table is read with the
//! `csv` crate.

use super::Item;
use super::SceneFileError;
use crate::core::{
    AcceleratedMotion, AngleLaw, FlapWaveMaker, LinearMotion, Motion, MotionSequence,
    PistonWaveMaker, RotationMotion, SinusoidalMotion, TabulatedMotion, WaveMakerTheory, WaveOrder,
};
use crate::scene_file::expr::Num;
use crate::scene_file::MotionSpec;
use nalgebra::SVector;
use std::sync::Arc;

/// The keys each kind takes.
const KEYS: [(&str, &[&str]); 8] = [
    ("linear", &["velocity", "start", "end"]),
    (
        "sinusoidal",
        &["amplitude", "frequency", "phase", "start", "end"],
    ),
    ("accelerated", &["acceleration", "ramp", "start", "end"]),
    (
        "rotation",
        &[
            "centre",
            "axis",
            "rate",
            "angle_amplitude",
            "frequency",
            "phase",
            "start",
            "end",
        ],
    ),
    ("table", &["file"]),
    (
        "piston",
        &[
            "height",
            "period",
            "depth",
            "order",
            "ramp_periods",
            "start",
        ],
    ),
    (
        "flap",
        &[
            "height",
            "period",
            "depth",
            "hinge",
            "ramp_periods",
            "start",
        ],
    ),
    ("sequence", &["parts"]),
];

/// The keys present in `m`.
fn present(m: &MotionSpec) -> Vec<&'static str> {
    let keys = [
        ("velocity", m.velocity.is_some()),
        ("start", m.start.is_some()),
        ("end", m.end.is_some()),
        ("amplitude", m.amplitude.is_some()),
        ("frequency", m.frequency.is_some()),
        ("phase", m.phase.is_some()),
        ("acceleration", m.acceleration.is_some()),
        ("ramp", m.ramp.is_some()),
        ("centre", m.centre.is_some()),
        ("axis", m.axis.is_some()),
        ("rate", m.rate.is_some()),
        ("angle_amplitude", m.angle_amplitude.is_some()),
        ("file", m.file.is_some()),
        ("height", m.height.is_some()),
        ("period", m.period.is_some()),
        ("depth", m.depth.is_some()),
        ("order", m.order.is_some()),
        ("ramp_periods", m.ramp_periods.is_some()),
        ("hinge", m.hinge.is_some()),
        ("parts", m.parts.is_some()),
    ];
    keys.into_iter().filter(|k| k.1).map(|k| k.0).collect()
}

impl Item<'_, '_> {
    /// The motion of this item's `motion` key.
    pub(super) fn motion<const D: usize>(
        &self,
        m: &MotionSpec,
        gravity: f64,
    ) -> Result<Arc<dyn Motion<D>>, SceneFileError> {
        self.motion_at::<D>(m, &format!("{}.motion", self.key), gravity)
    }

    /// The motion `m` at key path `key`.
    fn motion_at<const D: usize>(
        &self,
        m: &MotionSpec,
        key: &str,
        gravity: f64,
    ) -> Result<Arc<dyn Motion<D>>, SceneFileError> {
        let case = self.case;
        let kind = m.kind.as_deref().unwrap_or("linear");
        let Some((_, allowed)) = KEYS.iter().find(|(k, _)| *k == kind) else {
            let kinds: Vec<&str> = KEYS.iter().map(|k| k.0).collect();
            return Err(self.err(format!(
                "{key}.kind: unknown motion {kind:?} (kinds: {kinds:?})"
            )));
        };
        if let Some(k) = present(m).into_iter().find(|k| !allowed.contains(k)) {
            return Err(self.err(format!(
                "{key}.{k}: not a key of motion kind {kind:?} (its keys: {allowed:?})"
            )));
        }
        let num = |name: &str, n: &Option<Num>| case.required(&format!("{key}.{name}"), n);
        let opt = |name: &str, n: &Option<Num>, d: f64| case.opt(&format!("{key}.{name}"), n, d);
        let vector =
            |name: &str, v: &Option<Vec<Num>>| -> Result<SVector<f64, D>, SceneFileError> {
                let v = v
                    .as_ref()
                    .ok_or_else(|| self.err(format!("{key}.{name}: missing")))?;
                Ok(case.vector::<D>(&format!("{key}.{name}"), v)?.into())
            };
        let start = opt("start", &m.start, 0.0)?;
        let end = m
            .end
            .as_ref()
            .map(|e| case.num(&format!("{key}.end"), e))
            .transpose()?;
        let theory = || -> Result<WaveMakerTheory, SceneFileError> {
            Ok(WaveMakerTheory::new(
                num("height", &m.height)?,
                num("period", &m.period)?,
                num("depth", &m.depth)?,
                gravity,
            ))
        };
        let motion: Arc<dyn Motion<D>> = match kind {
            "linear" => {
                let mut l = LinearMotion::new(start, vector("velocity", &m.velocity)?);
                l.end_time = end;
                Arc::new(l)
            }
            "sinusoidal" => Arc::new(
                SinusoidalMotion::new(
                    vector("amplitude", &m.amplitude)?,
                    num("frequency", &m.frequency)?,
                )
                .with_phase(opt("phase", &m.phase, 0.0)?)
                .between(start, end),
            ),
            "accelerated" => {
                let mut a = AcceleratedMotion::new(
                    vector("acceleration", &m.acceleration)?,
                    opt("ramp", &m.ramp, 0.0)?,
                );
                a.start_time = start;
                a.end_time = end;
                Arc::new(a)
            }
            "rotation" => {
                let axis = match &m.axis {
                    None => [0.0, 0.0, 1.0],
                    Some(a) => case.vector::<3>(&format!("{key}.axis"), a)?,
                };
                let angle = match (&m.rate, &m.angle_amplitude) {
                    (Some(_), None) if m.frequency.is_none() && m.phase.is_none() => {
                        AngleLaw::Constant {
                            rate: num("rate", &m.rate)?,
                        }
                    }
                    (None, Some(_)) => AngleLaw::Sinusoidal {
                        amplitude: num("angle_amplitude", &m.angle_amplitude)?,
                        frequency: num("frequency", &m.frequency)?,
                        phase: opt("phase", &m.phase, 0.0)?,
                    },
                    _ => {
                        return Err(self.err(format!(
                            "{key}: a rotation takes either rate (rad/s) or angle_amplitude (rad) with frequency (Hz) and phase"
                        )))
                    }
                };
                Arc::new(
                    RotationMotion::new(vector("centre", &m.centre)?, axis, angle)
                        .between(start, end),
                )
            }
            "table" => Arc::new(self.table::<D>(m, key)?),
            "piston" => {
                let mut p = PistonWaveMaker::new(theory()?);
                p.order = match m.order.unwrap_or(1) {
                    1 => WaveOrder::First,
                    2 => WaveOrder::Second,
                    o => {
                        return Err(self.err(format!(
                            "{key}.order: 1 or 2 (Madsen's second order), got {o}"
                        )))
                    }
                };
                p.ramp_periods = opt("ramp_periods", &m.ramp_periods, p.ramp_periods)?;
                p.start_time = start;
                Arc::new(p)
            }
            "flap" => {
                let mut f = FlapWaveMaker::new(theory()?, vector("hinge", &m.hinge)?);
                f.ramp_periods = opt("ramp_periods", &m.ramp_periods, f.ramp_periods)?;
                f.start_time = start;
                Arc::new(f)
            }
            _ => {
                let parts = m
                    .parts
                    .as_ref()
                    .ok_or_else(|| self.err(format!("{key}.parts: missing")))?;
                let parts = parts
                    .iter()
                    .enumerate()
                    .map(|(k, p)| self.motion_at::<D>(p, &format!("{key}.parts[{k}]"), gravity))
                    .collect::<Result<Vec<_>, _>>()?;
                Arc::new(MotionSequence::new(parts))
            }
        };
        motion
            .check()
            .map_err(|e| self.err(format!("{key}: {e}")))?;
        Ok(motion)
    }

    /// The table of `m.file`, relative to the scene file.
    fn table<const D: usize>(
        &self,
        m: &MotionSpec,
        key: &str,
    ) -> Result<TabulatedMotion<D>, SceneFileError> {
        let name = m
            .file
            .as_ref()
            .ok_or_else(|| self.err(format!("{key}.file: missing")))?;
        let path = self
            .case
            .path
            .parent()
            .unwrap_or_else(|| std::path::Path::new("."))
            .join(name);
        let fail = |what: String| self.err(format!("{key}.file ({}): {what}", path.display()));
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_path(&path)
            .map_err(|e| fail(e.to_string()))?;
        let (mut times, mut positions) = (Vec::new(), Vec::new());
        for (row, record) in reader.records().enumerate() {
            let record = record.map_err(|e| fail(e.to_string()))?;
            // Row numbers count the header as row 1.
            let line = row + 2;
            if record.len() != D + 1 {
                return Err(fail(format!(
                    "row {line} has {} columns, expected {} (t and {D} coordinates)",
                    record.len(),
                    D + 1
                )));
            }
            let mut v = [0.0; 4];
            for (c, field) in record.iter().enumerate() {
                v[c] = field.parse::<f64>().map_err(|_| {
                    fail(format!(
                        "row {line}, column {}: {field:?} is not a number",
                        c + 1
                    ))
                })?;
            }
            times.push(v[0]);
            positions.push(SVector::<f64, D>::from_fn(|d, _| v[d + 1]));
        }
        TabulatedMotion::new(times, positions).map_err(|e| fail(e.to_string()))
    }
}
