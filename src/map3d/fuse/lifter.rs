//! Lifting a sweep's 2D points into 3D ([`Lifter`]): each by the contact sample whose 2D point
//! is nearest it, found in an index of cells.

use crate::map3d::sweep::Contact3d;
use crate::math::{Point, Point3};
use std::collections::HashMap;

/// The cell of the index that lifts 2D points \[m\].
const LIFT_CELL: f64 = 0.002;

/// Finds the contact sample whose 2D point is nearest a 2D point.
pub(super) struct Lifter<'a> {
    contacts: &'a [Contact3d],
    cells: HashMap<(i64, i64), Vec<u32>>,
}

impl<'a> Lifter<'a> {
    pub(super) fn new(contacts: &'a [Contact3d]) -> Self {
        let mut cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        for (k, c) in contacts.iter().enumerate() {
            cells.entry(cell(c.planar)).or_default().push(k as u32);
        }
        Lifter { contacts, cells }
    }

    /// The nearest sample to `q` (ties to the earlier), searching rings of cells outward.
    fn nearest(&self, q: Point) -> Option<&'a Contact3d> {
        if self.contacts.is_empty() {
            return None;
        }
        let (ci, cj) = cell(q);
        let mut best: Option<(f64, u32)> = None;
        for ring in 0i64..64 {
            for di in -ring..=ring {
                for dj in -ring..=ring {
                    if di.abs() != ring && dj.abs() != ring {
                        continue;
                    }
                    for &k in self.cells.get(&(ci + di, cj + dj)).into_iter().flatten() {
                        let d = (self.contacts[k as usize].planar - q).norm_squared();
                        if best.is_none_or(|(bd, bk)| d < bd || (d == bd && k < bk)) {
                            best = Some((d, k));
                        }
                    }
                }
            }
            // Everything in the rings so far is within ring·cell; nothing outside is nearer
            // than that.
            if let Some((d, _)) = best {
                if d.sqrt() <= ring as f64 * LIFT_CELL {
                    break;
                }
            }
        }
        let best = best.or_else(|| {
            // Farther than the rings reach: all of them.
            self.contacts
                .iter()
                .enumerate()
                .map(|(k, c)| ((c.planar - q).norm_squared(), k as u32))
                .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
        });
        best.map(|(_, k)| &self.contacts[k as usize])
    }

    /// The 3D contact point of the 2D point `q` of a sweep at `y`.
    pub(super) fn lift(&self, q: Point, y: f64) -> Point3 {
        match self.nearest(q) {
            Some(c) => Point3::new(q.x + c.point.x - c.planar.x, c.point.y, q.y + c.point.z - c.planar.y),
            None => Point3::new(q.x, y, q.y),
        }
    }
}

fn cell(p: Point) -> (i64, i64) {
    ((p.x / LIFT_CELL).floor() as i64, (p.y / LIFT_CELL).floor() as i64)
}
