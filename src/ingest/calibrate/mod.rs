//! What a bag does not say, the data does: the sensor's bias, the wrench's sign convention and
//! the roller's lever arm, estimated from the paired samples of a log, and the corrections that
//! turn a raw wrench into the contact wrench the mappers want.
//!
//! Each paired wrench goes through, in order:
//! 1. the **sign**: a wrench logged as the tool's on the environment is turned round;
//! 2. the **payload** ([`Payload`]): the gravity and inertia of the mass below the sensor come
//!    off (when its mass is known);
//! 3. the **bias**: the mean of the no-contact stretch before the first press (`--tare auto`), of
//!    the first seconds (`--tare S`), or nothing;
//! 4. the **low-pass** (`--lowpass HZ`): first order, discretised for each sample's own step, so
//!    that its cut-off is the one asked for whatever the rate (and as it changes).
//!
//! While anything is still to be estimated the pairs are held (at most [`HOLD_MAX`]), then
//! released through the corrections once it is known:
//! - the **first press**: the wrench leaves its starting level by more than
//!   max([`PRESS_MIN_N`], 8× its starting spread) and stays off it for 10 ms; the stretch before
//!   its onset is the no-contact one;
//! - the **sign**: a surface pushes the tool away from it, so the first press pushes the tool up
//!   (the plane's up axis), or — when it is mostly sideways — against the approach;
//! - the **lever arm**: a free-rolling roller takes its contact force through its axis, so the
//!   torque about the sensor origin is τ = a × F with a the axis offset in the sensor frame; a
//!   constant c is fitted with it (τ = a × F + c), which takes up what bias is left. The least
//!   squares over the contact samples; a direction the data do not pin down keeps the prior's
//!   component: one the normal equations barely see (the force never turned enough to show it:
//!   an eigenvalue below [`OBSERVABLE`] of the largest), or whose standard error (the torque
//!   residual over the eigenvalue's square root) is above [`OBSERVABLE_SE_M`]. A second pass drops the samples whose residual is over 4× the median
//!   (transients at corners).
//!
//! A given offset or sign that the data contradict is refused ([`Conditioner::refusal`]); the
//! message gives the estimate and the flag that maps anyway.

mod lever;
mod press;

pub use lever::LeverFit;

use super::options::{Tare, WrenchSign};
use super::pairing::Paired;
use crate::math::{Isometry3, Vector3, Wrench6};
use crate::robot::Payload;
use lever::Lever;
use press::{Press, Scan};
use serde::Serialize;

/// The most pairs held while estimating (4.5 MB): past it the estimates are made with them.
pub const HOLD_MAX: usize = 32_768;
/// The smallest change of force that is a press \[N\].
pub const PRESS_MIN_N: f64 = 1.0;
/// The smallest force of a sample used for the lever arm \[N\].
pub const CONTACT_MIN_N: f64 = 2.0;
/// Contact samples wanted before the lever arm is estimated (when every direction is seen).
pub const LEVER_SAMPLES: u64 = 2000;
/// A direction of the lever arm is observable when N's eigenvalue along it is at least this
/// fraction of its largest (the force turned by about 4° or more) ...
pub const OBSERVABLE: f64 = 0.005;
/// ... and the data pin it down: its standard error, the torque residual over the square root
/// of that eigenvalue, is at most this \[m\].
pub const OBSERVABLE_SE_M: f64 = 0.5e-3;
/// The pairs are held (up to [`HOLD_MAX`]) until every direction's standard error is at most
/// this \[m\]: the residuals are not white (transients at corners, the roller's own friction),
/// and the true error of an estimate was found 10 to 50 times its standard error (a stool bag
/// with its sensor mounted upside down: 4 mm off at a 0.5 mm standard error, 0.1 mm at 0.05 mm).
pub const READY_SE_M: f64 = 0.05e-3;
/// A given offset farther than this from the estimate, in the observable directions, is a
/// contradiction (if its torque residual is also at least twice the estimate's) \[m\].
pub const OFFSET_TOLERANCE: f64 = 0.005;
/// The longest tare window a sample count allows (a minute at 1 kHz and more).
const MAX_TARE_SAMPLES: usize = 100_000;

/// What the corrections are given; `None` for what the data are to tell.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The sign convention (`None`: from the first press).
    pub sign: Option<WrenchSign>,
    /// Check a given sign against the first press.
    pub check_sign: bool,
    /// The bias.
    pub tare: Tare,
    /// The roller axis in the sensor frame (`None`: from the torques).
    pub offset: Option<Vector3>,
    /// Check a given offset against the torques.
    pub check_offset: bool,
    /// What an unobservable direction of the lever arm takes.
    pub prior_offset: Vector3,
    /// The mass below the sensor.
    pub payload: Option<Payload>,
    /// Gravity in the fixed frame.
    pub gravity: Vector3,
    /// The plane's up axis in the fixed frame.
    pub up: Vector3,
    /// Cut-off of the low-pass \[Hz\].
    pub lowpass: Option<f64>,
    /// The flag that maps despite a contradiction, for messages.
    pub override_flag: &'static str,
}

/// What the data said, for the summary and the map's `source`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Report {
    /// How the bias was found: `off`, `seconds`, `auto`.
    pub tare: String,
    /// The bias removed (after sign and payload), force \[N\] and torque \[N·m\], sensor frame.
    pub bias: Option<[f64; 6]>,
    /// The first press: its time from the log's first wrench \[s\].
    pub first_press_s: Option<f64>,
    /// The no-contact stretch before it \[s\].
    pub no_contact_s: Option<f64>,
    /// The sign the first press gives.
    pub sign_estimate: Option<&'static str>,
    /// How it was told: `up` or `approach`.
    pub sign_by: Option<&'static str>,
    /// The sign used.
    pub sign_used: &'static str,
    /// The lever arm from the torques (all the log's contact samples) \[m\].
    pub lever_arm: Option<[f64; 3]>,
    /// Its directions the data did not show (unit vectors in the sensor frame): those keep the
    /// prior's component.
    pub unobservable: Vec<[f64; 3]>,
    /// The constant torque of the fit τ = a × F + c (what bias is left) \[N·m\].
    pub constant_torque_nm: Option<[f64; 3]>,
    /// RMS torque residual at the estimate \[N·m\].
    pub residual_nm: Option<f64>,
    /// RMS torque residual at the offset used \[N·m\].
    pub residual_used_nm: Option<f64>,
    /// Contact samples in the estimate.
    pub contact_samples: u64,
    /// The roller axis offset used \[m\].
    pub offset_used: [f64; 3],
    /// Where it came from: `torques` (auto), `flag`, `log`.
    pub offset_from: &'static str,
    /// The payload removed.
    pub payload: Option<Payload>,
    /// What could not be told, in sentences.
    pub notes: Vec<String>,
}

/// A pair as read (the wrench raw, in the sensor frame).
#[derive(Clone, Copy, Debug)]
struct Held {
    stamp: i64,
    raw: Wrench6,
    pose: Isometry3,
    acc: Vector3,
}

/// The correcting stage of a log's sample stream.
#[derive(Debug)]
pub struct Conditioner {
    s: Settings,
    hold: Vec<Held>,
    holding: bool,
    t0: Option<i64>,
    press: Option<Press>,
    scan: Scan,
    /// Pairs in the tare window of `--tare S` (its end not yet seen).
    in_window: bool,
    sign: f64,
    bias: Wrench6,
    offset: Vector3,
    /// The held estimate, and the gate of the whole log's accumulation.
    estimate: Option<(LeverFit, f64)>,
    lever_all: Lever,
    lever_held: Lever,
    contact_from: usize,
    refusal: Option<String>,
    lowpass: Option<([crate::math::LowPass; 6], i64)>,
    /// What the data said.
    pub report: Report,
}

impl Conditioner {
    /// A conditioner with `s`; `offset_from` says where a given offset came from (`flag`, `log`).
    pub fn new(s: Settings, offset_from: &'static str) -> Self {
        let sign = if s.sign == Some(WrenchSign::ToolOnEnv) { -1.0 } else { 1.0 };
        let offset = s.offset.unwrap_or(s.prior_offset);
        let holding =
            s.tare != Tare::Off || s.sign.is_none() || s.check_sign || s.offset.is_none() || s.check_offset;
        let report = Report {
            tare: match s.tare {
                Tare::Off => "off",
                Tare::Seconds(_) => "seconds",
                Tare::Auto => "auto",
            }
            .into(),
            sign_used: if sign < 0.0 { "tool-on-env" } else { "env-on-tool" },
            offset_used: offset.into(),
            offset_from: if s.offset.is_some() { offset_from } else { "torques" },
            payload: s.payload,
            ..Default::default()
        };
        Conditioner {
            in_window: matches!(s.tare, Tare::Seconds(_)),
            s,
            hold: Vec::new(),
            holding,
            t0: None,
            press: None,
            scan: Scan::default(),
            sign,
            bias: Wrench6::default(),
            offset,
            estimate: None,
            lever_all: Lever::default(),
            lever_held: Lever::default(),
            contact_from: 0,
            refusal: None,
            lowpass: None,
            report,
        }
    }

    /// The roller axis offset the samples are mapped with: known once the first sample is out.
    pub fn offset(&self) -> Vector3 {
        self.offset
    }

    /// Why the log is refused: a given offset or sign the data contradict.
    pub fn refusal(&self) -> Option<&str> {
        self.refusal.as_deref()
    }

    /// Whether the tare window of `--tare S` still covers every pair seen.
    pub fn tare_covers_all(&self) -> bool {
        self.in_window && !self.hold.is_empty()
    }

    /// A paired wrench; the corrected ones go to `out` (stamp, pose, contact wrench in the sensor
    /// frame).
    pub fn push(
        &mut self,
        (w, pose, acc): Paired,
        out: &mut impl FnMut(i64, &Isometry3, &Wrench6, &Vector3),
    ) {
        if self.refusal.is_some() {
            return;
        }
        let raw = Wrench6::new(Vector3::from(w.force), Vector3::from(w.torque));
        let h = Held { stamp: w.stamp, raw, pose, acc };
        let t0 = *self.t0.get_or_insert(w.stamp);
        if !self.holding {
            self.emit(&h, out);
            return;
        }
        if let Tare::Seconds(s) = self.s.tare {
            if self.in_window
                && (w.stamp >= t0.saturating_add((s * 1e9) as i64) || self.hold.len() >= MAX_TARE_SAMPLES)
            {
                self.in_window = false;
            }
        }
        self.hold.push(h);
        self.step();
        if self.ready() || self.hold.len() >= HOLD_MAX {
            self.release(out);
        }
    }

    /// The end of the log: whatever is held is released with what is known.
    pub fn finish(&mut self, out: &mut impl FnMut(i64, &Isometry3, &Wrench6, &Vector3)) {
        if self.holding && self.refusal.is_none() {
            if self.in_window {
                // A log no longer than its tare window: nothing to map (the caller says so).
                return;
            }
            self.release(out);
        }
        self.finish_report();
    }

    /// The wrench after sign and payload (before the bias).
    fn signed(&self, h: &Held) -> Wrench6 {
        let w = Wrench6::new(h.raw.force * self.sign, h.raw.torque * self.sign);
        match &self.s.payload {
            Some(p) => p.remove(&w, &h.pose.rotation, &h.acc, &self.s.gravity),
            None => w,
        }
    }

    fn corrected(&self, h: &Held) -> Wrench6 {
        let w = self.signed(h);
        Wrench6::new(w.force - self.bias.force, w.torque - self.bias.torque)
    }

    fn needs_press(&self) -> bool {
        self.s.tare == Tare::Auto || self.s.sign.is_none() || self.s.check_sign
    }

    fn needs_lever(&self) -> bool {
        self.s.offset.is_none() || self.s.check_offset
    }

    /// Advances the estimates on the held pairs.
    fn step(&mut self) {
        if self.needs_press() && self.press.is_none() {
            self.press = self.find_press();
            if let Some(p) = self.press {
                self.decide_press(p);
                self.contact_from = p.at;
            } else {
                return;
            }
        }
        if self.needs_lever() && (self.press.is_some() || !self.needs_press()) {
            // The lever arm's running sums, for the release test.
            while self.contact_from < self.hold.len() {
                let w = self.corrected(&self.hold[self.contact_from]);
                if w.force.norm() >= self.contact_min() {
                    self.lever_held.add(&w);
                }
                self.contact_from += 1;
            }
        }
    }

    fn contact_min(&self) -> f64 {
        self.press.map(|p| p.threshold).unwrap_or(0.0).max(CONTACT_MIN_N)
    }

    fn ready(&self) -> bool {
        let press_done = !self.needs_press() || self.press.is_some();
        let lever_done =
            !self.needs_lever() || (self.lever_held.count() >= LEVER_SAMPLES && self.lever_held.observable());
        press_done && lever_done && !self.in_window
    }

    /// Looks for the first press in the held forces (see [`press`]), carrying on from where
    /// the last look stopped.
    fn find_press(&mut self) -> Option<Press> {
        let mut scan = self.scan;
        let found =
            scan.find(self.hold.len(), &|k| self.signed(&self.hold[k]).force, &|k| self.hold[k].stamp);
        self.scan = scan;
        found
    }

    /// The sign and the bias from the first press.
    fn decide_press(&mut self, p: Press) {
        let t0 = self.hold[0].stamp;
        self.report.first_press_s = Some((self.hold[p.at].stamp - t0) as f64 * 1e-9);
        self.report.no_contact_s = Some((self.hold[p.onset].stamp - t0) as f64 * 1e-9);
        // A no-contact stretch is steady (its spread the noise's) and lasts 50 ms or more; a log
        // that starts pressing has none.
        let base = press::base(
            &|k| self.hold[k].raw.force,
            &|k| self.hold[k].stamp,
            self.hold.len(),
            &p,
            self.scan.sustain(),
        );
        let b0 = if base.steady { base.mean } else { self.hold[0].raw.force };
        self.decide_sign(&p, b0);
        if self.s.tare == Tare::Auto {
            self.tare_from(&base);
        }
    }

    /// The sign the first press `p` gives (the wrench off its level `b0`, in the fixed frame):
    /// a surface pushes the tool up, or — a press mostly sideways — against the approach;
    /// decided, or checked against a given one.
    fn decide_sign(&mut self, p: &Press, b0: Vector3) {
        let end = (p.at + 20).min(self.hold.len());
        let after = &self.hold[p.at..end];
        let d_world =
            after.iter().map(|h| h.pose.rotation * (h.raw.force - b0)).sum::<Vector3>() / after.len() as f64;
        let up = d_world.dot(&self.s.up);
        let (raw_sign, by) = if up.abs() >= 0.5 * d_world.norm() {
            (up.signum(), Some("up"))
        } else {
            self.against_approach(p, &d_world).map_or((0.0, None), |s| (s, Some("approach")))
        };
        let estimate = match raw_sign {
            s if s > 0.0 => Some(WrenchSign::EnvOnTool),
            s if s < 0.0 => Some(WrenchSign::ToolOnEnv),
            _ => None,
        };
        self.report.sign_estimate = estimate.map(WrenchSign::as_str);
        self.report.sign_by = by;
        match (self.s.sign, estimate) {
            (None, Some(e)) => self.set_sign(e),
            (None, None) => self.report.notes.push(format!(
                "the first press (at {:.3} s) is neither up nor against the approach: the wrench sign is taken as {}",
                self.report.first_press_s.unwrap_or(0.0),
                WrenchSign::EnvOnTool.as_str()
            )),
            (Some(given), Some(e)) if given != e && self.s.check_sign => {
                let (dir, n) = if by == Some("up") { ("up", up.abs()) } else { ("against the approach", d_world.norm()) };
                self.refusal = Some(format!(
                    "--wrench-sign {} contradicts the data: the first press (at {:.3} s, {n:.1} N) pushes the tool {dir} when read as {}, as a surface pushes a tool: the data say the wrench is logged as {}; use --wrench-sign {} (or auto), or {} to map with yours",
                    given.as_str(),
                    self.report.first_press_s.unwrap_or(0.0),
                    e.as_str(),
                    e.as_str(),
                    e.as_str(),
                    self.s.override_flag
                ));
            }
            _ => {}
        }
    }

    /// The sign of the press `d_world` against the sensor's motion over the 50 ms before the
    /// onset of `p`, when it lies mostly along it.
    fn against_approach(&self, p: &Press, d_world: &Vector3) -> Option<f64> {
        let o = &self.hold[p.onset.min(self.hold.len() - 1)];
        let k = self.hold[..p.onset.max(1)].partition_point(|h| h.stamp < o.stamp - 50_000_000);
        let a = &self.hold[k.min(p.onset)];
        let dt = (o.stamp - a.stamp) as f64 * 1e-9;
        if dt <= 0.0 {
            return None;
        }
        let v = (o.pose.translation.vector - a.pose.translation.vector) / dt;
        let along = d_world.dot(&v.normalize());
        (v.norm() > 1e-3 && along.abs() >= 0.5 * d_world.norm()).then(|| -along.signum())
    }

    /// `--tare auto`: the bias from the no-contact stretch `base` (its spikes left out), or,
    /// when it cannot be tared from, a note that says what was seen.
    fn tare_from(&mut self, base: &press::Base) {
        if !base.steady {
            self.report.no_contact_s = None;
            let why_not = if base.lasts_ns < press::MIN_STILL_NS || base.end < press::MIN_STILL_SAMPLES {
                format!(
                    "the force is still for only {:.3} s ({} samples, at ({:.2}, {:.2}, {:.2}) N) where a tare needs {:.3} s and {} samples",
                    base.lasts_ns as f64 * 1e-9,
                    base.end,
                    base.mean.x,
                    base.mean.y,
                    base.mean.z,
                    press::MIN_STILL_NS as f64 * 1e-9,
                    press::MIN_STILL_SAMPLES
                )
            } else {
                format!(
                    "the {:.3} s before it (at ({:.2}, {:.2}, {:.2}) N) are not steady: their spread is {:.3} N where the noise allows {:.3} N",
                    base.lasts_ns as f64 * 1e-9,
                    base.mean.x,
                    base.mean.y,
                    base.mean.z,
                    base.spread,
                    base.allowed
                )
            };
            self.report.notes.push(format!(
                "no stretch to tare from before the first press (at {:.3} s): {why_not}, so no bias is removed; give --tare S for a stretch you know",
                self.report.first_press_s.unwrap_or(0.0),
            ));
            return;
        }
        self.report.no_contact_s = Some(base.lasts_ns as f64 * 1e-9);
        let n = base.end.clamp(1, MAX_TARE_SAMPLES);
        let kept = (0..n).filter(|k| base.skip.binary_search(k).is_err()).map(|k| &self.hold[k]);
        let (sum, count) = kept.map(|h| self.signed(h)).fold((Wrench6::default(), 0usize), |(a, c), w| {
            (Wrench6::new(a.force + w.force, a.torque + w.torque), c + 1)
        });
        let count = count.max(1) as f64;
        self.bias = Wrench6::new(sum.force / count, sum.torque / count);
    }

    fn set_sign(&mut self, s: WrenchSign) {
        self.sign = if s == WrenchSign::ToolOnEnv { -1.0 } else { 1.0 };
        self.report.sign_used = s.as_str();
    }

    /// Ends the hold: the estimates that remain are made with the held pairs, checked against
    /// what was given, and the pairs go out corrected.
    fn release(&mut self, out: &mut impl FnMut(i64, &Isometry3, &Wrench6, &Vector3)) {
        self.holding = false;
        if self.needs_press() && self.press.is_none() {
            self.report.notes.push(format!(
                "no press found in the first {} samples: {}",
                self.hold.len(),
                if self.s.tare == Tare::Auto { "no bias removed" } else { "the wrench sign is not checked" }
            ));
        }
        if let Tare::Seconds(s) = self.s.tare {
            let t0 = self.t0.unwrap_or(0);
            let until = t0.saturating_add((s * 1e9) as i64);
            let window: Vec<Wrench6> = self
                .hold
                .iter()
                .take_while(|h| h.stamp < until)
                .take(MAX_TARE_SAMPLES)
                .map(|h| self.signed(h))
                .collect();
            let n = window.len().max(1) as f64;
            let sum = window
                .iter()
                .fold(Wrench6::default(), |a, w| Wrench6::new(a.force + w.force, a.torque + w.torque));
            self.bias = Wrench6::new(sum.force / n, sum.torque / n);
        }
        if self.s.tare != Tare::Off {
            let b = &self.bias;
            self.report.bias = Some([b.force.x, b.force.y, b.force.z, b.torque.x, b.torque.y, b.torque.z]);
        }
        if self.needs_lever() {
            self.estimate_lever();
        }
        if self.refusal.is_some() {
            self.hold.clear();
            return;
        }
        let held = std::mem::take(&mut self.hold);
        for h in &held {
            self.emit(h, out);
        }
    }

    /// The robust lever arm of the held contact samples; the offset decided or checked.
    fn estimate_lever(&mut self) {
        let from = self.press.map(|p| p.at).unwrap_or(0);
        let min = self.contact_min();
        let contact: Vec<Wrench6> =
            self.hold[from..].iter().map(|h| self.corrected(h)).filter(|w| w.force.norm() >= min).collect();
        if contact.len() < 10 {
            self.report.notes.push(format!(
                "only {} contact samples in the first {} pairs: the lever arm is not estimated",
                contact.len(),
                self.hold.len()
            ));
            return;
        }
        let (fit, weak, rms, kept) = lever::robust_fit(&contact, &self.s.prior_offset);
        let a = fit.a;
        self.estimate = Some((fit, (5.0 * rms).max(1e-3)));
        match self.s.offset {
            None => {
                self.offset = a;
                self.report.offset_used = a.into();
                if !weak.is_empty() {
                    self.report.notes.push(format!(
                        "the force never turned enough to show the lever arm along {}: that component is the prior's ({:.4} m); give --roller-offset if it is not",
                        weak.iter().map(|e| format!("({})", metres(e, ", "))).collect::<Vec<_>>().join(" and "),
                        weak.iter().map(|e| e.dot(&self.s.prior_offset)).sum::<f64>()
                    ));
                }
            }
            Some(given) if self.s.check_offset => {
                // The difference in the directions the data show.
                let mut d = given - a;
                for e in &weak {
                    d -= e * e.dot(&d);
                }
                let at_given = kept.residual_at(&given).map(|r| r.1).unwrap_or(0.0);
                if d.norm() > OFFSET_TOLERANCE && at_given > 2.0 * rms + 1e-4 {
                    self.refusal = Some(format!(
                        "--roller-offset {} contradicts the data: the torques say the roller axis is at ({}) m in the sensor frame, {:.1} mm from yours (torque residual {:.4} N·m at the estimate, {:.4} N·m at yours, over {} contact samples); use --roller-offset auto or --roller-offset {}, or {} to map with yours",
                        fmt3(&given),
                        metres(&a, ", "),
                        d.norm() * 1e3,
                        rms,
                        at_given,
                        kept.count(),
                        metres(&a, ","),
                        self.s.override_flag
                    ));
                }
            }
            Some(_) => {}
        }
        self.report.unobservable = weak.iter().map(|e| [e.x, e.y, e.z]).collect();
    }

    /// A pair out: corrected, low-passed, and counted in the whole log's lever arm.
    fn emit(&mut self, h: &Held, out: &mut impl FnMut(i64, &Isometry3, &Wrench6, &Vector3)) {
        let mut w = self.corrected(h);
        let gate = match self.estimate {
            Some(e) => Some(e),
            None if !self.needs_lever() => {
                Some((LeverFit { a: self.offset, c: Vector3::zeros() }, f64::INFINITY))
            }
            None => None,
        };
        if let Some((fit, gate)) = gate {
            if w.force.norm() >= self.contact_min() && fit.residual(&w) <= gate {
                self.lever_all.add(&w);
            }
        }
        if let Some(hz) = self.s.lowpass {
            let lp = self.lowpass.get_or_insert_with(|| ([crate::math::LowPass::new(0.0, 0.0); 6], h.stamp));
            let dt = ((h.stamp - lp.1) as f64 * 1e-9).max(0.0);
            lp.1 = h.stamp;
            let mut c = [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z];
            for (x, f) in c.iter_mut().zip(lp.0.iter_mut()) {
                *x = f.update_step(*x, hz, dt);
            }
            w = Wrench6::new(Vector3::new(c[0], c[1], c[2]), Vector3::new(c[3], c[4], c[5]));
        }
        let offset = self.offset;
        out(h.stamp, &h.pose, &w, &offset);
    }

    fn finish_report(&mut self) {
        let l = &self.lever_all;
        if l.count() >= 10 {
            let (fit, weak) = l.solve(&self.s.prior_offset);
            self.report.lever_arm = Some(fit.a.into());
            self.report.constant_torque_nm = Some(fit.c.into());
            self.report.residual_nm = l.residual(&fit);
            self.report.residual_used_nm = l.residual_at(&self.offset).map(|r| r.1);
            self.report.contact_samples = l.count();
            if self.report.unobservable.is_empty() {
                self.report.unobservable = weak.iter().map(|e| [e.x, e.y, e.z]).collect();
            }
        }
    }
}

fn fmt3(v: &Vector3) -> String {
    format!("{},{},{}", v.x, v.y, v.z)
}

/// A vector's components in metres to 0.1 mm, joined by `sep` (no `-0.0000`).
pub fn metres(v: &Vector3, sep: &str) -> String {
    v.iter().map(|x| format!("{:.4}", (x * 1e4).round() / 1e4 + 0.0)).collect::<Vec<_>>().join(sep)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ingest::message::WrenchMsg;
    use crate::math::UnitQuaternion;

    fn settings() -> Settings {
        Settings {
            sign: None,
            check_sign: true,
            tare: Tare::Auto,
            offset: None,
            check_offset: true,
            prior_offset: Vector3::new(0.0, 0.0, -0.1),
            payload: None,
            gravity: crate::robot::payload::gravity(),
            up: Vector3::z(),
            lowpass: None,
            override_flag: "--trust-flags",
        }
    }

    /// A roller (axis `a` in the sensor frame) that comes down for 0.4 s, then presses 10 N with a
    /// normal turning from +z to +x and back, at 1 kHz; the sensor reads `sign` × (contact +
    /// bias).
    fn run(a: Vector3, bias: Wrench6, sign: f64, rot: UnitQuaternion) -> Vec<Paired> {
        let mut v = Vec::new();
        for k in 0..6000i64 {
            let t = k * 1_000_000;
            let s = t as f64 * 1e-9;
            let world_f = if s < 0.4 {
                Vector3::zeros()
            } else {
                let phi = (s - 0.4) * 1.5; // the normal turns 0 → 90° → back
                let phi = phi.sin() * std::f64::consts::FRAC_PI_2;
                Vector3::new(phi.sin(), 0.0, phi.cos()) * 10.0
            };
            let f = rot.inverse_transform_vector(&world_f);
            let w = Wrench6::new(f + bias.force, a.cross(&f) + bias.torque);
            let pos = Vector3::new(0.01 * s, 0.0, 0.2 - 0.05 * s.min(0.4));
            v.push((
                WrenchMsg {
                    stamp: t,
                    force: (w.force * sign).into(),
                    torque: (w.torque * sign).into(),
                    in_sensor_frame: true,
                },
                Isometry3::from_parts(pos.into(), rot),
                Vector3::zeros(),
            ));
        }
        v
    }

    fn condition(s: Settings, pairs: &[Paired]) -> (Conditioner, Vec<Wrench6>) {
        let mut c = Conditioner::new(s, "flag");
        let mut out = Vec::new();
        for p in pairs {
            c.push(*p, &mut |_, _, w, _| out.push(*w));
        }
        c.finish(&mut |_, _, w, _| out.push(*w));
        (c, out)
    }

    /// `--lowpass 5` attenuates a 20 Hz force by a first order's 1/√(1 + (20/5)²) = 0.243, and
    /// a 1 Hz one by 0.981, whether the wrench comes at 1 kHz, at 250 Hz, or changes rate midway
    /// (the filter is designed for each sample's own step).
    #[test]
    fn the_lowpass_is_designed_for_the_actual_rate() {
        let settings = Settings {
            tare: Tare::Off,
            offset: Some(Vector3::zeros()),
            check_offset: false,
            sign: Some(WrenchSign::EnvOnTool),
            check_sign: false,
            lowpass: Some(5.0),
            ..settings()
        };
        let gain = |hz: f64, step_ns: &dyn Fn(i64) -> i64| {
            let mut pairs = Vec::new();
            let mut t = 0i64;
            while t < 4_000_000_000 {
                let x = (2.0 * std::f64::consts::PI * hz * t as f64 * 1e-9).sin();
                let w = WrenchMsg { stamp: t, force: [x, 0.0, 0.0], torque: [0.0; 3], in_sensor_frame: true };
                pairs.push((w, Isometry3::identity(), Vector3::zeros()));
                t += step_ns(t);
            }
            let (_, out) = condition(settings.clone(), &pairs);
            // The amplitude over the last two seconds (the start transient gone).
            let n = out.len();
            out[n / 2..].iter().map(|w| w.force.x.abs()).fold(0.0, f64::max)
        };
        let first_order = |hz: f64| 1.0 / (1.0 + (hz / 5.0f64).powi(2)).sqrt();
        for (what, step) in [
            ("1 kHz", &(|_| 1_000_000i64) as &dyn Fn(i64) -> i64),
            ("250 Hz", &|_| 4_000_000),
            ("1 kHz then 250 Hz", &|t| if t < 2_500_000_000 { 1_000_000 } else { 4_000_000 }),
        ] {
            for hz in [1.0, 20.0] {
                let g = gain(hz, step);
                assert!((g - first_order(hz)).abs() < 0.03 * first_order(hz), "{what}, {hz} Hz: gain {g}");
            }
        }
    }

    #[test]
    fn bias_sign_and_lever_arm_come_from_the_data() {
        let a = Vector3::new(0.012, 0.0, -0.147);
        let bias = Wrench6::new(Vector3::new(3.0, -1.0, 7.5), Vector3::new(0.05, 0.2, -0.1));
        let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        for sign in [1.0, -1.0] {
            let (c, out) = condition(settings(), &run(a, bias, sign, rot));
            assert!(c.refusal().is_none(), "{:?}", c.refusal());
            assert_eq!(out.len(), 6000);
            let r = &c.report;
            assert_eq!(r.sign_used, if sign > 0.0 { "env-on-tool" } else { "tool-on-env" });
            assert!((r.first_press_s.unwrap() - 0.4).abs() < 0.01, "{r:?}");
            assert!((c.offset() - a).norm() < 1e-9, "{} vs {a}", c.offset());
            assert!((Vector3::from(r.lever_arm.unwrap()) - a).norm() < 1e-9);
            // Free air reads nothing after the tare; the press reads its 10 N.
            assert!(out[100].force.norm() < 1e-9);
            assert!((out[3000].force.norm() - 10.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_wrong_offset_or_sign_is_refused_with_the_estimate() {
        let a = Vector3::new(0.0, 0.0, -0.1);
        let pairs = run(a, Wrench6::default(), 1.0, UnitQuaternion::identity());
        let s = Settings { offset: Some(Vector3::new(0.0, 0.0, -0.2)), ..settings() };
        let (c, out) = condition(s, &pairs);
        let e = c.refusal().expect("refused");
        assert!(
            e.contains("(0.0000, 0.0000, -0.1000) m")
                && e.contains("--roller-offset 0.0000,0.0000,-0.1000,")
                && e.contains("--trust-flags"),
            "{e}"
        );
        assert!(out.is_empty());
        // Within the tolerance: used as given.
        let s = Settings { offset: Some(Vector3::new(0.0, 0.0, -0.102)), ..settings() };
        let (c, _) = condition(s, &pairs);
        assert!(c.refusal().is_none());
        assert_eq!(c.offset(), Vector3::new(0.0, 0.0, -0.102));
        let s = Settings { sign: Some(WrenchSign::ToolOnEnv), ..settings() };
        let (c, _) = condition(s, &pairs);
        let e = c.refusal().expect("refused");
        assert!(e.contains("--wrench-sign env-on-tool"), "{e}");
    }

    #[test]
    fn a_direction_the_force_never_shows_keeps_the_prior() {
        // The force always along z (its size varying): the lever arm along z cannot be seen.
        let a = Vector3::new(0.01, 0.0, -0.13);
        let mut pairs = Vec::new();
        for k in 0..3000i64 {
            let s = k as f64 * 1e-3;
            let f =
                if s < 0.3 { Vector3::zeros() } else { Vector3::new(0.0, 0.0, 10.0 + 5.0 * (s * 9.0).sin()) };
            pairs.push((
                WrenchMsg {
                    stamp: k * 1_000_000,
                    force: f.into(),
                    torque: a.cross(&f).into(),
                    in_sensor_frame: true,
                },
                Isometry3::translation(0.0, 0.0, 0.2 - 0.05 * s),
                Vector3::zeros(),
            ));
        }
        let (c, _) = condition(settings(), &pairs);
        assert!((c.offset().x - 0.01).abs() < 1e-9, "x is seen: {}", c.offset());
        assert!((c.offset().z + 0.1).abs() < 1e-9, "z is the prior's: {}", c.offset());
        assert!(c.report.notes.iter().any(|n| n.contains("never turned")), "{:?}", c.report.notes);
    }
}
