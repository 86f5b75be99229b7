//! `[reference]`: what a run is compared with. Before the run, its kind is
//! checked and the curves the gauge plots draw are set up (the Stoker bore
//! tracker, Martin & Moyce's front); after it, the line of its errors.
//! The `phase-isolation` reference is `isolation`. Uses `case`.

use super::case::Case;
use super::SceneFileError;
use crate::reference::BoreTracker;
use crate::runner::{History, Runner};
use std::path::Path;

impl Case<'_> {
    /// Refuses an unknown `reference.kind` before the run, not after it.
    pub(super) fn check_reference_kind(&self) -> Result<(), SceneFileError> {
        match self.file.reference.as_ref().map(|r| r.kind.as_str()) {
            None
            | Some("martin-moyce" | "stoker-bore" | "spheric-test2" | "phase-isolation") => Ok(()),
            Some(o) => Err(self.err(format!(
                "reference.kind must be \"martin-moyce\", \"stoker-bore\", \"spheric-test2\" or \"phase-isolation\", got {o:?}"
            ))),
        }
    }

    /// The Stoker bore tracker of a `stoker-bore` reference.
    fn bore_tracker(&self, dx: f64) -> Result<Option<BoreTracker>, SceneFileError> {
        let Some(r) = self
            .file
            .reference
            .as_ref()
            .filter(|r| r.kind == "stoker-bore")
        else {
            return Ok(None);
        };
        let mut instants = Vec::new();
        for (k, t) in r.instants.iter().flatten().enumerate() {
            instants.push(self.num(&format!("reference.instants[{k}]"), t)?);
        }
        BoreTracker::new(
            self.required("reference.upstream_depth", &r.upstream_depth)?,
            self.required("reference.downstream_depth", &r.downstream_depth)?,
            self.required("reference.gate", &r.gate)?,
            self.required("reference.end", &r.end)?,
            dx,
            &instants,
        )
        .map(Some)
        .map_err(|e| self.err(format!("[reference]: {e}")))
    }

    /// Sets up the reference of a run to `t_end` (s) with spacing `dx`
    /// (m): the reference curve of the runner's gauge plots, and the bore
    /// tracker of a `stoker-bore` reference (returned), its readings
    /// written to `bore_front.csv` (continued after the time `resumed`
    /// of a resumed run).
    pub(super) fn gauge_references(
        &self,
        runner: &mut Runner,
        dx: f64,
        resumed: Option<f64>,
        t_end: f64,
    ) -> Result<Option<BoreTracker>, Box<dyn std::error::Error>> {
        let mut tracker = self.bore_tracker(dx)?;
        if let Some(t) = tracker.as_mut() {
            // The readings go to a CSV that a resumed run reads back.
            t.write_to(&runner.out.join("bore_front.csv"), resumed)?;
            runner.references = vec![("bore front, Stoker".into(), t.reference_front(t_end))];
        }
        if let Some(r) = self
            .file
            .reference
            .as_ref()
            .filter(|r| r.kind == "martin-moyce")
        {
            let a = self.required("reference.column_width", &r.column_width)?;
            runner.references = vec![(
                "front, Martin & Moyce (1952)".into(),
                crate::reference::martin_moyce_front(a)?,
            )];
        }
        Ok(tracker)
    }

    /// The reference's line after the run (`history` to `t_end`, s,
    /// written into `out`): the bore front's errors of the `tracker`
    /// (refused when its CSV could not be written), the SPHERIC Test 2
    /// report or the front against Martin & Moyce.
    pub(super) fn reference_line(
        &self,
        tracker: Option<BoreTracker>,
        history: &History,
        t_end: f64,
        out: &Path,
    ) -> Result<Option<String>, Box<dyn std::error::Error>> {
        if let Some(e) = tracker.as_ref().and_then(|t| t.write_error()) {
            return Err(format!("bore front CSV: {e}").into());
        }
        Ok(match tracker {
            Some(t) => t.summary().or(Some(
                "bore front error vs Stoker: n/a (no instant reached)".into(),
            )),
            None if self
                .file
                .reference
                .as_ref()
                .is_some_and(|r| r.kind == "spheric-test2") =>
            {
                Some(crate::report::spheric_test2_report(history, t_end, out)?)
            }
            None => self.front_reference(history)?,
        })
    }

    /// The front's error against Martin & Moyce of a `martin-moyce`
    /// reference (none for the others).
    fn front_reference(&self, history: &History) -> Result<Option<String>, SceneFileError> {
        let Some(r) = &self.file.reference else {
            return Ok(None);
        };
        match r.kind.as_str() {
            "martin-moyce" => {
                let a = self.required("reference.column_width", &r.column_width)?;
                Ok(Some(crate::reference::martin_moyce_summary(
                    &history.front(0),
                    a,
                )))
            }
            "stoker-bore" | "spheric-test2" | "phase-isolation" => Ok(None),
            o => Err(self.err(format!(
                "reference.kind must be \"martin-moyce\", \"stoker-bore\", \"spheric-test2\" or \"phase-isolation\", got {o:?}"
            ))),
        }
    }
}
