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
//! - the set-point advances by v·Δt along m (with the profile's smooth start), its lead over the
//!   measured position capped at `max_lag` as Methods 1 and 2; stiffness and damping along m only;
//! - the force PID of eq. (3) on |F| acts along d = (m_z, −m_x), into the surface.
//!
//! The speed v lies between a floor v_f (`floor_speed`) and a cruise speed
//! v_c = min(V, v_i): V the profile's speed (`--speed`), v_i (`impact_speed`) the fastest a surface
//! the tool cannot see coming may be met at (below). Any of these signals a discontinuity and
//! drops v to v_f at once:
//! - the normal turning fast, |ω| > `turn_rate` (a corner, a tight curve);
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
//! a spring-damper (k, c), answers with a force of c·v at the first instant and a peak of about
//! g(ζ)·v·√(k·M), ζ = c / (2√(k·M)) (g = 0.81 at ζ = 0.3, [`impact_peak`]): 41 N at 0.1 m/s on wood
//! (k = 1e5 N/m, c = 300 N·s/m, M = 2.5 kg), 102 N at 0.25 m/s, past the safety wrapper's 50 N
//! abort. No controller that learns of the wall by touching it does better; the cap is the
//! honest answer, and `impact_speed` says how much of the abort margin a run may spend.

use super::planar::{Core, PlanarCommand, PlanarLaw, PlanarObservation};
use super::{ControlParams, ControllerState, Method, Method3Params, Mode};
use crate::math::{unit, wrap_angle, Point, Vector};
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

    /// One cycle of `dt` \[s\] toward the cruise speed `cruise` \[m/s\]; `signal` true drops the
    /// speed to the floor. Returns the speed \[m/s\].
    pub fn update(&mut self, p: &Method3Params, cruise: f64, signal: bool, dt: f64) -> f64 {
        let floor = p.floor_speed.min(cruise);
        if signal {
            self.quiet = 0.0;
            self.speed = self.speed.min(floor);
        } else {
            self.quiet += dt;
            if self.quiet >= p.hold {
                self.speed += p.accel * dt;
            }
        }
        self.speed = self.speed.clamp(floor, cruise);
        self.speed
    }
}

/// What raised a discontinuity signal this cycle (for tests and the state).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Signals {
    /// The normal turns faster than `turn_rate`.
    pub turning: bool,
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
        self.turning || self.out_of_band || self.weak || self.spike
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
            speed: SpeedLaw::new(&p.m3),
            dir: Vector::new(1.0, 0.0),
            signals: Signals::default(),
            state: ControllerState {
                method: Method::M3,
                alpha: 1.0,
                beta: 0.0,
                psi: 0.0,
                mode: Mode::Settle,
                normal_force: 0.0,
                in_contact: false,
            },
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
        let a = 1.0 - (-std::f64::consts::TAU * m3.turn_filter_hz * dt).exp();
        if firm {
            let dphi = wrap_angle(s.wrench.force.y.atan2(s.wrench.force.x) - self.phi);
            self.phi += dphi;
            self.omega += a * (dphi / dt - self.omega);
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
                turning: self.omega.abs() > m3.turn_rate,
                out_of_band: (s.force - desired).abs() > m3.band * p.force,
                weak: s.force < m3.weak_fraction * p.force,
                spike: obs.wrench.force.dot(&self.dir).abs() > m3.tangential_fraction * p.force,
            }
        } else {
            Signals::default()
        };
        let nominal = p.profile.speed(dt);
        let v = self.speed.update(m3, nominal.min(m3.impact_speed), self.signals.any(), dt);
        if self.signals.spike {
            self.core.setpoint = obs.position; // stop pushing into what was hit
        }

        // Direction of motion: the tangent, turned ahead by the curvature feed-forward.
        let lead = (self.omega * m3.lead_time).clamp(-MAX_LEAD_ANGLE, MAX_LEAD_ANGLE);
        let psi = wrap_angle(self.phi - FRAC_PI_2 + lead);
        let m = unit(psi);
        let d = Vector::new(m.y, -m.x);
        self.dir = m;
        let dp = if nominal > 0.0 { s.dp * v / nominal } else { 0.0 };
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

    fn law() -> Method3 {
        Method3::new(&ControlParams::default(), &Tool::default(), pt(0.0, 0.12))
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
}
