//! The map's edges: corners of neighbouring sweeps linked into chains ([`link`], step 4 of the
//! fusion), each chain of two sweeps or more an [`Edge3d`] with the dihedral its faces'
//! consensus gives ([`edge`]).

use super::corners::Corner3;
use super::crease::{angle_deg, OBLIQUE_REACH};
use super::faces::consensus;
use crate::map::model::{round_deg, round_len};
use crate::map3d::model::Edge3d;
use crate::map3d::Map3dParams;
use crate::math::{Point3, Vector3};

/// A chain of linked corners: (sweep index in y order, corner index).
pub(super) type Chain = Vec<(usize, usize)>;

/// Links the corners of neighbouring sweeps into chains (see the module doc, step 4).
pub(super) fn link(ys: &[f64], corners: &[Vec<Corner3>], p: &Map3dParams) -> Vec<Chain> {
    let mut done: Vec<Chain> = Vec::new();
    let mut open: Vec<Chain> = Vec::new();
    let max_turn = p.link_turn_deg;
    for j in 0..corners.len() {
        let mut next_open: Vec<Chain> = Vec::new();
        let mut taken = vec![false; corners[j].len()];
        let neighbour = j > 0 && (ys[j] - ys[j - 1]).abs() <= 1.5 * p.spacing;
        if neighbour {
            let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
            for (ci, chain) in open.iter().enumerate() {
                let &(sj, sk) = chain.last().expect("chains are not empty");
                let a = &corners[sj][sk];
                for (bk, b) in corners[j].iter().enumerate() {
                    let step = b.position - a.position;
                    let xz = step.x.hypot(step.z);
                    if b.kind != a.kind || step.norm() == 0.0 || step.norm() > OBLIQUE_REACH * p.spacing {
                        continue;
                    }
                    // The direction the edge has so far, or the one its first corner's faces give.
                    let along = if chain.len() >= 2 {
                        let (pj, pk) = chain[chain.len() - 2];
                        Some(a.position - corners[pj][pk].position)
                    } else {
                        a.crease_direction()
                    };
                    let consistent = along.is_none_or(|u| {
                        let t = angle_deg(&step, &u);
                        // A chain's direction has a sense; a crease direction from faces has none.
                        (if chain.len() >= 2 { t } else { t.min(180.0 - t) }) <= max_turn
                    }) && b.crease_direction().is_none_or(|u| {
                        // Nor across the crease the new corner's own faces give.
                        let t = angle_deg(&step, &u);
                        t.min(180.0 - t) <= max_turn
                    });
                    // Beyond link_distance in x–z only along a known direction (an edge at a
                    // small angle to the sweeps: 27 mm per 10 mm spacing at 20°).
                    if consistent && (xz <= p.link_distance * p.spacing || along.is_some()) {
                        pairs.push((step.norm(), ci, bk));
                    }
                }
            }
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let mut used = vec![false; open.len()];
            for (_, ci, bk) in pairs {
                if used[ci] || taken[bk] {
                    continue;
                }
                used[ci] = true;
                taken[bk] = true;
                let mut chain = std::mem::take(&mut open[ci]);
                chain.push((j, bk));
                next_open.push(chain);
            }
        }
        done.extend(open.into_iter().filter(|c| !c.is_empty()));
        for (bk, t) in taken.iter().enumerate() {
            if !t {
                next_open.push(vec![(j, bk)]);
            }
        }
        next_open.sort();
        open = next_open;
    }
    done.extend(open);
    done.retain(|c| c.len() >= 2);
    done.sort();
    done
}

/// An edge from a chain.
pub(super) fn edge(chain: &Chain, corners: &[Vec<Corner3>]) -> Edge3d {
    let cs: Vec<&Corner3> = chain.iter().map(|&(j, k)| &corners[j][k]).collect();
    let before = consensus(cs.iter().map(|c| &c.before));
    let after = consensus(cs.iter().map(|c| &c.after));
    let dihedral = match (before.normal(), after.normal()) {
        (Some(a), Some(b)) => 180.0 - angle_deg(&a, &b),
        // No face samples: the in-sweep turn is all there is.
        _ => 180.0 - cs.iter().map(|c| c.turn_deg).sum::<f64>() / cs.len() as f64,
    };
    let (first, last) = (cs[0].position, cs[cs.len() - 1].position);
    let d = last - first;
    let direction = if d.norm() > 0.0 { d.normalize() } else { Vector3::zeros() };
    let conf = cs.iter().map(|c| c.confidence).sum::<f64>() / cs.len() as f64;
    let span = ((cs.len() - 1) as f64 / 2.0).min(1.0);
    Edge3d {
        kind: cs[0].kind,
        points: cs.iter().map(|c| round_p3(&c.position)).collect(),
        dihedral_deg: round_deg(dihedral.clamp(0.0, 180.0)),
        direction: round_p3(&Point3::from(direction)),
        sweeps: chain.iter().map(|x| x.0).collect(),
        confidence: round_deg((conf * span).clamp(0.0, 1.0)),
    }
}

/// A 3D point with each coordinate rounded as the map file keeps lengths.
pub(super) fn round_p3(p: &Point3) -> [f64; 3] {
    [round_len(p.x), round_len(p.y), round_len(p.z)]
}
