//! Method 2 (paper §IV, eqs. 8–16): rotation of the control frame {C}.
//!
//! The frame has angle ψ: its axis C_x = t_C = (cos ψ, sin ψ) is the direction of motion and
//! d_C = (sin ψ, −cos ψ) is the pressing direction (−C_z). Each cycle:
//! - f = the filtered measured force in {C}                                       (eq. 8)
//! - θ = kf_c (0 − f_t), f_t the environment's force along t_C                    (eq. 9)
//! - ψ ← ψ + θ: pushing into a wall ahead turns the frame up, toward free space   (eqs. 10–11)
//! - the set-point advances by Δp along t_C from the previous set-point           (eqs. 11–12)
//! - the force PID of eq. (3) acts along d_C on the force measured along it       (eqs. 13–14)
//! - stiffness and damping along t_C only, zero along d_C                         (eqs. 15–16)
//!
//! The "global rotation model" at boundaries (the paper borrows it from perception, \[23\]): when
//! the contact force falls below a threshold the roller is about to lose the surface over a
//! convex edge; the frame then turns toward the surface at the rate that wraps the roller around
//! an edge, ψ ← ψ − Δp / r, until the contact is back.
//!
//! The gain kf_c grows with the speed (`Method2Params::reference_speed`). Around a convex edge
//! the roller turns at v / r; eq. (9) turns the frame by at most kf_c·|F| per cycle, and it
//! turns it by kf_c·|F|·sin(lag) when the frame lags the surface's tangent by `lag`. With the
//! gain tuned at 0.02 m/s (kf_c = 0.002 rad/N: at most 0.02 rad per 4 ms cycle at 10 N, 5 rad/s)
//! the frame cannot follow an edge faster than 5 rad/s · r = 0.1 m/s for r = 20 mm, whatever the
//! lag: at 0.125 m/s on the triangle's apex it lagged the surface by 66° when the roller left
//! it. Scaled with the speed, the lag at an edge stays what it is at the reference speed
//! (sin(lag) = v·dt / (r·kf_c·|F|) = 0.4 at every speed, about 24°).
//!
//! Two readings (docs/design.md, "Method 2"): (1) the set-point accumulates along C_x while the tool is
//! blocked — that builds the force at a wall that turns the frame, the paper's "necessity to
//! build a force at the sharp edges" — with its lead capped at `max_lag`; (2) "about to lose
//! contact" is judged by the magnitude |F|, not by its component along d_C, which is small
//! against a wall ahead while the contact is firm. Eq. (13) has no feed-forward term; we keep
//! eq. (3)'s F_des feed-forward, which eq. (13)'s integral would otherwise have to build.

use super::planar::{Core, PlanarCommand, PlanarLaw, PlanarObservation};
use super::{ControlParams, ControllerState, Method, Mode};
use crate::math::{unit, wrap_angle, Point, Vector};
use crate::robot::Tool;

/// Method 2 of the paper.
pub struct Method2 {
    core: Core,
    radius: f64,
    /// Eq. (9)'s gain kf_c and its bound per cycle at this run's speed.
    k_theta: f64,
    max_theta: f64,
    psi: f64,
    state: ControllerState,
}

/// The frame rotation θ of eq. (9) for a tangential force `f_t` \[N\], bounded by ±`max` \[rad\].
pub fn frame_rotation(k_theta: f64, f_t: f64, max: f64) -> f64 {
    (k_theta * (0.0 - f_t)).clamp(-max, max) // eq. (9), ^C f_des_x = 0
}

impl Method2 {
    /// A Method 2 controller for `tool`, starting with the sensor at `start` in its plane and
    /// ψ = 0.
    pub fn new(p: &ControlParams, tool: &Tool, start: Point) -> Self {
        let factor = p.m2.speed_factor(p.profile.speed(p.dt()));
        Method2 {
            core: Core::new(p, start),
            radius: tool.radius,
            k_theta: p.m2.k_theta * factor,
            max_theta: p.m2.max_theta * factor,
            psi: 0.0,
            state: ControllerState::at_rest(Method::M2),
        }
    }
}

impl PlanarLaw for Method2 {
    fn step(&mut self, obs: &PlanarObservation) -> PlanarCommand {
        let s = self.core.sense(obs);
        let p = &self.core.p;
        let (dp, f) = (s.dp, s.force);
        let mut mode = if dp > 0.0 { Mode::Follow } else { Mode::Settle };
        let t_c = unit(self.psi);
        if dp > 0.0 && self.core.contact.was_ever_on() && f < p.m2.lost_fraction * p.force {
            // Global rotation model: wrap the edge toward the surface.
            self.psi -= dp / self.radius;
            mode = Mode::Wrap;
        } else if dp > 0.0 {
            let f_t = s.wrench.force.dot(&t_c); // eq. (8), x-component in {C}
            self.psi += frame_rotation(self.k_theta, f_t, self.max_theta); // eqs. (9)–(11)
        }
        self.psi = wrap_angle(self.psi);
        let t_c = unit(self.psi);
        let d_c = Vector::new(t_c.y, -t_c.x);
        let desired = p.desired_force(obs.t);

        self.core.advance(obs.position, t_c, dp); // eqs. (11)–(12)
        let f_n = -s.wrench.force.dot(&d_c); // ^C f_z: the surface's push against d_C
        let u = self.core.pid.update(desired, f_n); // eq. (13)
        self.state = ControllerState {
            method: Method::M2,
            alpha: t_c.x,
            beta: t_c.y,
            psi: self.psi,
            mode,
            normal_force: f_n,
            in_contact: s.in_contact,
        };
        // eq. (14): the force along d_C; eqs. (15)–(16): stiffness and damping along t_C only.
        self.core.command(t_c, d_c * u)
    }

    fn state(&self) -> ControllerState {
        self.state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wall_ahead_turns_the_frame_up() {
        // The wall pushes back along −x: f_t = −10 N at ψ = 0 → θ > 0.
        assert!(frame_rotation(0.002, -10.0, 0.03) > 0.0);
        assert!((frame_rotation(0.002, -10.0, 0.03) - 0.02).abs() < 1e-15);
        // Bounded.
        assert_eq!(frame_rotation(0.002, -100.0, 0.03), 0.03);
        // Past a convex edge the force leans forward: f_t > 0 → the frame turns down.
        assert!(frame_rotation(0.002, 3.0, 0.03) < 0.0);
    }
}
