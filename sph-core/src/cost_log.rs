//! The cost of a run along its simulated time: wall time per particle and
//! step, and the parallel balance of the banded passes, per window of the
//! run, so that the expensive phase of a run (a splash, a bore climbing a
//! wall) shows in its summary and not only in its mean.
//!
//! The solver records every step into chunks of [`STEPS_PER_CHUNK`] steps
//! (about 5 bytes a step); a window takes the chunks whose last step ends
//! inside it, so its edges are exact to a chunk.

/// Steps merged into one record.
pub const STEPS_PER_CHUNK: u32 = 8;

/// A chunk of consecutive steps.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Chunk {
    /// Simulated time at the end of its last step (s).
    t_end: f64,
    /// Steps in it.
    steps: u32,
    /// Wall seconds of its steps.
    wall: f64,
    /// Thread seconds inside bands of the banded passes.
    busy: f64,
    /// Pool threads times the banded passes' wall seconds.
    capacity: f64,
}

/// The steps of a run so far, chunked.
#[derive(Debug, Clone, Default)]
pub(crate) struct CostLog {
    chunks: Vec<Chunk>,
    open: Chunk,
}

impl CostLog {
    /// Records one step that ended at simulated time `t_end` (s) after
    /// `wall` seconds, of which the banded passes kept their threads busy
    /// `busy` thread-seconds out of `capacity`.
    pub(crate) fn record(&mut self, t_end: f64, wall: f64, busy: f64, capacity: f64) {
        let c = &mut self.open;
        c.t_end = t_end;
        c.steps += 1;
        c.wall += wall;
        c.busy += busy;
        c.capacity += capacity;
        if c.steps == STEPS_PER_CHUNK {
            self.chunks.push(std::mem::take(&mut self.open));
        }
    }

    /// The run from `t_start` to `t_end` (s) cut into `windows` windows of
    /// equal simulated time, for `particles` particles.
    pub(crate) fn windows(
        &self,
        t_start: f64,
        t_end: f64,
        windows: usize,
        particles: usize,
    ) -> Vec<CostWindow> {
        let n = windows.max(1);
        let span = (t_end - t_start).max(f64::MIN_POSITIVE);
        let mut out: Vec<CostWindow> = (0..n)
            .map(|w| CostWindow {
                t_start: t_start + span * w as f64 / n as f64,
                t_end: t_start + span * (w + 1) as f64 / n as f64,
                steps: 0,
                wall: 0.0,
                particles,
                band_busy: 0.0,
                band_capacity: 0.0,
            })
            .collect();
        let open = (self.open.steps > 0).then_some(&self.open);
        for c in self.chunks.iter().chain(open) {
            if c.t_end < t_start || c.t_end > t_end * (1.0 + 1e-12) + 1e-300 {
                continue;
            }
            let w = (((c.t_end - t_start) / span * n as f64) as usize).min(n - 1);
            let o = &mut out[w];
            o.steps += c.steps as u64;
            o.wall += c.wall;
            o.band_busy += c.busy;
            o.band_capacity += c.capacity;
        }
        out
    }
}

/// The cost of one window of a run's simulated time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostWindow {
    /// Simulated time at the window's start (s).
    pub t_start: f64,
    /// Simulated time at its end (s).
    pub t_end: f64,
    /// Steps that ended in it.
    pub steps: u64,
    /// Wall seconds of those steps.
    pub wall: f64,
    /// Particles (fluid and boundary).
    pub particles: usize,
    /// Thread seconds spent inside the bands of the banded passes (the pair
    /// sweep, the strain-rate pass).
    pub band_busy: f64,
    /// The pool's threads times those passes' wall seconds.
    pub band_capacity: f64,
}

impl CostWindow {
    /// Wall nanoseconds per particle per step (NaN without steps).
    pub fn ns_per_particle_step(&self) -> f64 {
        if self.steps == 0 || self.particles == 0 {
            return f64::NAN;
        }
        self.wall * 1e9 / (self.steps as f64 * self.particles as f64)
    }

    /// Share of the banded passes' thread time spent in bands: 1 when no
    /// thread waited for another (NaN without steps).
    pub fn band_balance(&self) -> f64 {
        self.band_busy / self.band_capacity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_split_the_steps_by_their_end_time() {
        let mut log = CostLog::default();
        // 100 steps of 0.01 s simulated, the second half twice as costly.
        for i in 1..=100 {
            let wall = if i <= 50 { 1e-3 } else { 2e-3 };
            log.record(0.01 * i as f64, wall, 0.5 * wall, wall);
        }
        let w = log.windows(0.0, 1.0, 2, 1000);
        assert_eq!(w.iter().map(|w| w.steps).sum::<u64>(), 100);
        // Chunks of 8 steps: the first window holds 48 steps, the second 52.
        assert_eq!((w[0].steps, w[1].steps), (48, 52));
        assert!((w[0].ns_per_particle_step() - 1000.0).abs() < 1e-9);
        assert!(w[1].ns_per_particle_step() > 1.9 * w[0].ns_per_particle_step());
        assert!((w[0].band_balance() - 0.5).abs() < 1e-12);
    }
}
