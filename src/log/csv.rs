//! The run's samples as a CSV file: one row per control cycle with the measured pose and wrench,
//! the command, the controller state and (last, marked `true_`) the simulator's ground truth —
//! empty when the robot has none. Everything is seen in the x–z plane of the 2D simulator.

use crate::error::{Error, Result};
use crate::explore::Record;
use crate::output::{AtomicFile, Staged};
use crate::robot::Plane;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The CSV header.
pub const HEADER: &str = "t,x,z,fx,fz,ty,fresh,x_cmd,z_cmd,fx_cmd,fz_cmd,alpha,beta,psi,mode,normal_force,in_contact,true_axis_x,true_axis_z,true_fx,true_fz,true_contacts";

/// Writes the records as CSV, atomically: the file appears when the run finishes.
pub struct CsvSink {
    out: Option<AtomicFile>,
    path: PathBuf,
}

impl CsvSink {
    /// Starts writing `path`.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be made.
    pub fn create(path: &Path) -> Result<Self> {
        let mut out = AtomicFile::create(path)?;
        writeln!(out, "{HEADER}").map_err(|e| Error::io(path, e))?;
        Ok(CsvSink { out: Some(out), path: path.to_path_buf() })
    }
}

impl CsvSink {
    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl CsvSink {
    /// Writes one record's row.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn record(&mut self, r: &Record) -> Result<()> {
        if let Some(what) = r.non_finite() {
            let what = format!("{what} at t = {:.3} s", r.sample.t());
            return Err(Error::NonFinite { path: self.path.clone(), what });
        }
        let Some(out) = self.out.as_mut() else { return Ok(()) };
        let plane = Plane::Xz;
        let s = &r.sample;
        let pos = plane.point(&s.pose.translation.vector.into());
        let w = plane.wrench(&s.wrench_world());
        let sp = plane.point(&r.command.setpoint.translation.vector.into());
        let f = plane.vector(&r.command.wrench.force);
        let st = &r.state;
        let truth = match &r.truth {
            Some(tr) => {
                let a = plane.point(&tr.tool_point);
                let c = plane.vector(&tr.contact_force);
                format!("{},{},{},{},{}", a.x, a.y, c.x, c.y, tr.contacts)
            }
            None => ",,,,".to_string(),
        };
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.t(),
            pos.x,
            pos.y,
            w.force.x,
            w.force.y,
            w.torque_y,
            u8::from(r.fresh),
            sp.x,
            sp.y,
            f.x,
            f.y,
            st.alpha,
            st.beta,
            st.psi,
            st.mode.as_str(),
            st.normal_force,
            u8::from(st.in_contact),
            truth
        )
        .map_err(|e| Error::io(&self.path, e))
    }

    /// Ends the file: written and synced, not yet renamed into place ([`Staged::commit`]).
    ///
    /// # Errors
    /// [`Error::Io`] when flushing fails.
    pub fn finish(&mut self) -> Result<Staged> {
        match self.out.take() {
            Some(out) => out.stage(),
            None => Err(Error::io(&self.path, std::io::Error::other("the CSV log was already finished"))),
        }
    }

    /// Drops the file unfinished.
    pub fn abort(&mut self) {
        self.out = None;
    }
}
