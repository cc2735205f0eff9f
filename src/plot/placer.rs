//! Where labels and legends go so that none covers the data or another label: boxes on the
//! page, the data they keep clear of, and a first-fit placer over candidate positions.
//!
//! A figure (a plot panel in pixels, an SVG drawing in millimetres; y down in both) first
//! tells the [`Placer`] its data: the lines it draws ([`Placer::line`], with their half
//! width), the markers of its corners ([`Placer::marker`]) and any other small marks
//! ([`Placer::obstacle`]). Then each label in turn takes the first of its candidate boxes
//! (around its anchor: [`around`]; along a line: [`along`]) that lies inside the area and
//! touches no data and no label placed before it, and a legend the first free one of its
//! candidates. A label with no free candidate is left out ([`Layout::dropped`]) rather than
//! drawn over something. The candidates come in a fixed order, so the same figure gets the
//! same places.
//!
//! [`Placer::finish`] gives the [`Layout`]: what was placed and what it kept clear of, which
//! the figures' tests check ([`Layout::overlaps`]).

/// An axis-aligned box on the page, `x0 ≤ x1`, `y0 ≤ y1` (y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Left.
    pub x0: f64,
    /// Top.
    pub y0: f64,
    /// Right.
    pub x1: f64,
    /// Bottom.
    pub y1: f64,
}

impl Rect {
    /// The box spanned by two corners (in any order).
    pub fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        Rect { x0: x0.min(x1), y0: y0.min(y1), x1: x0.max(x1), y1: y0.max(y1) }
    }

    /// The square of half side `half` around `c`.
    pub fn around(c: [f64; 2], half: f64) -> Self {
        Rect::new(c[0] - half, c[1] - half, c[0] + half, c[1] + half)
    }

    /// Width.
    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    /// Height.
    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }

    /// The box grown by `d` on every side (shrunk for a negative `d`).
    pub fn inflate(&self, d: f64) -> Rect {
        Rect { x0: self.x0 - d, y0: self.y0 - d, x1: self.x1 + d, y1: self.y1 + d }
    }

    /// The box moved by (dx, dy).
    pub fn shift(&self, dx: f64, dy: f64) -> Rect {
        Rect { x0: self.x0 + dx, y0: self.y0 + dy, x1: self.x1 + dx, y1: self.y1 + dy }
    }

    /// Whether the two boxes share an area (boxes that only touch do not).
    pub fn intersects(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    /// Whether `o` lies inside this box (its edges included).
    pub fn contains(&self, o: &Rect) -> bool {
        o.x0 >= self.x0 && o.x1 <= self.x1 && o.y0 >= self.y0 && o.y1 <= self.y1
    }

    /// Whether the point lies inside this box or on its edge.
    pub fn contains_point(&self, p: [f64; 2]) -> bool {
        p[0] >= self.x0 && p[0] <= self.x1 && p[1] >= self.y0 && p[1] <= self.y1
    }

    /// Whether the segment from `a` to `b` passes through the box (Liang–Barsky clipping).
    pub fn hits_segment(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        if !(a.iter().chain(&b).all(|v| v.is_finite())) {
            return false;
        }
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in
            [(-dx, a[0] - self.x0), (dx, self.x1 - a[0]), (-dy, a[1] - self.y0), (dy, self.y1 - a[1])]
        {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }

    /// The bounding box of finite points, or `None`.
    pub fn bounding(points: impl IntoIterator<Item = [f64; 2]>) -> Option<Rect> {
        let mut r: Option<Rect> = None;
        for p in points.into_iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
            r = Some(match r {
                None => Rect::new(p[0], p[1], p[0], p[1]),
                Some(r) => {
                    Rect { x0: r.x0.min(p[0]), y0: r.y0.min(p[1]), x1: r.x1.max(p[0]), y1: r.y1.max(p[1]) }
                }
            });
        }
        r
    }
}

/// A line the figure draws: its points on the page and half its stroke width.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// The points, in drawing order.
    pub points: Vec<[f64; 2]>,
    /// Half the stroke width, the margin a box keeps from the line's middle.
    pub half_width: f64,
}

impl Line {
    /// Whether the drawn line (its stroke) touches the box.
    pub fn hits(&self, r: &Rect) -> bool {
        let r = r.inflate(self.half_width);
        match self.points.as_slice() {
            [p] => r.contains_point(*p),
            pts => pts.windows(2).any(|w| r.hits_segment(w[0], w[1])),
        }
    }
}

/// A label placed: its text, the point it names and its box.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// What it reads.
    pub text: String,
    /// The point it belongs to.
    pub anchor: [f64; 2],
    /// Its box on the page.
    pub rect: Rect,
}

/// What a figure placed and what it kept clear of, in the figure's page units (see the module
/// documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// The area the labels stay inside.
    pub area: Rect,
    /// The labels placed, in placing order.
    pub labels: Vec<Label>,
    /// The legend's box, inside or outside the area; `None` when there is no legend.
    pub legend: Option<Rect>,
    /// The boxes of the marked corners' markers.
    pub markers: Vec<Rect>,
    /// Other small marks of the data (dots, ticks).
    pub marks: Vec<Rect>,
    /// The lines of the data.
    pub lines: Vec<Line>,
    /// Areas of the data that labels may lie over but the legend may not (a filled map).
    pub fills: Vec<Rect>,
    /// The labels that found no free place and were left out.
    pub dropped: Vec<String>,
}

impl Layout {
    /// Every way the layout breaks its rule, as sentences: a label outside the area, two labels
    /// sharing an area, a label or the legend over a marked corner, a mark or a line, a legend
    /// over a label. Empty when the rule holds.
    pub fn overlaps(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, a) in self.labels.iter().enumerate() {
            if !self.area.contains(&a.rect) {
                out.push(format!("label {:?} leaves the area", a.text));
            }
            for b in &self.labels[i + 1..] {
                if a.rect.intersects(&b.rect) {
                    out.push(format!("labels {:?} and {:?} overlap", a.text, b.text));
                }
            }
        }
        let boxes: Vec<(String, Rect)> = self
            .labels
            .iter()
            .map(|l| (format!("label {:?}", l.text), l.rect))
            .chain(self.legend.map(|r| ("the legend".to_string(), r)))
            .collect();
        for (what, r) in &boxes {
            if self.markers.iter().any(|m| m.intersects(r)) {
                out.push(format!("{what} covers a corner marker"));
            }
            if self.marks.iter().any(|m| m.intersects(r)) {
                out.push(format!("{what} covers a mark"));
            }
            if self.lines.iter().any(|l| l.hits(r)) {
                out.push(format!("{what} covers a line"));
            }
        }
        if let Some(g) = self.legend {
            if self.fills.iter().any(|f| f.intersects(&g)) {
                out.push("the legend covers a filled area".to_string());
            }
            for l in self.labels.iter().filter(|l| l.rect.intersects(&g)) {
                out.push(format!("the legend covers label {:?}", l.text));
            }
        }
        out
    }
}

/// The eight directions a label can sit in from its anchor, counter-clockwise from east.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compass {
    /// Right.
    E,
    /// Above right.
    NE,
    /// Above.
    N,
    /// Above left.
    NW,
    /// Left.
    W,
    /// Below left.
    SW,
    /// Below.
    S,
    /// Below right.
    SE,
}

impl Compass {
    const ALL: [Compass; 8] =
        [Compass::E, Compass::NE, Compass::N, Compass::NW, Compass::W, Compass::SW, Compass::S, Compass::SE];

    /// The direction `k` eighths of a turn counter-clockwise from this one.
    pub fn turn(self, k: i32) -> Compass {
        let i = Compass::ALL.iter().position(|c| *c == self).unwrap_or(0) as i32;
        Compass::ALL[(i + k).rem_euclid(8) as usize]
    }

    /// The unit steps (x, y) of the direction on the page (y down): −1, 0 or 1 each.
    pub fn steps(self) -> (f64, f64) {
        match self {
            Compass::E => (1.0, 0.0),
            Compass::NE => (1.0, -1.0),
            Compass::N => (0.0, -1.0),
            Compass::NW => (-1.0, -1.0),
            Compass::W => (-1.0, 0.0),
            Compass::SW => (-1.0, 1.0),
            Compass::S => (0.0, 1.0),
            Compass::SE => (1.0, 1.0),
        }
    }

    /// The direction nearest to the page vector (dx, dy) (y down); east for a zero vector.
    pub fn of(dx: f64, dy: f64) -> Compass {
        if !(dx.is_finite() && dy.is_finite()) || (dx == 0.0 && dy == 0.0) {
            return Compass::E;
        }
        let a = (-dy).atan2(dx).rem_euclid(std::f64::consts::TAU);
        Compass::ALL[((a / std::f64::consts::FRAC_PI_4).round() as usize) % 8]
    }
}

/// The box of a `size` (w, h) label `gap` away from `anchor` in direction `dir`: beside it,
/// centred on it across the direction.
pub fn beside(anchor: [f64; 2], size: (f64, f64), gap: f64, dir: Compass) -> Rect {
    let (w, h) = size;
    let (sx, sy) = dir.steps();
    let x0 = match sx {
        s if s > 0.0 => anchor[0] + gap,
        s if s < 0.0 => anchor[0] - gap - w,
        _ => anchor[0] - w / 2.0,
    };
    let y0 = match sy {
        s if s > 0.0 => anchor[1] + gap,
        s if s < 0.0 => anchor[1] - gap - h,
        _ => anchor[1] - h / 2.0,
    };
    Rect::new(x0, y0, x0 + w, y0 + h)
}

/// Candidate boxes of a `size` label around `anchor`: the eight directions from `first`
/// (then its neighbours, alternately counter-clockwise and clockwise, ending opposite it),
/// `gap` away, then again on `rings − 1` rings farther out, each a label height and a gap
/// beyond the last.
pub fn around(anchor: [f64; 2], size: (f64, f64), gap: f64, first: Compass, rings: usize) -> Vec<Rect> {
    let mut out = Vec::with_capacity(8 * rings);
    for ring in 0..rings {
        let d = gap + ring as f64 * (size.1 + gap);
        for k in [0, 1, -1, 2, -2, 3, -3, 4] {
            out.push(beside(anchor, size, d, first.turn(k)));
        }
    }
    out
}

/// Candidate boxes of a `size` label of a polyline `pts`: around its points (every point of a
/// short line, else about `samples` of them evenly spread, starting at the one at `start` of
/// the way along) in the eight directions `gap` away, then beyond its two ends along the line's
/// direction there; then the same on `rings − 1` rings farther out, each a label height and a
/// gap beyond the last.
pub fn along(
    pts: &[[f64; 2]],
    size: (f64, f64),
    gap: f64,
    start: f64,
    samples: usize,
    rings: usize,
) -> Vec<Rect> {
    let n = pts.len();
    if n == 0 {
        return Vec::new();
    }
    let count = samples.clamp(1, n);
    let first = ((start.clamp(0.0, 1.0) * (n - 1) as f64).round() as usize).min(n - 1);
    let mut picks: Vec<usize> = Vec::with_capacity(count);
    for k in 0..count {
        let i = (first + k * n / count) % n;
        if !picks.contains(&i) {
            picks.push(i);
        }
    }
    let ends: Vec<([f64; 2], Compass)> = if n >= 2 {
        [(pts[n - 1], pts[n - 2]), (pts[0], pts[1])]
            .iter()
            .map(|(end, prev)| (*end, Compass::of(end[0] - prev[0], end[1] - prev[1])))
            .collect()
    } else {
        Vec::new()
    };
    let mut out = Vec::with_capacity((8 * picks.len() + 6) * rings.max(1));
    for ring in 0..rings.max(1) {
        let d = gap + ring as f64 * (size.1 + gap);
        for &i in &picks {
            for k in [0, 1, -1, 2, -2, 3, -3, 4] {
                out.push(beside(pts[i], size, d, Compass::NE.turn(k)));
            }
        }
        for (end, dir) in &ends {
            for k in [0, 1, -1] {
                out.push(beside(*end, size, d, dir.turn(k)));
            }
        }
    }
    out
}

/// The points of a polyline `pts` at `n` even steps of its length, both ends
/// included.
pub fn spread(pts: &[[f64; 2]], n: usize) -> Vec<[f64; 2]> {
    let seg: Vec<f64> = pts.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).collect();
    let total: f64 = seg.iter().sum();
    if pts.len() < 2 || total.is_nan() || total <= 0.0 {
        return pts.to_vec();
    }
    (0..n)
        .map(|k| {
            let mut d = total * k as f64 / (n - 1).max(1) as f64;
            for (i, s) in seg.iter().enumerate() {
                if d <= *s || i + 1 == seg.len() {
                    let f = if *s > 0.0 { (d / s).min(1.0) } else { 0.0 };
                    return [
                        pts[i][0] + f * (pts[i + 1][0] - pts[i][0]),
                        pts[i][1] + f * (pts[i + 1][1] - pts[i][1]),
                    ];
                }
                d -= s;
            }
            pts[pts.len() - 1]
        })
        .collect()
}

/// Places labels and a legend clear of a figure's data and of each other (see the module
/// documentation).
#[derive(Clone, Debug)]
pub struct Placer {
    area: Rect,
    pad: f64,
    layout: Layout,
}

impl Placer {
    /// A placer of labels inside `area`, which keep `pad` from the data and from each other.
    pub fn new(area: Rect, pad: f64) -> Self {
        Placer {
            area,
            pad,
            layout: Layout {
                area,
                labels: Vec::new(),
                legend: None,
                markers: Vec::new(),
                marks: Vec::new(),
                lines: Vec::new(),
                fills: Vec::new(),
                dropped: Vec::new(),
            },
        }
    }

    /// The area the labels stay inside.
    pub fn area(&self) -> Rect {
        self.area
    }

    /// A line of the data, `half_width` either side of its points (non-finite points split it).
    pub fn line(&mut self, pts: impl IntoIterator<Item = [f64; 2]>, half_width: f64) {
        let mut run: Vec<[f64; 2]> = Vec::new();
        for p in pts {
            if p[0].is_finite() && p[1].is_finite() {
                run.push(p);
            } else if !run.is_empty() {
                self.layout.lines.push(Line { points: std::mem::take(&mut run), half_width });
            }
        }
        if !run.is_empty() {
            self.layout.lines.push(Line { points: run, half_width });
        }
    }

    /// The box of a corner's marker.
    pub fn marker(&mut self, r: Rect) {
        self.layout.markers.push(r);
    }

    /// An area of the data that labels may lie over but the legend may not.
    pub fn fill(&mut self, r: Rect) {
        self.layout.fills.push(r);
    }

    /// The box of another small mark of the data.
    pub fn obstacle(&mut self, r: Rect) {
        self.layout.marks.push(r);
    }

    /// Whether a label in box `r` would lie inside the area and clear of the data and of the
    /// labels and the legend placed so far.
    pub fn is_free(&self, r: &Rect) -> bool {
        self.area.contains(r) && self.clear(r)
    }

    /// Whether the box `r` (grown by the pad) touches no data, no label and not the legend,
    /// wherever it is.
    pub fn clear(&self, r: &Rect) -> bool {
        let l = &self.layout;
        let g = r.inflate(self.pad);
        !(l.labels.iter().any(|o| o.rect.intersects(&g))
            || l.legend.is_some_and(|o| o.intersects(&g))
            || l.markers.iter().any(|o| o.intersects(&g))
            || l.marks.iter().any(|o| o.intersects(&g))
            || l.lines.iter().any(|o| o.hits(&g)))
    }

    /// Places the label `text` of `anchor` in the first free box of `candidates`; `None` (and
    /// the label recorded as dropped) when none is free.
    pub fn label(
        &mut self,
        text: &str,
        anchor: [f64; 2],
        candidates: impl IntoIterator<Item = Rect>,
    ) -> Option<Rect> {
        let spot = candidates.into_iter().find(|r| self.is_free(r));
        match spot {
            Some(rect) => self.layout.labels.push(Label { text: text.to_string(), anchor, rect }),
            None => self.layout.dropped.push(text.to_string()),
        }
        spot
    }

    /// Places the legend in the first box of `candidates` that is free (inside the area) and
    /// covers no filled area; `None` when there is none.
    pub fn legend(&mut self, candidates: impl IntoIterator<Item = Rect>) -> Option<Rect> {
        let l = &self.layout;
        let spot =
            candidates.into_iter().find(|r| self.is_free(r) && !l.fills.iter().any(|f| f.intersects(r)));
        self.layout.legend = spot.or(self.layout.legend);
        spot
    }

    /// Records a legend put outside the area, at `r`.
    pub fn legend_outside(&mut self, r: Rect) {
        self.layout.legend = Some(r);
    }

    /// The layout so far.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The layout.
    pub fn finish(self) -> Layout {
        self.layout
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_meet_boxes_and_segments() {
        let r = Rect::new(0.0, 0.0, 10.0, 5.0);
        assert!(r.intersects(&Rect::new(9.0, 4.0, 20.0, 20.0)));
        assert!(!r.intersects(&Rect::new(10.0, 0.0, 20.0, 5.0)), "touching is not overlapping");
        assert!(r.hits_segment([-5.0, 2.0], [15.0, 2.0]));
        assert!(r.hits_segment([5.0, 2.0], [5.0, 2.5]), "a segment inside");
        assert!(!r.hits_segment([-5.0, -1.0], [15.0, -1.0]));
        assert!(!r.hits_segment([11.0, -5.0], [20.0, 4.0]));
        assert!(r.hits_segment([12.0, -2.0], [-2.0, 12.0]), "a diagonal through a corner region");
        let line = Line { points: vec![[0.0, -1.0], [10.0, -1.0]], half_width: 1.5 };
        assert!(line.hits(&r), "the stroke's width counts");
        assert_eq!(
            Rect::bounding([[1.0, 2.0], [f64::NAN, 0.0], [-1.0, 5.0]]),
            Some(Rect::new(-1.0, 2.0, 1.0, 5.0))
        );
    }

    #[test]
    fn spread_points_are_even_along_the_line() {
        let p = spread(&[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]], 5);
        assert_eq!(p, [[0.0, 0.0], [5.0, 0.0], [10.0, 0.0], [10.0, 5.0], [10.0, 10.0]]);
        assert_eq!(spread(&[[1.0, 1.0]], 4), [[1.0, 1.0]]);
    }

    #[test]
    fn compass_directions_turn_and_are_found() {
        assert_eq!(Compass::E.turn(2), Compass::N);
        assert_eq!(Compass::E.turn(-1), Compass::SE);
        assert_eq!(Compass::of(1.0, -1.0), Compass::NE);
        assert_eq!(Compass::of(0.0, 3.0), Compass::S);
        assert_eq!(Compass::of(0.0, 0.0), Compass::E);
        let b = beside([0.0, 0.0], (4.0, 2.0), 1.0, Compass::NW);
        assert_eq!(b, Rect::new(-5.0, -3.0, -1.0, -1.0));
    }

    #[test]
    fn a_label_takes_the_first_free_place_and_none_overlaps() {
        let mut p = Placer::new(Rect::new(0.0, 0.0, 100.0, 100.0), 0.5);
        p.line([[0.0, 50.0], [100.0, 50.0]], 1.0);
        p.marker(Rect::around([50.0, 50.0], 2.0));
        // Above right is free: taken first.
        let a = p.label("a", [50.0, 50.0], around([50.0, 50.0], (10.0, 4.0), 3.0, Compass::NE, 2)).unwrap();
        assert_eq!(a, beside([50.0, 50.0], (10.0, 4.0), 3.0, Compass::NE));
        // The same place again is taken: the next free one.
        let b = p.label("b", [50.0, 50.0], around([50.0, 50.0], (10.0, 4.0), 3.0, Compass::NE, 2)).unwrap();
        assert_ne!(a, b);
        // East is on the line: never chosen.
        let c = p.label("c", [50.0, 50.0], [beside([50.0, 50.0], (10.0, 4.0), 3.0, Compass::E)]);
        assert!(c.is_none());
        let l = p.finish();
        assert_eq!(l.dropped, ["c"]);
        assert!(l.overlaps().is_empty(), "{:?}", l.overlaps());
    }

    #[test]
    fn overlaps_are_reported() {
        let mut l = Placer::new(Rect::new(0.0, 0.0, 10.0, 10.0), 0.0).finish();
        let label = |t: &str, r| Label { text: t.into(), anchor: [0.0; 2], rect: r };
        l.labels = vec![label("a", Rect::new(1.0, 1.0, 3.0, 2.0)), label("b", Rect::new(2.0, 1.5, 4.0, 3.0))];
        l.markers = vec![Rect::around([3.5, 2.5], 0.2)];
        l.legend = Some(Rect::new(0.0, 0.0, 1.5, 1.5));
        let o = l.overlaps();
        assert!(o.iter().any(|s| s.contains("\"a\" and \"b\"")), "{o:?}");
        assert!(o.iter().any(|s| s.contains("\"b\" covers a corner marker")), "{o:?}");
        assert!(o.iter().any(|s| s.contains("legend covers label \"a\"")), "{o:?}");
    }
}
