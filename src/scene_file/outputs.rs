//! `[output]`: what a run writes, as a [`Runner`] set up step by step:
//! its folder and snapshot window, its gauge samples, snapshots, probes,
//! 3-D views, pictures and checkpoints. Uses `case`; the run's own options
//! (progress, interrupt, resume) are set by `run`.

use super::case::Case;
use super::expr::Num;
use super::{SceneFileError, ViewSpec};
use crate::output::{ColourBy, View};
use crate::runner::{GifOptions, Runner};
use std::path::PathBuf;

impl Case<'_> {
    /// The runner of the file's `[output]` for a run to `t_end` (s),
    /// writing into `out` (the file's `output.folder` when `None`, else
    /// `out/<scene name>`).
    pub(super) fn runner<const D: usize>(
        &self,
        out: Option<PathBuf>,
        t_end: f64,
    ) -> Result<Runner, SceneFileError> {
        let f = &self.file;
        let o = &f.output;
        let out = out.unwrap_or_else(|| {
            PathBuf::from(
                o.folder
                    .clone()
                    .unwrap_or_else(|| format!("out/{}", f.scene.name)),
            )
        });
        let (wlo, whi) = self.window::<D>()?;
        let mut r = Runner::new(
            out,
            &f.scene.name,
            ((wlo[0], whi[0]), (wlo[D - 1], whi[D - 1])),
        );
        if let Some(n) = o.frames {
            r.frames = n;
        }
        if let Some(n) = &o.gauge_samples {
            r.gauge_samples = self.gauge_samples(n)?;
        }
        self.snapshots(&mut r, t_end)?;
        self.level_probes(&mut r)?;
        self.views(&mut r)?;
        self.pressure_probes::<D>(&mut r)?;
        self.pictures(&mut r)?;
        self.checkpoints(&mut r, t_end)?;
        Ok(r)
    }

    /// The snapshot window `output.window` (m; default the domain).
    fn window<const D: usize>(&self) -> Result<([f64; D], [f64; D]), SceneFileError> {
        let f = &self.file;
        Ok(match &f.output.window {
            Some(w) => (
                self.vector::<D>("output.window.min", &w.min)?,
                self.vector::<D>("output.window.max", &w.max)?,
            ),
            None => (
                self.vector::<D>("scene.domain.min", &f.scene.domain.min)?,
                self.vector::<D>("scene.domain.max", &f.scene.domain.max)?,
            ),
        })
    }

    /// `output.gauge_samples`: a whole number ≥ 1.
    fn gauge_samples(&self, n: &Num) -> Result<usize, SceneFileError> {
        let v = self.num("output.gauge_samples", n)?;
        if !(v >= 1.0 && v.fract() == 0.0 && v < 1e9) {
            return Err(self.err(format!(
                "output.gauge_samples must be a whole number >= 1, got {v}"
            )));
        }
        Ok(v as usize)
    }

    /// The colourings of `output.colour_by` (default the horizontal
    /// velocity).
    fn colours(&self) -> Result<Vec<ColourBy>, SceneFileError> {
        let names = self
            .file
            .output
            .colour_by
            .as_ref()
            .map_or(vec!["horizontal-velocity"], |c| c.items());
        let mut colours = Vec::new();
        for c in names {
            colours.push(match c {
                "phase" => ColourBy::Phase,
                "horizontal-velocity" => ColourBy::HorizontalVelocity,
                "speed" => ColourBy::Speed,
                c => {
                    return Err(self.err(format!(
                        "output.colour_by must be \"phase\", \"horizontal-velocity\" or \"speed\", got {c:?}"
                    )))
                }
            });
        }
        Ok(colours)
    }

    /// The snapshots of `output.snapshots` up to `t_end` (s), one per
    /// instant and colouring.
    fn snapshots(&self, r: &mut Runner, t_end: f64) -> Result<(), SceneFileError> {
        let colours = self.colours()?;
        let instants = match &self.file.output.snapshots {
            Some(ts) => ts
                .iter()
                .enumerate()
                .map(|(k, t)| self.num(&format!("output.snapshots[{k}]"), t))
                .collect::<Result<Vec<f64>, _>>()?,
            // A picture of the flow by default: the start, a quarter, half
            // and the end (`snapshots = []` for none).
            None => vec![0.0, 0.25 * t_end, 0.5 * t_end, t_end],
        };
        for t in instants {
            // Instants past the end are not reached.
            if t <= t_end {
                for &c in &colours {
                    r.snapshots.push((t, c));
                }
            }
        }
        Ok(())
    }

    /// The level probes at x (`output.level_probes`) and at horizontal
    /// points (`output.level_points`, m).
    fn level_probes(&self, r: &mut Runner) -> Result<(), SceneFileError> {
        let o = &self.file.output;
        if let Some(ps) = &o.level_probes {
            for (k, x) in ps.iter().enumerate() {
                r.level_probes
                    .push(self.num(&format!("output.level_probes[{k}]"), x)?);
            }
        }
        if let Some(ps) = &o.level_points {
            for (k, p) in ps.iter().enumerate() {
                r.level_points.push(
                    self.vector::<2>(&format!("output.level_points[{k}]"), p)?
                        .to_vec(),
                );
            }
        }
        Ok(())
    }

    /// The pressure probes of `output.pressure_probes` (points, m).
    fn pressure_probes<const D: usize>(&self, r: &mut Runner) -> Result<(), SceneFileError> {
        if let Some(ps) = &self.file.output.pressure_probes {
            for (k, p) in ps.iter().enumerate() {
                r.pressure_probes.push(
                    self.vector::<D>(&format!("output.pressure_probes[{k}]"), p)?
                        .to_vec(),
                );
            }
        }
        Ok(())
    }

    /// The 3-D pictures of `output.views`.
    fn views(&self, r: &mut Runner) -> Result<(), SceneFileError> {
        if let Some(vs) = &self.file.output.views {
            for (k, v) in vs.iter().enumerate() {
                r.views.push(self.view(&format!("output.views[{k}]"), v)?);
            }
        }
        Ok(())
    }

    /// The view `v` at `key`: a side view of a slab or a plan view.
    fn view(&self, key: &str, v: &ViewSpec) -> Result<View, SceneFileError> {
        let range = |field: &str, n: &Option<Vec<Num>>| -> Result<(f64, f64), SceneFileError> {
            let n = n
                .as_ref()
                .ok_or_else(|| self.err(format!("{key}.{field}: missing")))?;
            let [lo, hi] = self.vector::<2>(&format!("{key}.{field}"), n)?;
            Ok((lo, hi))
        };
        let x = range("x", &Some(v.x.clone()))?;
        match v.kind.as_str() {
            "side" => {
                let (y_lo, y_hi) = range("slab", &v.slab)?;
                Ok(View::side(x, range("z", &v.z)?, y_lo, y_hi))
            }
            "plan" => Ok(View::plan(x, range("y", &v.y)?)),
            o => Err(self.err(format!(
                "{key}.kind must be \"side\" or \"plan\", got {o:?}"
            ))),
        }
    }

    /// The pictures' title, velocity scale and animated GIF.
    fn pictures(&self, r: &mut Runner) -> Result<(), SceneFileError> {
        let f = &self.file;
        let o = &f.output;
        r.title = o.title.clone().unwrap_or_else(|| f.scene.name.clone());
        if let Some(n) = &o.velocity_scale {
            let u = self.num("output.velocity_scale", n)?;
            if u.is_nan() || u <= 0.0 || u.is_infinite() {
                return Err(self.err(format!(
                    "output.velocity_scale must be a finite speed > 0 m/s, got {u}"
                )));
            }
            r.velocity_scale = Some(u);
        }
        if let Some(n) = &o.gif_every {
            let every = self.num("output.gif_every", n)?;
            if every.is_nan() || every <= 0.0 {
                return Err(self.err(format!("output.gif_every must be > 0 s, got {every}")));
            }
            r.gif = Some(GifOptions::every(every));
        }
        Ok(())
    }

    /// A checkpoint every `output.checkpoint_every` (s), else only at
    /// `t_end`: one at the end, on failure and on Ctrl-C in any case.
    fn checkpoints(&self, r: &mut Runner, t_end: f64) -> Result<(), SceneFileError> {
        r.checkpoint_every = match &self.file.output.checkpoint_every {
            Some(n) => {
                let every = self.num("output.checkpoint_every", n)?;
                if every <= 0.0 {
                    return Err(self.err(format!(
                        "output.checkpoint_every must be > 0 s, got {every}"
                    )));
                }
                Some(every)
            }
            None => None,
        };
        r.checkpoint_every = r.checkpoint_every.or(Some(t_end));
        Ok(())
    }
}
