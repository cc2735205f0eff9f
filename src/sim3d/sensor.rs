//! The simulated 6-axis force/torque sensor: what a real one adds to the true 6D wrench.
//!
//! The 2D [`crate::sim::Sensor`] made spatial, with the same settings ([`SensorParams`], the same
//! `--noise` presets) and the same order of effects: a first-order low-pass per axis, the bias,
//! Gaussian noise (the force σ on each of F_x, F_y, F_z; the torque σ on each of τ_x, τ_y, τ_z),
//! occasional spikes (a force of fixed size in a random direction, with its moment 0.1 m below
//! the sensor), and dropouts (the reading holds and its age grows). The settings' planar bias
//! (F_x, F_z, τ_y) is lifted to the x–z plane. Seeded: the same seed gives the same readings bit
//! for bit.

use crate::math::{LowPass, Vector3, Wrench6};
use crate::robot::Plane;
use crate::sim::SensorParams;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, StandardUniform};

/// A 6D sensor reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading6 {
    /// The wrench the sensor reports (held from the last sample on a dropout).
    pub wrench: Wrench6,
    /// Cycles since the last fresh sample (0: this cycle's sample arrived).
    pub age: u32,
}

/// A seeded 6-axis sensor model.
pub struct Sensor6 {
    p: SensorParams,
    bias: Wrench6,
    rng: ChaCha8Rng,
    force_noise: Option<Normal<f64>>,
    torque_noise: Option<Normal<f64>>,
    lp: [LowPass; 6],
    last: Wrench6,
    age: u32,
}

impl Sensor6 {
    /// A sensor sampled every `dt` seconds, with its own random stream from `seed`.
    pub fn new(p: SensorParams, dt: f64, seed: u64) -> Self {
        let normal = |s: f64| if s > 0.0 { Normal::new(0.0, s).ok() } else { None };
        Sensor6 {
            p,
            bias: Plane::Xz.lift_wrench(&p.bias),
            rng: ChaCha8Rng::seed_from_u64(seed),
            force_noise: normal(p.force_noise),
            torque_noise: normal(p.torque_noise),
            lp: [LowPass::new(p.lowpass_hz, dt); 6],
            last: Wrench6::default(),
            age: 0,
        }
    }

    /// Samples the sensor for the true wrench `truth` (at the sensor origin, sensor frame).
    pub fn sample(&mut self, truth: &Wrench6) -> Reading6 {
        let [a, b, c, d, e, f] = &mut self.lp;
        let mut w = Wrench6::new(
            Vector3::new(a.update(truth.force.x), b.update(truth.force.y), c.update(truth.force.z)),
            Vector3::new(d.update(truth.torque.x), e.update(truth.torque.y), f.update(truth.torque.z)),
        );
        w.force += self.bias.force;
        w.torque += self.bias.torque;
        let rng = &mut self.rng;
        if let Some(n) = &self.force_noise {
            w.force += Vector3::new(n.sample(rng), n.sample(rng), n.sample(rng));
        }
        if let Some(n) = &self.torque_noise {
            w.torque += Vector3::new(n.sample(rng), n.sample(rng), n.sample(rng));
        }
        if self.p.spike > 0.0 {
            let u: f64 = StandardUniform.sample(rng);
            if u < self.p.spike {
                // A direction uniform on the sphere: z uniform in [−1, 1], azimuth uniform.
                let (s, t): (f64, f64) = (StandardUniform.sample(rng), StandardUniform.sample(rng));
                let z = 2.0 * s - 1.0;
                let (sin, cos) = (t * std::f64::consts::TAU).sin_cos();
                let dir = Vector3::new(cos, sin, 0.0) * (1.0 - z * z).max(0.0).sqrt() + Vector3::z() * z;
                let spike = dir * self.p.spike_force;
                w.force += spike;
                w.torque += Vector3::new(0.0, 0.0, -0.1).cross(&spike);
            }
        }
        if self.p.dropout > 0.0 {
            let u: f64 = StandardUniform.sample(rng);
            if u < self.p.dropout {
                self.age += 1;
                return Reading6 { wrench: self.last, age: self.age };
            }
        }
        self.last = w;
        self.age = 0;
        Reading6 { wrench: w, age: 0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Wrench;
    use crate::sim::NoisePreset;

    fn w(f: [f64; 3], t: [f64; 3]) -> Wrench6 {
        Wrench6::new(Vector3::from(f), Vector3::from(t))
    }

    #[test]
    fn a_perfect_sensor_passes_the_truth() {
        let mut s = Sensor6::new(NoisePreset::None.params(), 0.004, 1);
        let t = w([1.0, -2.0, 3.0], [0.1, 0.2, -0.3]);
        assert_eq!(s.sample(&t), Reading6 { wrench: t, age: 0 });
    }

    #[test]
    fn realistic_noise_has_its_sigma_on_every_axis_and_repeats_per_seed() {
        let p = NoisePreset::Realistic.params();
        let (mut a, mut b) = (Sensor6::new(p, 0.004, 7), Sensor6::new(p, 0.004, 7));
        let n = 20_000;
        let (mut f2, mut t2) = (Vector3::zeros(), Vector3::zeros());
        for _ in 0..n {
            let (ra, rb) = (a.sample(&Wrench6::default()), b.sample(&Wrench6::default()));
            assert_eq!(ra, rb);
            f2 += ra.wrench.force.component_mul(&ra.wrench.force);
            t2 += ra.wrench.torque.component_mul(&ra.wrench.torque);
        }
        // σ within 3% on each axis (the standard error of σ̂ is σ/√(2n) ≈ 0.5%).
        for k in 0..3 {
            let (sf, st) = ((f2[k] / n as f64).sqrt(), (t2[k] / n as f64).sqrt());
            assert!((sf - 0.05).abs() < 0.0015, "force axis {k}: σ = {sf}");
            assert!((st - 0.002).abs() < 0.00006, "torque axis {k}: σ = {st}");
        }
        let mut c = Sensor6::new(p, 0.004, 8);
        assert_ne!(c.sample(&Wrench6::default()), Sensor6::new(p, 0.004, 7).sample(&Wrench6::default()));
    }

    #[test]
    fn the_planar_bias_is_added_in_the_xz_plane() {
        let p = SensorParams { bias: Wrench::new(0.5, -0.5, 0.01), ..Default::default() };
        let r = Sensor6::new(p, 0.004, 0).sample(&w([0.0, 1.0, 10.0], [0.0; 3]));
        assert_eq!(r.wrench, w([0.5, 1.0, 9.5], [0.0, 0.01, 0.0]));
    }

    #[test]
    fn harsh_spikes_have_their_size_and_dropouts_hold() {
        let p = SensorParams { spike: 0.5, spike_force: 10.0, dropout: 0.3, ..Default::default() };
        let mut s = Sensor6::new(p, 0.004, 3);
        let (mut spikes, mut dropped, mut last) = (0, 0, Wrench6::default());
        for _ in 0..2000 {
            let r = s.sample(&Wrench6::default());
            if r.age > 0 {
                dropped += 1;
                assert_eq!(r.wrench, last);
            } else if r.wrench.force.norm() > 0.0 {
                spikes += 1;
                assert!((r.wrench.force.norm() - 10.0).abs() < 1e-9);
                // The moment of the spike 0.1 m below the sensor: τ = (0, 0, −0.1) × F.
                let f = r.wrench.force;
                assert!((r.wrench.torque - Vector3::new(0.1 * f.y, -0.1 * f.x, 0.0)).norm() < 1e-12);
            }
            last = r.wrench;
        }
        assert!(
            (500..900).contains(&spikes) && (450..750).contains(&dropped),
            "{spikes} spikes, {dropped} dropped"
        );
    }
}
