//! The pictures of a run as it goes: the VTK series, the PNG snapshots at
//! given instants (and their sequence pictures) and the frames of the
//! animated GIF. Touches the solver's particles only through the writers
//! of `crate::output` and `crate::io::image`.

use super::{Clock, GifOptions, Runner};
use crate::core::Solver;
use crate::eos::Eos;
use crate::io::image::{GifWriter, Picture};
use crate::kernels::Kernel;
use crate::output::{free_fall_scale, snapshot_picture, ColourBy, View, VtkOutput};
use crate::rheology::Rheology;
use std::path::PathBuf;

type IoError = Option<Box<dyn std::error::Error>>;

/// The animated GIF: its instants, colouring, frame delay and writer
/// (made at the first frame, whose size it takes).
struct Gif {
    clock: Clock,
    options: GifOptions,
    colour_by: ColourBy,
    delay: u16,
    path: PathBuf,
    writer: Option<GifWriter>,
}

/// The VTK series, the snapshots and the GIF of a run.
pub(super) struct Frames {
    vtk: Option<(VtkOutput, Clock)>,
    /// Snapshot instants (s), sorted, and the next one's index.
    snaps: Vec<(f64, ColourBy)>,
    snap_k: usize,
    views: Vec<View>,
    velocity_scale: Option<f64>,
    /// Every snapshot of each (view, quantity), for its sequence picture.
    sequences: Vec<(String, Vec<Picture>)>,
    gif: Option<Gif>,
}

impl Frames {
    /// The writers of `runner`'s pictures for a run of `solver` to
    /// `t_end`; a resumed run appends to its VTK series, and its next
    /// frame, snapshot and GIF frame are those the uninterrupted run would
    /// have written.
    pub(super) fn open<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        runner: &Runner,
        solver: &Solver<K, E, R, D>,
        t_end: f64,
    ) -> Result<Self, crate::io::IoError> {
        let t0 = solver.time();
        let vtk = if runner.frames > 0 {
            let dir = runner.out.join("vtk");
            let series = if runner.resume {
                // One series: the frames up to the checkpoint, then these.
                VtkOutput::resume(&dir, &runner.name, t0)?
            } else {
                VtkOutput::new(&dir, &runner.name)?
            };
            Some((series, Clock::new(t_end / runner.frames.max(1) as f64)))
        } else {
            None
        };
        let mut snaps: Vec<(f64, ColourBy)> = runner.snapshots.clone();
        snaps.sort_by(|a, b| a.0.total_cmp(&b.0));
        let views = if runner.views.is_empty() {
            vec![View::plane(runner.snapshot_box.0, runner.snapshot_box.1)]
        } else {
            runner.views.clone()
        };
        let velocity_scale = runner.velocity_scale.or_else(|| {
            let (lo, hi) = views[0].window.1;
            Some(free_fall_scale(solver.gravity().norm(), hi - lo))
        });
        let gif = runner.gif.map(|options| {
            // The GIF's interval (stretched to at most MAX_FRAMES frames).
            let every = options.every.max(t_end / GifOptions::MAX_FRAMES as f64);
            Gif {
                clock: Clock::new(every),
                options,
                colour_by: options
                    .colour_by
                    .unwrap_or(if solver.materials().len() > 1 {
                        ColourBy::Phase
                    } else {
                        ColourBy::HorizontalVelocity
                    }),
                delay: (100.0 * every).round().clamp(4.0, 500.0) as u16,
                path: runner.out.join(format!("{}.gif", runner.name)),
                writer: None,
            }
        });
        Ok(Self {
            vtk,
            snaps,
            snap_k: 0,
            views,
            velocity_scale,
            sequences: Vec::new(),
            gif,
        })
    }

    /// The instants a resumed run had passed, at `reached` (t₀ + ε).
    pub(super) fn past(&mut self, reached: f64) {
        if let Some((_, clock)) = self.vtk.as_mut() {
            clock.past(reached);
        }
        if let Some(g) = self.gif.as_mut() {
            g.clock.past(reached);
        }
        while self.snap_k < self.snaps.len() && reached >= self.snaps[self.snap_k].0 {
            self.snap_k += 1;
        }
    }

    /// The VTK frame, snapshots and GIF frame due at `reached` (t + ε);
    /// a failed write goes into `io_error`.
    pub(super) fn write<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        runner: &Runner,
        s: &Solver<K, E, R, D>,
        reached: f64,
        io_error: &mut IoError,
    ) {
        if let Some((v, clock)) = self.vtk.as_mut() {
            if clock.due(reached) {
                if let Err(e) = v.write(s) {
                    io_error.get_or_insert(Box::new(e));
                }
            }
        }
        while self.snap_k < self.snaps.len() && reached >= self.snaps[self.snap_k].0 {
            let (ts, by_what) = self.snaps[self.snap_k];
            self.snapshots(runner, s, ts, by_what, io_error);
            self.snap_k += 1;
        }
        self.gif_frame(runner, s, reached, io_error);
    }

    /// One PNG per view of the snapshot at `ts`, kept for the sequences.
    fn snapshots<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        runner: &Runner,
        s: &Solver<K, E, R, D>,
        ts: f64,
        by_what: ColourBy,
        io_error: &mut IoError,
    ) {
        let tag = by_what.tag();
        for view in &self.views {
            let file = if view.name.is_empty() {
                format!("snapshot_{tag}_t{ts:.3}.png")
            } else {
                format!("snapshot_{}_{tag}_t{ts:.3}.png", view.name)
            };
            let path = runner.out.join(file);
            let sequence = if view.name.is_empty() {
                format!("sequence_{tag}.png")
            } else {
                format!("sequence_{}_{tag}.png", view.name)
            };
            let sequences = &mut self.sequences;
            let written =
                snapshot_picture(s, by_what, view, &runner.title, 1200, self.velocity_scale)
                    .and_then(|p| {
                        p.save_png(&path)?;
                        match sequences.iter_mut().find(|(n, _)| *n == sequence) {
                            Some((_, list)) => list.push(p),
                            None => sequences.push((sequence, vec![p])),
                        }
                        Ok(())
                    });
            if let Err(e) = written {
                io_error.get_or_insert(Box::new(e));
            }
        }
    }

    /// The GIF frame due at `reached` (t + ε), if any.
    fn gif_frame<K: Kernel<D>, E: Eos, R: Rheology, const D: usize>(
        &mut self,
        runner: &Runner,
        s: &Solver<K, E, R, D>,
        reached: f64,
        io_error: &mut IoError,
    ) {
        let Some(g) = self.gif.as_mut() else { return };
        if !g.clock.due(reached) {
            return;
        }
        let frame = snapshot_picture(
            s,
            g.colour_by,
            &self.views[0],
            &runner.title,
            g.options.width_px,
            self.velocity_scale,
        )
        .and_then(|p| {
            if g.writer.is_none() {
                g.writer = Some(GifWriter::create(&g.path, p.width(), p.height(), g.delay)?);
            }
            g.writer.as_mut().map_or(Ok(()), |w| w.add(&p))
        });
        if let Err(e) = frame {
            io_error.get_or_insert(Box::new(e));
        }
    }

    /// Finishes the GIF however the run ended: what it holds plays.
    pub(super) fn finish_gif(&mut self) -> Result<(), Box<dyn std::error::Error>> {
        match self.gif.as_mut().and_then(|g| g.writer.take()) {
            Some(w) => w.finish().map(|_| ()).map_err(Into::into),
            None => Ok(()),
        }
    }

    /// A sequence picture per quantity and view: its snapshots stacked.
    pub(super) fn write_sequences(
        &self,
        runner: &Runner,
    ) -> Result<(), Box<dyn std::error::Error>> {
        for (name, pictures) in self.sequences.iter().filter(|(_, p)| p.len() > 1) {
            Picture::stack(pictures)?.save_png(&runner.out.join(name))?;
        }
        Ok(())
    }
}
