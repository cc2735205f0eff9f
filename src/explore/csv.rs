//! The run's samples as a CSV file: one row per control cycle with the measured pose and wrench,
//! the command, the controller state and (last, marked `true_`) the simulator's ground truth.

use super::{Outcome, Record, Sink};
use crate::error::{Error, Result};
use crate::output::AtomicFile;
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

impl Sink for CsvSink {
    fn record(&mut self, r: &Record) -> Result<()> {
        let Some(out) = self.out.as_mut() else { return Ok(()) };
        let s = &r.sample;
        let c = &r.command;
        let st = &r.state;
        let tr = r.truth;
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.t(),
            s.position.x,
            s.position.y,
            s.wrench.force.x,
            s.wrench.force.y,
            s.wrench.torque_y,
            u8::from(r.fresh),
            c.setpoint.x,
            c.setpoint.y,
            c.force.x,
            c.force.y,
            st.alpha,
            st.beta,
            st.psi,
            st.mode.as_str(),
            st.normal_force,
            u8::from(st.in_contact),
            tr.axis.x,
            tr.axis.y,
            tr.contact_force.x,
            tr.contact_force.y,
            tr.contacts
        )
        .map_err(|e| Error::io(&self.path, e))
    }

    fn finish(&mut self, _outcome: &Outcome) -> Result<()> {
        match self.out.take() {
            Some(out) => out.commit().map(|_| ()),
            None => Ok(()),
        }
    }
}
