//! The simulated force/torque sensor: what a real one adds to the true wrench.
//!
//! Each effect is off by default and each is seeded, so the same seed gives the same readings.
//! In order: a first-order low-pass (the sensor's own filter), a constant bias, Gaussian noise,
//! occasional spikes, and dropouts (the sample does not arrive; the reading holds and its age
//! grows, which is what the safety wrapper watches).

use crate::error::{Error, Result};
use crate::math::{LowPass, Vector, Wrench};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, StandardUniform};
use serde::{Deserialize, Serialize};

/// What the sensor adds to the truth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SensorParams {
    /// Standard deviation of the force noise, each axis \[N\] (default 0).
    pub force_noise: f64,
    /// Standard deviation of the torque noise \[N·m\] (default 0).
    pub torque_noise: f64,
    /// Constant bias added to every reading (default zero).
    pub bias: Wrench,
    /// Cut-off of the sensor's first-order low-pass \[Hz\] (default 0 = off).
    pub lowpass_hz: f64,
    /// Probability that a sample does not arrive (default 0).
    pub dropout: f64,
    /// Probability that a sample carries a spike (default 0).
    pub spike: f64,
    /// Size of a spike on the force, random direction \[N\] (default 10).
    pub spike_force: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        SensorParams {
            force_noise: 0.0,
            torque_noise: 0.0,
            bias: Wrench::default(),
            lowpass_hz: 0.0,
            dropout: 0.0,
            spike: 0.0,
            spike_force: 10.0,
        }
    }
}

/// The `--noise` presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum NoisePreset {
    /// A perfect sensor.
    None,
    /// Gaussian σ 0.05 N on force, 0.002 N·m on torque; no bias.
    Realistic,
    /// σ 0.5 N / 0.02 N·m, a bias, 5% dropouts, occasional spikes.
    Harsh,
}

impl NoisePreset {
    /// The preset's name.
    pub fn as_str(self) -> &'static str {
        match self {
            NoisePreset::None => "none",
            NoisePreset::Realistic => "realistic",
            NoisePreset::Harsh => "harsh",
        }
    }

    /// The sensor settings of the preset.
    pub fn params(self) -> SensorParams {
        match self {
            NoisePreset::None => SensorParams::default(),
            NoisePreset::Realistic => {
                SensorParams { force_noise: 0.05, torque_noise: 0.002, ..Default::default() }
            }
            NoisePreset::Harsh => SensorParams {
                force_noise: 0.5,
                torque_noise: 0.02,
                bias: Wrench::new(0.3, -0.4, 0.02),
                lowpass_hz: 0.0,
                dropout: 0.05,
                spike: 0.002,
                spike_force: 10.0,
            },
        }
    }
}

impl SensorParams {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the setting.
    pub fn validate(&self) -> Result<()> {
        let nonneg = |f: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::config(format!("sim.sensor.{f}"), format!("must not be negative, got {v}")))
            }
        };
        nonneg("force_noise", self.force_noise)?;
        nonneg("torque_noise", self.torque_noise)?;
        nonneg("lowpass_hz", self.lowpass_hz)?;
        nonneg("spike_force", self.spike_force)?;
        for (f, v) in [("dropout", self.dropout), ("spike", self.spike)] {
            if !(0.0..1.0).contains(&v) {
                return Err(Error::config(format!("sim.sensor.{f}"), format!("must be in [0, 1), got {v}")));
            }
        }
        if !self.bias.is_finite() {
            return Err(Error::config("sim.sensor.bias", "must be finite"));
        }
        Ok(())
    }
}

/// A sensor reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// The wrench the sensor reports (held from the last sample on a dropout).
    pub wrench: Wrench,
    /// Cycles since the last fresh sample (0: this cycle's sample arrived).
    pub age: u32,
}

/// A seeded sensor model.
pub struct Sensor {
    p: SensorParams,
    rng: ChaCha8Rng,
    force_noise: Option<Normal<f64>>,
    torque_noise: Option<Normal<f64>>,
    lp: [LowPass; 3],
    last: Wrench,
    age: u32,
}

impl Sensor {
    /// A sensor sampled every `dt` seconds, with its own random stream from `seed`.
    pub fn new(p: SensorParams, dt: f64, seed: u64) -> Self {
        let lp = LowPass::new(p.lowpass_hz, dt);
        let normal = |s: f64| if s > 0.0 { Normal::new(0.0, s).ok() } else { None };
        Sensor {
            p,
            rng: ChaCha8Rng::seed_from_u64(seed),
            force_noise: normal(p.force_noise),
            torque_noise: normal(p.torque_noise),
            lp: [lp; 3],
            last: Wrench::default(),
            age: 0,
        }
    }

    /// Samples the sensor for the true wrench `truth`.
    pub fn sample(&mut self, truth: &Wrench) -> Reading {
        let mut w = Wrench::new(
            self.lp[0].update(truth.force.x),
            self.lp[1].update(truth.force.y),
            self.lp[2].update(truth.torque_y),
        );
        w += self.p.bias;
        if let Some(n) = &self.force_noise {
            w.force += Vector::new(n.sample(&mut self.rng), n.sample(&mut self.rng));
        }
        if let Some(n) = &self.torque_noise {
            w.torque_y += n.sample(&mut self.rng);
        }
        if self.p.spike > 0.0 {
            let u: f64 = StandardUniform.sample(&mut self.rng);
            if u < self.p.spike {
                let a: f64 = StandardUniform.sample(&mut self.rng);
                let dir = crate::math::unit(a * std::f64::consts::TAU);
                w.force += dir * self.p.spike_force;
                w.torque_y += -0.1 * dir.x * self.p.spike_force;
            }
        }
        if self.p.dropout > 0.0 {
            let u: f64 = StandardUniform.sample(&mut self.rng);
            if u < self.p.dropout {
                self.age += 1;
                return Reading { wrench: self.last, age: self.age };
            }
        }
        self.last = w;
        self.age = 0;
        Reading { wrench: w, age: 0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perfect_sensor_passes_the_truth() {
        let mut s = Sensor::new(SensorParams::default(), 0.004, 1);
        let w = Wrench::new(1.0, 2.0, 0.3);
        let r = s.sample(&w);
        assert_eq!(r.wrench, w);
        assert_eq!(r.age, 0, "fresh");
    }

    #[test]
    fn same_seed_same_noise_and_right_spread() {
        let p = NoisePreset::Realistic.params();
        let mut a = Sensor::new(p, 0.004, 7);
        let mut b = Sensor::new(p, 0.004, 7);
        let mut sum2 = 0.0;
        let n = 20000;
        for _ in 0..n {
            let (ra, rb) = (a.sample(&Wrench::default()), b.sample(&Wrench::default()));
            assert_eq!(ra, rb);
            sum2 += ra.wrench.force.x * ra.wrench.force.x;
        }
        let sigma = (sum2 / n as f64).sqrt();
        // σ = 0.05 N within 3% (the standard error of σ̂ is σ/√(2n) ≈ 0.5%).
        assert!((sigma - 0.05).abs() < 0.0015, "σ = {sigma}");
        let mut c = Sensor::new(p, 0.004, 8);
        assert_ne!(c.sample(&Wrench::default()), Sensor::new(p, 0.004, 7).sample(&Wrench::default()));
    }

    #[test]
    fn dropouts_hold_the_last_reading_and_age_it() {
        let p = SensorParams { dropout: 0.5, ..Default::default() };
        let mut s = Sensor::new(p, 0.004, 3);
        let mut dropped = 0;
        let mut last = None;
        for k in 0..1000 {
            let w = Wrench::new(k as f64, 0.0, 0.0);
            let r = s.sample(&w);
            if r.age == 0 {
                assert_eq!(r.wrench, w);
                assert_eq!(r.age, 0);
            } else {
                dropped += 1;
                assert_eq!(Some(r.wrench), last);
                assert!(r.age >= 1);
            }
            last = Some(r.wrench);
        }
        assert!((400..600).contains(&dropped), "{dropped} dropped of 1000");
    }

    #[test]
    fn bias_is_added() {
        let p = SensorParams { bias: Wrench::new(0.5, -0.5, 0.01), ..Default::default() };
        let r = Sensor::new(p, 0.004, 0).sample(&Wrench::new(0.0, 10.0, 0.0));
        assert_eq!(r.wrench, Wrench::new(0.5, 9.5, 0.01));
    }
}
