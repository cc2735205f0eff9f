//! Method 3 — haptimap's own controller, not the paper's: follow the tangent of the normal the
//! measured force gives, turn ahead by how fast that normal turns, and adapt the speed to what the
//! force says about the surface.
//!
//! Each cycle, with F the filtered measured force (the environment's on the tool) and Δt the
//! control period:
//! - the normal n = F/|F|, at angle φ, while the contact is firm (|F| ≥ `lost_fraction`·F_des):
//!   the direction Method 2's frame rotation converges to (eq. 9 stops turning when the force
//!   along C_x is zero), read off directly instead of integrated toward;
//! - its turn rate ω = low-pass(Δφ/Δt) (`turn_filter_hz`);
//! - while the contact is weak, the roller is wrapping a convex edge: φ ← φ − v·Δt/r, ω = −v/r
//!   (a roller of radius r rolling round an edge at speed v), until the force is firm again;
//! - the direction of motion m at angle φ − π/2 + ω·T (`lead_time` T): the tangent
//!   t = (n_z, −n_x) turned ahead by what the normal will have turned by the time the command
//!   acts (the force filter's delay and a cycle): the curvature feed-forward;
//! - the set-point advances by v·Δt along m, its lead over the measured position capped at
//!   `max_lag` as in Methods 1 and 2; stiffness and damping along m only. The speed law below
//!   replaces the constant profile's raised-cosine start; eq. (2)'s sinusoid is scaled to v;
//! - the force PID of eq. (3) on |F| acts along d = (m_z, −m_x), into the surface.
//!
//! The speed v lies between a floor v_f (`floor_speed`) and a cruise speed
//! v_c = min(V, v_i): V the profile's speed (`--speed`), v_i (`impact_speed`) the fastest a surface
//! the tool cannot see coming may be met at (below). The normal turning fast (a corner, a tight
//! curve) bounds it: v ≤ a_n / |ω| (`lateral_accel` a_n), since moving at v along a path whose
//! normal turns at ω is an acceleration v·ω across it that the contact force must supply. Any of
//! these signals a discontinuity and drops v to v_f at once:
//! - the force out of its band, |‖F‖ − F_des| > `band`·F_des (an impact, a drop-off);
//! - the contact weakening, |F| < `weak_fraction`·F_des (the roller leaving a convex edge);
//! - a tangential force spike on the raw wrench, |F_raw·m_prev| > `tangential_fraction`·F_des
//!   (a wall ahead, before the filtered normal has turned); the set-point's lead is then dropped
//!   (x_cmd ← s) so that the impedance spring stops pushing the tool into the wall.
//!
//! After `hold` seconds without a signal the speed climbs back toward v_c at `accel`: on a face.
//!
//! Why a cruise cap at all: a wall straight ahead cannot be felt before the roller touches it.
//! The tool then hits it with the momentum M·v of the robot's apparent mass, and the contact,
//! a spring-damper (k, c), answers with c·v at the first instant and a peak of about
//! g(ζ)·v·√(k·M), ζ = c / (2√(k·M)) ([`impact_peak`]; g = 0.81 at ζ = 0.3): on wood (k = 1e5 N/m,
//! c = 300 N·s/m) with M = 2.5 kg, 41 N at 0.1 m/s, 49 N at 0.12 m/s, 102 N at 0.25 m/s, past the
//! safety wrapper's 50 N abort. Reacting after the first touch hardly helps: the peak comes
//! ≈ 6 ms after it, and even ten times the damping from 2 ms on takes off a few percent. No
//! controller that learns of the wall by touching it does better; `impact_speed` says how much of
//! the abort margin a run may spend, and the default spends nearly all of it to be fast.

use super::planar::{Core, PlanarCommand, PlanarLaw, PlanarObservation};
use super::{ControlParams, ControllerState, Method, Method3Params, Mode, MotionProfile};
use crate::math::{unit, wrap_angle, LowPass, Point, Vector};
use crate::robot::Tool;
use std::f64::consts::FRAC_PI_2;

/// Largest curvature feed-forward, the angle the motion is turned ahead of the tangent \[rad\].
const MAX_LEAD_ANGLE: f64 = 0.5;

/// The peak contact force \[N\] of a mass `mass` \[kg\] meeting a spring-damper contact
/// F = max(0, k·δ + c·δ̇) (`stiffness` k \[N/m\], `damping` c \[N·s/m\]) at `speed` \[m/s\], with
/// nothing else acting: the impact bound of a wall the tool cannot see coming. Closed form of the
/// underdamped case (ζ < 1), δ = (v/ω_d)·e^(−σt)·sin(ω_d t): F(t) = M·v·e^(−σt)·(2σ·cos ω_d t
/// + (ω_n² − 2σ²)/ω_d · sin ω_d t), σ = ζω_n, maximised over the first half-period.
pub fn impact_peak(mass: f64, stiffness: f64, damping: f64, speed: f64) -> f64 {
    let wn = (stiffness / mass).sqrt();
    let sigma = damping / (2.0 * mass);
    let wd = (wn * wn - sigma * sigma).max(1e-12).sqrt();
    let (a, b) = (2.0 * sigma, (wn * wn - 2.0 * sigma * sigma) / wd);
    // dF/dt = 0: tan(ω_d t) = (b·ω_d − a·σ) / (a·ω_d + b·σ); F(0) = M·v·a when that is larger.
    let t = ((b * wd - a * sigma) / (a * wd + b * sigma)).atan().rem_euclid(std::f64::consts::PI) / wd;
    let f = |t: f64| mass * speed * (-sigma * t).exp() * (a * (wd * t).cos() + b * (wd * t).sin());
    f(t).max(f(0.0))
}

/// The speed law of Method 3: floor on a discontinuity signal, back up to the cruise speed at a
/// bounded acceleration after a quiet spell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedLaw {
    /// The speed now \[m/s\].
    pub speed: f64,
    /// Time since the last signal \[s\].
    pub quiet: f64,
}

impl SpeedLaw {
    /// Starts at the floor: nothing is known of the surface yet.
    pub fn new(p: &Method3Params) -> Self {
        SpeedLaw { speed: p.floor_speed, quiet: 0.0 }
    }

    /// One cycle of `dt` \[s\] toward the cruise speed `cruise` \[m/s\] with the normal turning at
    /// `omega` \[rad/s\]; `signal` true drops the speed to the floor. Returns the speed \[m/s\].
    ///
    /// The turn limits the speed to `lateral_accel` / |ω|: moving at v along a path whose normal
    /// turns at ω is an acceleration v·ω across the path, which the contact force has to supply.
    pub fn update(&mut self, p: &Method3Params, cruise: f64, omega: f64, signal: bool, dt: f64) -> f64 {
        let floor = p.floor_speed.min(cruise);
        let limit = cruise.min(p.lateral_accel / omega.abs().max(1e-9));
        if signal {
            self.quiet = 0.0;
            self.speed = self.speed.min(floor);
        } else {
            self.quiet += dt;
            if self.quiet >= p.hold {
                self.speed += p.accel * dt;
            }
        }
        self.speed = self.speed.min(limit).clamp(floor, cruise);
        self.speed
    }
}

/// What raised a discontinuity signal this cycle (for tests and the state).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Signals {
    /// |F| is out of its band around F_des.
    pub out_of_band: bool,
    /// |F| below `weak_fraction`·F_des.
    pub weak: bool,
    /// The raw force along the last direction of motion passed `tangential_fraction`·F_des.
    pub spike: bool,
}

impl Signals {
    /// Whether any signal is up.
    pub fn any(&self) -> bool {
        self.out_of_band || self.weak || self.spike
    }
}

/// Method 3, ours.
pub struct Method3 {
    core: Core,
    m3: Method3Params,
    radius: f64,
    /// Angle of the estimated outward normal \[rad\], unwrapped.
    phi: f64,
    /// Turn rate of the normal, filtered \[rad/s\].
    omega: f64,
    /// The gain of the turn rate's low-pass, `turn_filter_hz` at the control period.
    turn_gain: f64,
    speed: SpeedLaw,
    dir: Vector,
    signals: Signals,
    state: ControllerState,
}

impl Method3 {
    /// A Method 3 controller for `tool`, starting with the sensor at `start` in its plane, the
    /// normal taken as up (+z) until the force says otherwise.
    pub fn new(p: &ControlParams, tool: &Tool, start: Point) -> Self {
        Method3 {
            core: Core::new(p, start),
            m3: p.m3,
            radius: tool.radius,
            phi: FRAC_PI_2,
            omega: 0.0,
            turn_gain: LowPass::new(p.m3.turn_filter_hz, p.dt()).k,
            speed: SpeedLaw::new(&p.m3),
            dir: Vector::new(1.0, 0.0),
            signals: Signals::default(),
            state: ControllerState::at_rest(Method::M3),
        }
    }

    /// The signals of the last cycle.
    pub fn signals(&self) -> Signals {
        self.signals
    }

    /// The set-point speed of the last cycle \[m/s\].
    pub fn speed(&self) -> f64 {
        self.speed.speed
    }

    /// The angle of the estimated outward normal \[rad\], unwrapped (it may leave (−π, π\]).
    pub fn normal_angle(&self) -> f64 {
        self.phi
    }

    /// The filtered turn rate of the normal \[rad/s\].
    pub fn turn_rate(&self) -> f64 {
        self.omega
    }
}

impl PlanarLaw for Method3 {
    fn step(&mut self, obs: &PlanarObservation) -> PlanarCommand {
        let s = self.core.sense(obs);
        let p = &self.core.p;
        let m3 = &self.m3;
        let dt = p.dt();
        let moving = s.dp > 0.0;
        let touched = self.core.contact.was_ever_on();
        let firm = s.in_contact && s.force >= m3.lost_fraction * p.force;
        let v = self.speed.speed;
        let mut mode = if moving { Mode::Follow } else { Mode::Settle };

        // The normal and its turn rate.
        if firm {
            let dphi = wrap_angle(s.wrench.force.y.atan2(s.wrench.force.x) - self.phi);
            self.phi += dphi;
            self.omega += self.turn_gain * (dphi / dt - self.omega);
        } else if touched && moving {
            // Wrapping a convex edge: the roller turns round it at v / r.
            self.omega = -v / self.radius;
            self.phi += self.omega * dt;
            mode = Mode::Wrap;
        }

        // The discontinuity signals and the speed.
        let desired = p.desired_force(obs.t);
        self.signals = if moving && touched {
            Signals {
                out_of_band: (s.force - desired).abs() > m3.band * p.force,
                weak: s.force < m3.weak_fraction * p.force,
                spike: obs.wrench.force.dot(&self.dir).abs() > m3.tangential_fraction * p.force,
            }
        } else {
            Signals::default()
        };
        let nominal = p.profile.speed(dt);
        let v = self.speed.update(m3, nominal.min(m3.impact_speed), self.omega, self.signals.any(), dt);
        if self.signals.spike {
            self.core.setpoint = obs.position; // stop pushing into what was hit
        }

        // Direction of motion: the tangent, turned ahead by the curvature feed-forward.
        let lead = (self.omega * m3.lead_time).clamp(-MAX_LEAD_ANGLE, MAX_LEAD_ANGLE);
        let psi = wrap_angle(self.phi - FRAC_PI_2 + lead);
        let m = unit(psi);
        let d = Vector::new(m.y, -m.x);
        self.dir = m;
        // The speed law replaces the constant profile's raised-cosine ramp (it starts at the
        // floor and climbs at `accel`); eq. (2)'s sinusoid keeps its shape, scaled to v.
        let dp = match p.profile {
            MotionProfile::Constant { .. } if moving => v * dt,
            _ if nominal > 0.0 => s.dp * v / nominal,
            _ => 0.0,
        };
        self.core.advance(obs.position, m, dp);
        let u = self.core.pid.update(desired, s.force);
        self.state = ControllerState {
            method: Method::M3,
            alpha: m.x,
            beta: m.y,
            psi,
            mode,
            normal_force: s.force,
            in_contact: s.in_contact,
        };
        self.core.command(m, d * u)
    }

    fn state(&self) -> ControllerState {
        self.state
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{pt, Wrench};

    const DT: f64 = 0.004;

    /// Method 3 at a nominal 0.25 m/s, the defaults otherwise.
    fn law() -> Method3 {
        let p = ControlParams { profile: MotionProfile::constant(0.25), ..Default::default() };
        Method3::new(&p, &Tool::default(), pt(0.0, 0.12))
    }

    /// A planar observation while moving (after the settle time and the ramp).
    fn obs(k: usize, position: Point, fx: f64, fz: f64) -> PlanarObservation {
        PlanarObservation {
            t: 2.0 + k as f64 * DT,
            position,
            wrench: Wrench::new(fx, fz, -0.1 * fx),
            wrench_age: 0,
        }
    }

    #[test]
    fn impact_peak_matches_a_numerical_integration() {
        // Wood, M = 2.5 kg: ζ = 300 / (2·√(1e5·2.5)) = 0.3. Integrate M·δ̈ = −max(0, kδ + cδ̇)
        // from δ = 0, δ̇ = v with a 0.1 µs step and take the largest force.
        let (m, k, c, v) = (2.5, 1e5, 300.0, 0.1);
        let (mut x, mut xd, mut peak) = (0.0f64, v, 0.0f64);
        for _ in 0..200_000 {
            let f = (k * x + c * xd).max(0.0);
            peak = peak.max(f);
            xd -= f / m * 1e-7;
            x += xd * 1e-7;
        }
        let closed = impact_peak(m, k, c, v);
        assert!((closed - peak).abs() < 0.01, "closed form {closed} N, integrated {peak} N");
        // g(0.3) = peak / (v·√(k·M)) = 0.813; linear in v: 102 N at 0.25 m/s, past the 50 N abort.
        assert!((closed / (v * (k * m).sqrt()) - 0.8134).abs() < 1e-3);
        assert!((impact_peak(m, k, c, 0.25) - 2.5 * closed).abs() < 1e-9);
        // A soft box (3e3 N/m, 40 N·s/m): 17.6 N at 0.25 m/s.
        assert!((impact_peak(m, 3e3, 40.0, 0.25) - 17.6).abs() < 0.1);
    }

    #[test]
    fn the_tangent_of_a_known_wrench() {
        // F = (−6, 8) N: n = (−0.6, 0.8), t = (n_z, −n_x) = (0.8, 0.6); once the filters have
        // settled (ω → 0, no feed-forward) the motion is along t and the force presses along
        // d = (t_z, −t_x) = (0.6, −0.8) = −n.
        let mut c = law();
        let at = pt(0.1, 0.05);
        let mut cmd = c.step(&obs(0, at, -6.0, 8.0));
        for k in 1..750 {
            cmd = c.step(&obs(k, at, -6.0, 8.0));
        }
        let st = c.state();
        assert!((st.alpha - 0.8).abs() < 1e-6 && (st.beta - 0.6).abs() < 1e-6, "({}, {})", st.alpha, st.beta);
        assert!((st.psi - 0.6f64.atan2(0.8)).abs() < 1e-6);
        assert!((cmd.axis - Vector::new(0.8, 0.6)).norm() < 1e-6);
        let f = cmd.force / cmd.force.norm();
        assert!((f - Vector::new(0.6, -0.8)).norm() < 1e-6, "{f:?}");
        // |F| = 10 N = F_des: the PID gives the feed-forward, 10 N.
        assert!((cmd.force.norm() - 10.0).abs() < 0.05, "{}", cmd.force.norm());
        assert_eq!(st.mode, Mode::Follow);
    }

    #[test]
    fn the_speed_law_by_hand() {
        let p = Method3Params::default();
        let mut s = SpeedLaw::new(&p);
        assert_eq!(s.speed, 0.06);
        // Quiet, straight: after the 0.02 s hold (5 cycles) +3 m/s² · 4 ms = 0.012 m/s a cycle.
        for _ in 0..4 {
            assert_eq!(s.update(&p, 0.12, 0.0, false, DT), 0.06);
        }
        assert!((s.update(&p, 0.12, 0.0, false, DT) - 0.072).abs() < 1e-12);
        for _ in 0..10 {
            s.update(&p, 0.12, 0.0, false, DT);
        }
        assert_eq!(s.speed, 0.12, "capped at the cruise speed");
        // A signal: straight to the floor.
        assert_eq!(s.update(&p, 0.12, 0.0, true, DT), 0.06);
        // The normal turning at 37.5 rad/s: 3 / 37.5 = 0.08 m/s at most.
        let mut s = SpeedLaw { speed: 0.12, quiet: 1.0 };
        assert!((s.update(&p, 0.12, 37.5, false, DT) - 0.08).abs() < 1e-12);
        // A cruise below the floor (a slow --speed) is the floor too.
        assert_eq!(SpeedLaw::new(&p).update(&p, 0.02, 0.0, false, DT), 0.02);
    }

    #[test]
    fn slows_while_the_normal_turns_and_recovers_on_a_face() {
        // The force turns at ω0 = 30 rad/s (−0.12 rad a cycle, clockwise: a convex edge).
        // The filtered turn rate settles at ω0 and the speed at a_n / ω0 = 3 / 30 = 0.1 m/s.
        let mut c = law();
        let at = pt(0.1, 0.05);
        let w0 = -30.0;
        let mut phi = std::f64::consts::FRAC_PI_2;
        for k in 0..200 {
            c.step(&obs(k, at, 10.0 * phi.cos(), 10.0 * phi.sin()));
            phi += w0 * DT;
        }
        assert!((c.turn_rate() - w0).abs() < 0.05, "ω = {}", c.turn_rate());
        assert!((c.speed() - 0.1).abs() < 2e-4, "v = {}", c.speed());
        // The curvature feed-forward: the motion leads the tangent of the (filtered) normal by
        // ω·T = −30 · 0.01 = −0.3 rad.
        let tangent = c.normal_angle() - FRAC_PI_2;
        let lead = wrap_angle(c.state().psi - tangent);
        assert!((lead - c.turn_rate() * 0.01).abs() < 1e-9 && (lead + 0.3).abs() < 5e-4, "lead {lead}");
        // Then a straight face: ω decays (10 Hz low-pass) and the speed climbs back to 0.12.
        let mut speeds = vec![];
        for k in 200..400 {
            c.step(&obs(k, at, 10.0 * phi.cos(), 10.0 * phi.sin()));
            speeds.push(c.speed());
        }
        assert!(speeds.windows(2).all(|w| w[1] >= w[0]), "the speed only climbs on a face");
        assert_eq!(*speeds.last().unwrap(), 0.12);
        assert!(c.turn_rate().abs() < 0.01);
    }

    #[test]
    fn a_wall_ahead_drops_the_speed_and_the_lead() {
        let mut c = law();
        let at = pt(0.08, 0.02);
        for k in 0..100 {
            c.step(&obs(k, at, 0.0, 10.0));
        }
        assert!(!c.signals().any());
        let v = c.speed();
        assert!(v > 0.06);
        // The wall pushes back 20 N along −x, the motion's direction: a spike (> 3 N).
        let cmd = c.step(&obs(100, at, -20.0, 10.0));
        assert!(c.signals().spike && c.signals().out_of_band, "{:?}", c.signals());
        assert_eq!(c.speed(), 0.06);
        // The set-point restarts from the measured position: its lead is one step, v·Δt.
        assert!(((cmd.setpoint - at).norm() - 0.06 * DT).abs() < 1e-12, "{:?}", cmd.setpoint - at);
    }

    #[test]
    fn wraps_an_edge_when_the_contact_weakens() {
        let mut c = law();
        let at = pt(0.3, 0.13);
        for k in 0..100 {
            c.step(&obs(k, at, 0.0, 10.0));
        }
        let psi = c.state().psi;
        // Past the edge the force fades under 3 N (the 25 Hz filter takes a few cycles to see
        // it): the normal turns clockwise at v / r.
        let mut k = 100;
        while c.state().mode != Mode::Wrap && k < 150 {
            c.step(&obs(k, at, 0.5, 2.0));
            k += 1;
        }
        let st = c.state();
        assert_eq!(st.mode, Mode::Wrap);
        assert!(c.signals().weak);
        let v = c.speed();
        assert!((c.turn_rate() + v / 0.02).abs() < 1e-12, "ω = {}, v = {v}", c.turn_rate());
        assert!(st.psi < psi, "the motion turns down, toward the surface");
    }

    #[test]
    fn settings_are_checked_by_name() {
        let mut p = ControlParams::default();
        p.m3.floor_speed = 0.2;
        assert!(p.validate().unwrap_err().to_string().contains("control.m3.floor_speed"));
        let mut p = ControlParams::default();
        p.m3.accel = -1.0;
        assert!(p.validate().unwrap_err().to_string().contains("control.m3.accel"));
        let mut p = ControlParams::default();
        p.m3.weak_fraction = 0.2;
        assert!(p.validate().unwrap_err().to_string().contains("control.m3.weak_fraction"));
        assert!(ControlParams::default().validate().is_ok());
    }
}
