//! The roller's lever arm from the torques: a free-rolling roller takes its contact force
//! through its axis a, so the torque about the sensor origin is τ = a × F (+ a constant c, what
//! bias is left), fitted by least squares over the contact samples ([`Lever`]); directions the
//! data do not show keep the prior's component; a second pass drops the samples whose residual
//! is over 4× the median ([`robust_fit`]).

use super::{OBSERVABLE, OBSERVABLE_SE_M, READY_SE_M};
use crate::math::{na, Vector3, Wrench6};

/// A lever arm and a constant torque: τ = a × F + c.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeverFit {
    /// The roller axis in the sensor frame \[m\].
    pub a: Vector3,
    /// The constant torque (what is left of the bias: τ₀ − a × F₀) \[N·m\].
    pub c: Vector3,
}

impl LeverFit {
    /// The torque residual of a sample.
    pub fn residual(&self, w: &Wrench6) -> f64 {
        (w.torque - self.a.cross(&w.force) - self.c).norm()
    }
}

/// The least squares of τ = a × F + c over contact samples: a free-rolling roller takes its
/// contact force through its axis a; c takes up a constant bias (a torque bias τ₀ and the
/// moment a × F₀ of a force bias), so that an untared or drifting sensor does not bend the
/// estimate. For a given a the best c is the mean of τ − a × F, so a solves the centred problem
/// N a = Σ ΔF × Δτ, N = Σ (|ΔF|² I − ΔF ΔFᵀ), with ΔF = F − F̄ and Δτ = τ − τ̄; the sums are
/// kept, not the samples.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Lever {
    n: f64,
    sf: Vector3,
    st: Vector3,
    sff: na::Matrix3<f64>,
    sf2: f64,
    sft: Vector3,
    stt: f64,
}

impl Lever {
    pub(super) fn add(&mut self, w: &Wrench6) {
        let (f, t) = (w.force, w.torque);
        self.n += 1.0;
        self.sf += f;
        self.st += t;
        self.sff += f * f.transpose();
        self.sf2 += f.norm_squared();
        self.sft += f.cross(&t);
        self.stt += t.norm_squared();
    }

    pub(super) fn count(&self) -> u64 {
        self.n as u64
    }

    /// The centred normal equations: N and its right-hand side.
    pub(super) fn centred(&self) -> (na::Matrix3<f64>, Vector3) {
        let (fm, tm) = (self.sf / self.n, self.st / self.n);
        let n = na::Matrix3::identity() * (self.sf2 - self.n * fm.norm_squared())
            - (self.sff - fm * fm.transpose() * self.n);
        (n, self.sft - fm.cross(&tm) * self.n)
    }

    /// The fit at lever arm `a` (its best c) and its RMS residual.
    pub(super) fn residual_at(&self, a: &Vector3) -> Option<(LeverFit, f64)> {
        if self.n < 1.0 {
            return None;
        }
        let (n, rhs) = self.centred();
        let tm = self.st / self.n;
        let dtt = self.stt - self.n * tm.norm_squared();
        let s = dtt - 2.0 * a.dot(&rhs) + a.dot(&(n * a));
        let c = tm - a.cross(&(self.sf / self.n));
        Some((LeverFit { a: *a, c }, (s.max(0.0) / self.n).sqrt()))
    }

    pub(super) fn residual(&self, fit: &LeverFit) -> Option<f64> {
        self.residual_at(&fit.a).map(|r| r.1)
    }

    /// The least-squares fit; directions the data do not show (see [`OBSERVABLE`] and
    /// [`OBSERVABLE_SE_M`]) keep the prior's lever arm. Returns the fit and those directions.
    pub(super) fn solve(&self, prior: &Vector3) -> (LeverFit, Vec<Vector3>) {
        self.solve_within(prior, OBSERVABLE_SE_M)
    }

    /// [`Lever::solve`] with directions whose standard error is above `se_max` \[m\] weak.
    pub(super) fn solve_within(&self, prior: &Vector3, se_max: f64) -> (LeverFit, Vec<Vector3>) {
        let (n, rhs) = self.centred();
        let eig = n.symmetric_eigen();
        let top = eig.eigenvalues.max();
        let r = rhs - n * prior;
        let dirs: Vec<(Vector3, f64)> =
            (0..3).map(|i| (eig.eigenvectors.column(i).into(), eig.eigenvalues[i])).collect();
        let fit = |seen: &dyn Fn(f64) -> bool| {
            let mut a = *prior;
            for (e, l) in &dirs {
                if seen(*l) {
                    a += e * (e.dot(&r) / l);
                }
            }
            a
        };
        // The directions seen well enough to fit, then those the residual leaves uncertain.
        let strong = |l: f64| top > 0.0 && l >= OBSERVABLE * top;
        let rms = self.residual_at(&fit(&strong)).map(|x| x.1).unwrap_or(f64::INFINITY);
        let seen = |l: f64| strong(l) && rms <= se_max * l.sqrt();
        let a = fit(&seen);
        let weak = dirs.iter().filter(|(_, l)| !seen(*l)).map(|(e, _)| *e).collect();
        let c = if self.n > 0.0 { (self.st - a.cross(&self.sf)) / self.n } else { Vector3::zeros() };
        (LeverFit { a, c }, weak)
    }

    pub(super) fn observable(&self) -> bool {
        self.n >= 1.0 && self.solve_within(&Vector3::zeros(), READY_SE_M).1.is_empty()
    }
}

/// The robust fit of the contact samples `contact`: the least squares, then again without the
/// samples whose residual is over 4× the median (transients at corners). Returns the fit, the
/// directions the data do not show, the RMS residual and the sums kept.
pub(super) fn robust_fit(contact: &[Wrench6], prior: &Vector3) -> (LeverFit, Vec<Vector3>, f64, Lever) {
    let mut all = Lever::default();
    contact.iter().for_each(|w| all.add(w));
    let (first, _) = all.solve(prior);
    let res: Vec<f64> = contact.iter().map(|w| first.residual(w)).collect();
    let mut sorted = res.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    let gate = (4.0 * median).max(1e-6);
    let mut kept = Lever::default();
    for (w, r) in contact.iter().zip(&res) {
        if *r <= gate {
            kept.add(w);
        }
    }
    let (fit, weak) = kept.solve(prior);
    let rms = kept.residual(&fit).unwrap_or(0.0);
    (fit, weak, rms, kept)
}
