//! Method 1 (paper §III, eqs. 4–7): superposition of motion and force control, weighted by the
//! torque the sensor measures about y.
//!
//! Each cycle:
//! - τ̂ = clamp(τ_y / (F_des·L), −1, 1), with a small dead-band (docs/design.md, "Method 1");
//! - α = 1 − |τ̂|, β = sgn(τ̂)·√(1 − α²)                                           (eq. 4)
//! - the set-point advances by (α, β)·Δp                                            (eq. 5)
//! - the desired applied force points into the surface along d = (β, −α), magnitude F_des,
//!   and the force PID of eq. (3) acts along it                                     (eqs. 6–7)
//!
//! How we read the paper where it is ambiguous (docs/design.md, "Method 1"):
//! - eq. (4) writes β = −sgn(τ_y)·√(1 − α²): the paper's sensor reports the tool's wrench on the
//!   flange, ours the environment's on the tool, so the sign flips. What it must do: blocked by a
//!   wall ahead (τ_y > 0) the tool climbs; on a far wall (τ_y < 0) it descends.
//! - eqs. (6)–(7) read literally weight the desired force by α on x and β on z, which would push
//!   along the motion on a flat table. We build the reading of Fig. 2 and of the text ("maintain
//!   a desired normal force"): the desired force is F_des·d with d = (β, −α) ⟂ (α, β).
//! - the force the PID regulates is |F|, the magnitude of the measured contact force: a
//!   free-rolling roller feels only normal forces, so |F| is the normal force whatever d is. With
//!   the component along d instead, the tool wedged in the concave corner at the foot of a far
//!   wall would hold τ̂ = −1 forever (the table's push is vertical and makes no torque).
//! - the set-point's component across the motion stays on the measured position and the
//!   stiffness there is zero (as Method 2's eq. 15), and its lead along the motion is capped:
//!   with full stiffness on both axes the set-point climbs above a wall's top during the climb
//!   and the spring then holds the roller off the surface (docs/design.md, "Method 1").

use super::planar::{Core, PlanarCommand, PlanarLaw, PlanarObservation};
use super::{ControlParams, ControllerState, M1Direction, Method, Mode};
use crate::math::{tangent_of_normal, Point, Vector};
use crate::robot::Tool;

/// The normalised torque τ̂ of Method 1: τ_y / (F_des·L) clamped to \[−1, 1\], then the
/// dead-band `db`: |τ̂| ≤ db reads 0 and the rest is rescaled so that 1 still reads 1.
pub fn normalised_torque(torque_y: f64, force: f64, length: f64, db: f64) -> f64 {
    let t = (torque_y / (force * length)).clamp(-1.0, 1.0);
    let m = ((t.abs() - db) / (1.0 - db)).max(0.0);
    m.copysign(t)
}

/// The weights (α, β) of eq. (4) for a normalised torque τ̂ (with our sign, see the module).
pub fn weights(tau_hat: f64) -> (f64, f64) {
    let alpha = 1.0 - tau_hat.abs(); // eq. (4)
    let beta = if tau_hat == 0.0 { 0.0 } else { tau_hat.signum() * (1.0 - alpha * alpha).max(0.0).sqrt() };
    (alpha, beta)
}

/// Method 1 of the paper.
pub struct Method1 {
    core: Core,
    length: f64,
    dir: Vector,
    state: ControllerState,
}

impl Method1 {
    /// A Method 1 controller for `tool`, starting with the sensor at `start` in its plane.
    pub fn new(p: &ControlParams, tool: &Tool, start: Point) -> Self {
        Method1 {
            core: Core::new(p, start),
            length: tool.length(),
            dir: Vector::new(1.0, 0.0),
            state: ControllerState::at_rest(Method::M1),
        }
    }
}

impl PlanarLaw for Method1 {
    fn step(&mut self, obs: &PlanarObservation) -> PlanarCommand {
        let s = self.core.sense(obs);
        let p = &self.core.p;
        let (alpha, beta) = match p.m1.direction {
            M1Direction::Paper => {
                let tau_hat = normalised_torque(s.wrench.torque_y, p.force, self.length, p.m1.dead_band);
                weights(tau_hat)
            }
            // Ours, not the paper's: the tangent of the force-derived normal n = F/|F|.
            M1Direction::Geometric => {
                if s.in_contact {
                    let t = tangent_of_normal(s.wrench.force / s.force);
                    (t.x, t.y)
                } else {
                    (self.dir.x, self.dir.y)
                }
            }
        };
        let m = Vector::new(alpha, beta);
        self.dir = m;
        let d = Vector::new(beta, -alpha); // the pressing direction, ⟂ m
        let desired = p.desired_force(obs.t);
        self.core.advance(obs.position, m, s.dp); // eq. (5)
        let u = self.core.pid.update(desired, s.force); // eqs. (6)–(7) along d, on |F|
        self.state = ControllerState {
            method: Method::M1,
            alpha,
            beta,
            psi: beta.atan2(alpha),
            mode: if s.dp > 0.0 { Mode::Follow } else { Mode::Settle },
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

    #[test]
    fn alpha_beta_at_known_torques() {
        // τ̂ = 0, ±0.5, ±1 → α = 1, 0.5, 0 and |β| = 0, 0.866, 1 (eq. 4; Figs. 3–4): the paper's
        // own numbers at its corners, to the digits it gives them.
        let cases = [(0.0, 1.0, 0.0), (0.5, 0.5, 0.8660254037844386), (1.0, 0.0, 1.0)];
        for (t, a, b) in cases {
            for s in [1.0, -1.0] {
                let (alpha, beta) = weights(s * t);
                assert!((alpha - a).abs() < 1e-12, "α({}) = {alpha}", s * t);
                assert!((beta.abs() - b).abs() < 1e-12, "β({}) = {beta}", s * t);
                assert!((alpha * alpha + beta * beta - 1.0).abs() < 1e-12, "α² + β² = 1");
                if t > 0.0 {
                    assert_eq!(beta.signum(), s);
                }
            }
        }
        // Between the paper's points: τ̂ = 0.2 → α = 0.8, β = 0.6.
        let (alpha, beta) = weights(0.2);
        assert!((alpha - 0.8).abs() < 1e-15 && (beta - 0.6).abs() < 1e-15, "({alpha}, {beta})");
    }

    #[test]
    fn normalised_torque_with_and_without_dead_band() {
        // 10 N through an axis 0.1 m below the sensor: 1 N·m → τ̂ = 1.
        assert_eq!(normalised_torque(1.0, 10.0, 0.1, 0.0), 1.0);
        assert_eq!(normalised_torque(-3.0, 10.0, 0.1, 0.0), -1.0);
        assert!((normalised_torque(0.5, 10.0, 0.1, 0.0) - 0.5).abs() < 1e-12);
        // Dead-band 0.05: rolling friction of 0.02 reads 0; 1 still reads 1; 0.525 reads 0.5.
        assert_eq!(normalised_torque(0.02, 10.0, 0.1, 0.05), 0.0);
        assert_eq!(normalised_torque(1.0, 10.0, 0.1, 0.05), 1.0);
        assert!((normalised_torque(-0.525, 10.0, 0.1, 0.05) + 0.5).abs() < 1e-12);
    }
}
