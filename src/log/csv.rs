//! The run's samples as a CSV file: one row per control cycle with the measured pose and wrench,
//! the command, the controller state and (last, marked `true_`) the simulator's ground truth —
//! empty when the robot has none. Everything is seen in the x–z plane of the 2D simulator.

use crate::error::{Error, Result};
use crate::output::{AtomicFile, Staged};
use crate::record::Record;
use crate::robot::Plane;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The CSV header.
pub const HEADER: &str = "t,x,z,fx,fz,ty,fresh,x_cmd,z_cmd,fx_cmd,fz_cmd,alpha,beta,psi,mode,normal_force,in_contact,true_axis_x,true_axis_z,true_fx,true_fz,true_contacts";

/// Writes the records as CSV, atomically: the file appears when the run finishes.
pub struct CsvSink {
    out: Option<AtomicFile>,
    path: PathBuf,
    row: String,
}

impl CsvSink {
    /// Starts writing `path`.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be made.
    pub fn create(path: &Path) -> Result<Self> {
        let mut out = AtomicFile::create(path)?;
        writeln!(out, "{HEADER}").map_err(|e| Error::io(path, e))?;
        Ok(CsvSink { out: Some(out), path: path.to_path_buf(), row: String::with_capacity(512) })
    }
}

/// Appends `x` as `format!("{x}")` writes it (the shortest digits that read back as `x`, never
/// an exponent), from `zmij`'s shortest digits: the same text four times faster, and the CSV
/// log's numbers were an eighth of a logged run. At an exact tie between two shortest texts (an
/// f64 halfway between them: …986.25 for 17 digits) zmij takes the even last digit and Display
/// the upper: both read back as `x`.
fn push_f64(out: &mut String, x: f64) {
    let mut buf = zmij::Buffer::new();
    let s = buf.format(x);
    let Some(e) = s.find('e') else {
        // Plain already; Display leaves out a trailing ".0" (and "inf", "NaN" are the same).
        out.push_str(s.strip_suffix(".0").unwrap_or(s));
        return;
    };
    let (mantissa, exp) = (&s[..e], &s[e + 1..]);
    let exp: i32 = exp.parse().expect("zmij writes a decimal exponent");
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => ("-", m),
        None => ("", mantissa),
    };
    // The digits d1 d2 … dn with the point after d1, times 10^exp.
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits: String = [int, frac].concat();
    let point = int.len() as i32 + exp; // digits before the decimal point
    out.push_str(sign);
    if point <= 0 {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-point) as usize));
        out.push_str(&digits);
    } else if point as usize >= digits.len() {
        out.push_str(&digits);
        out.extend(std::iter::repeat_n('0', point as usize - digits.len()));
    } else {
        out.push_str(&digits[..point as usize]);
        out.push('.');
        out.push_str(&digits[point as usize..]);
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
        let row = &mut self.row;
        row.clear();
        let fields = [s.t(), pos.x, pos.y, w.force.x, w.force.y, w.torque_y];
        for x in fields {
            push_f64(row, x);
            row.push(',');
        }
        row.push_str(if r.fresh { "1," } else { "0," });
        for x in [sp.x, sp.y, f.x, f.y, st.alpha, st.beta, st.psi] {
            push_f64(row, x);
            row.push(',');
        }
        row.push_str(st.mode.as_str());
        row.push(',');
        push_f64(row, st.normal_force);
        row.push_str(if st.in_contact { ",1," } else { ",0," });
        match &r.truth {
            Some(tr) => {
                let a = plane.point(&tr.tool_point);
                let c = plane.vector(&tr.contact_force);
                for x in [a.x, a.y, c.x, c.y] {
                    push_f64(row, x);
                    row.push(',');
                }
                row.push_str(itoa::Buffer::new().format(tr.contacts));
            }
            None => row.push_str(",,,,"),
        }
        row.push('\n');
        out.write_all(row.as_bytes()).map_err(|e| Error::io(&self.path, e))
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

#[cfg(test)]
mod tests {
    use super::push_f64;
    use proptest::prelude::*;

    fn text(x: f64) -> String {
        let mut s = String::new();
        push_f64(&mut s, x);
        s
    }

    #[test]
    fn numbers_are_written_as_display_writes_them() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-7,
            1.5e-5,
            2.5e-4,
            123456789.0,
            1e15,
            1e16,
            1e17,
            1e21,
            1e22,
            1e300,
            3e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            12.5,
            0.0012345,
            -7.25e-9,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            assert_eq!(text(x), format!("{x}"), "{x:e}");
        }
    }

    /// Whether `ours` is `display`, or (an exact decimal tie: the f64 lies halfway between two
    /// shortest texts, and zmij rounds half to even where Display rounds up) differs from it in
    /// its last digit by one, as long, both reading back as `x`.
    fn same_or_tie(ours: &str, display: &str, x: f64) -> bool {
        if ours == display {
            return true;
        }
        let back = |t: &str| t.parse::<f64>().is_ok_and(|v| v.to_bits() == x.to_bits());
        let (a, b) = (ours.as_bytes(), display.as_bytes());
        let n = a.len();
        n == b.len()
            && a[..n - 1] == b[..n - 1]
            && a[n - 1].abs_diff(b[n - 1]) == 1
            && back(ours)
            && back(display)
    }

    /// Found by the property below: 1285155908541986.25 is exactly halfway between the
    /// 17-digit texts …986.2 and …986.3; Display writes …986.3, zmij …986.2. Both read back.
    #[test]
    fn an_exact_tie_is_written_to_the_even_digit() {
        let x = f64::from_bits(14056371461030115465);
        assert_eq!(x * 4.0, -5_140_623_634_167_945.0, "…986.25, exactly");
        assert_eq!(text(x), "-1285155908541986.2");
        assert!(same_or_tie(&text(x), &format!("{x}"), x));
    }

    proptest! {
        /// Any f64 at all (every exponent, subnormals, both signs): Display's text, or at an
        /// exact tie the other of the two nearest shortest texts.
        #[test]
        fn any_f64_is_written_as_display_writes_it(bits in any::<u64>()) {
            let x = f64::from_bits(bits);
            prop_assert!(same_or_tie(&text(x), &format!("{}", x), x), "{} against {}", text(x), x);
        }

        /// The magnitudes a run logs.
        #[test]
        fn logged_magnitudes_are_written_as_display_writes_them(m in -1e3f64..1e3, e in -12i32..6) {
            let x = m * 10f64.powi(e);
            prop_assert_eq!(text(x), format!("{}", x));
        }
    }
}
