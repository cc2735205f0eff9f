//! Materials and the contact law both simulators share, the 2D roller's and the 3D tool's:
//! the penalty normal force of a [`Material`] and the regularised rolling resistance, one
//! definition each ([`Material::normal_force`], [`rolling_slip`], [`FRICTION_REGULARISATION`]);
//! the 2D and 3D contact geometry stay in `crate::sim::contact` and `crate::sim3d::contact`.
//! A material in a scene file (2D or 3D) is read and checked here too ([`parse_material`]).
//!
//! Force per contact (normal n from the surface to the tool, penetration δ ≥ 0, its rate δ̇):
//! F_n = max(0, k·δ + c·δ̇), never pulling; plus a rolling resistance opposing the tangential
//! velocity v_t, F_t = −μ·F_n·tanh(|v_t| / v_reg) along v_t, regularised so that it is smooth
//! through v_t = 0.

use crate::error::Result;
use crate::input::fields::{at_most, did_you_mean, non_negative, positive, BadFn, Fields};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// The stiffest surface the simulator is rated for \[N/m\].
pub const MAX_STIFFNESS: f64 = 1.0e6;
/// The largest surface damping \[N·s/m\] (beyond it the damper alone would stop the roller).
pub const MAX_DAMPING: f64 = 1.0e5;

/// Tangential speed below which the rolling resistance fades out \[m/s\] (v_reg).
pub const FRICTION_REGULARISATION: f64 = 1e-3;
/// Contacts of the tool with one solid whose normals are closer than this are one patch of its
/// surface \[deg\]: only the deepest counts (fine facets feel smooth).
pub const MERGE_ANGLE_DEG: f64 = 15.0;

/// A contact as [`merge_patches`] sees it, in 2D or 3D: its depth, and how its normal lies
/// against another's.
pub trait Patch: Copy {
    /// Penetration depth δ ≥ 0 \[m\].
    fn depth(&self) -> f64;
    /// The cosine between this contact's unit normal and `other`'s.
    fn facing(&self, other: &Self) -> f64;
}

/// Keeps of `found` (one solid's contacts) those not shadowed by a deeper one within
/// [`MERGE_ANGLE_DEG`] (ties: the first), appending them to `out`: one contact per patch of
/// surface.
pub fn merge_patches<C: Patch>(found: &[C], out: &mut Vec<C>) {
    let cos = MERGE_ANGLE_DEG.to_radians().cos();
    for (i, a) in found.iter().enumerate() {
        let shadowed = found.iter().enumerate().any(|(j, b)| {
            j != i && a.facing(b) > cos && (b.depth() > a.depth() || (b.depth() == a.depth() && j < i))
        });
        if !shadowed {
            out.push(*a);
        }
    }
}

/// Contact properties of a surface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Penalty stiffness of the surface \[N/m\]: the dent under a normal force F is F / stiffness.
    pub stiffness: f64,
    /// Penalty damping \[N·s/m\] (the damping force never pulls the tool onto the surface).
    pub damping: f64,
    /// Coefficient of the roller's rolling resistance on this surface (tangential force over
    /// normal force, dimensionless). Not the Coulomb sliding coefficient: the roller rolls.
    pub friction: f64,
}

impl Material {
    /// Hard wood (the paper's stool): 1e5 N/m, a 10 N push dents it 0.1 mm.
    pub const WOOD: Material = Material { stiffness: 1.0e5, damping: 300.0, friction: 0.01 };
    /// Rigid box board (the triangular box): 5e4 N/m.
    pub const BOXBOARD: Material = Material { stiffness: 5.0e4, damping: 200.0, friction: 0.015 };
    /// Soft cardboard (the rectangular box, the softest): 3e3 N/m, a 10 N push dents it 3.3 mm.
    pub const CARDBOARD: Material = Material { stiffness: 3.0e3, damping: 40.0, friction: 0.02 };
    /// Steel: 1e6 N/m, the stiffest the simulator is rated for.
    pub const STEEL: Material = Material { stiffness: 1.0e6, damping: 1000.0, friction: 0.005 };
    /// Foam: 1e3 N/m.
    pub const FOAM: Material = Material { stiffness: 1.0e3, damping: 20.0, friction: 0.03 };

    /// The named materials a scene file may refer to.
    pub const NAMED: [(&'static str, Material); 5] = [
        ("wood", Material::WOOD),
        ("boxboard", Material::BOXBOARD),
        ("cardboard", Material::CARDBOARD),
        ("steel", Material::STEEL),
        ("foam", Material::FOAM),
    ];

    /// The named material `name`, if there is one.
    pub fn named(name: &str) -> Option<Material> {
        Material::NAMED.iter().find(|(n, _)| *n == name).map(|(_, m)| *m)
    }

    /// The name of this material if it is one of [`Material::NAMED`].
    pub fn name(&self) -> Option<&'static str> {
        Material::NAMED.iter().find(|(_, m)| m == self).map(|(n, _)| *n)
    }
}

impl Material {
    /// The normal force of the penalty contact at penetration `depth` \[m\] deepening at
    /// `depth_rate` \[m/s\]: k·δ + c·δ̇, never pulling (≥ 0) \[N\].
    pub fn normal_force(&self, depth: f64, depth_rate: f64) -> f64 {
        (self.stiffness * depth + self.damping * depth_rate).max(0.0)
    }
}

/// A material of a scene file at `at`: a name ([`Material::NAMED`]) or
/// `{stiffness, damping, friction}`, checked ([`check_material`]).
///
/// # Errors
/// `bad` naming the field and the reason (an unknown name lists the known ones).
pub fn parse_material(v: Value, at: &str, bad: &BadFn) -> Result<Material> {
    if let Some(name) = v.as_str() {
        let known: Vec<&str> = Material::NAMED.iter().map(|(n, _)| *n).collect();
        return Material::named(name).ok_or_else(|| {
            let hint =
                did_you_mean(name, &known).map(|s| format!("did you mean `{s}`? ")).unwrap_or_default();
            bad(at, format!("unknown material `{name}` ({hint}known: {})", known.join(", ")))
        });
    }
    let mut f = Fields::new(&v, at, bad)?;
    let m =
        Material { stiffness: f.num("stiffness")?, damping: f.num("damping")?, friction: f.num("friction")? };
    f.finish()?;
    check_material(&m).map_err(|(fld, r)| bad(&format!("{at}.{fld}"), r))?;
    Ok(m)
}

/// Checks a material: a positive stiffness up to [`MAX_STIFFNESS`], a damping in
/// [0, [`MAX_DAMPING`]], a rolling resistance in [0, 1).
///
/// # Errors
/// The field (`stiffness`) and why.
pub fn check_material(m: &Material) -> std::result::Result<(), (String, String)> {
    positive(m.stiffness).map_err(|r| ("stiffness".to_string(), r))?;
    if m.stiffness > MAX_STIFFNESS {
        return Err((
            "stiffness".into(),
            format!(
                "{} N/m is above {MAX_STIFFNESS:e} N/m, the stiffest the simulator is rated for",
                m.stiffness
            ),
        ));
    }
    non_negative(m.damping)
        .and_then(|_| at_most(m.damping, MAX_DAMPING))
        .map_err(|r| ("damping".to_string(), r))?;
    non_negative(m.friction).map_err(|r| ("friction".to_string(), r))?;
    if m.friction >= 1.0 {
        return Err(("friction".into(), format!("{} is not a rolling resistance (must be < 1)", m.friction)));
    }
    Ok(())
}

/// The rolling resistance's factor at tangential speed `v` \[m/s\] (signed in 2D, the speed in
/// 3D): tanh(v / v_reg), smooth through 0; once the tool rolls (|v| ≥ 19.6 v_reg, where the f64
/// nearest tanh is ±1) ±1, answered without the division or the call, which on a rolling
/// roller is nearly always.
pub fn rolling_slip(v: f64) -> f64 {
    if v.abs() >= 19.6 * FRICTION_REGULARISATION {
        1f64.copysign(v)
    } else {
        saturating_tanh(v / FRICTION_REGULARISATION)
    }
}

/// Beyond this |x| the f64 nearest tanh(x) is ±1: 1 − tanh(x) ≈ 2e^(−2x) is under half the
/// spacing of the f64s below 1 (2^−54) once x > 19.06.
const TANH_SATURATES: f64 = 19.5;

/// tanh(x), with the saturated ends answered as ±1 without calling the library: the same f64s
/// (test `saturating_tanh_is_tanh`).
fn saturating_tanh(x: f64) -> f64 {
    if x.abs() >= TANH_SATURATES {
        1f64.copysign(x)
    } else {
        x.tanh()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturating_tanh_is_tanh() {
        let mut x = TANH_SATURATES;
        while x < 1e3 {
            assert_eq!(saturating_tanh(x).to_bits(), x.tanh().to_bits(), "x = {x}");
            assert_eq!(saturating_tanh(-x).to_bits(), (-x).tanh().to_bits(), "x = {}", -x);
            x = x * 1.0001 + 1e-9;
        }
        for x in [0.0, -0.0, 1e-300, 0.3, -2.0, 19.0, 19.49] {
            assert_eq!(saturating_tanh(x).to_bits(), x.tanh().to_bits(), "x = {x}");
        }
        assert_eq!(saturating_tanh(f64::INFINITY), 1.0);
    }

    #[test]
    fn the_law_by_hand() {
        let m = Material::WOOD;
        // 1 mm into wood at rest: 1e5 N/m · 1e-3 m = 100 N; leaving at 1 m/s: 100 − 300 < 0 → 0.
        assert_eq!(m.normal_force(1e-3, 0.0), 100.0);
        assert_eq!(m.normal_force(1e-3, -1.0), 0.0);
        assert_eq!(m.normal_force(-1e-3, 0.0), 0.0);
        // Rolling at 2 cm/s: saturated; at v_reg/2: tanh(0.5); symmetric.
        assert_eq!(rolling_slip(0.02), 1.0);
        assert_eq!(rolling_slip(-0.02), -1.0);
        assert_eq!(rolling_slip(5e-4), 0.5f64.tanh());
        assert_eq!(rolling_slip(0.0), 0.0);
    }
}
