//! The frame of a hand-written SVG drawing, the same for the 2D map and the 3D plan view: the
//! viewBox around the data with a margin, a title band above it, a legend column right of it
//! and a footer with the scale bar under it; the document header (XML declaration, `<svg>`,
//! title, description, optional `<defs>`, white background); the title and subtitle; the
//! scale bar; the legend box; and the note of an empty drawing.
//!
//! User units are millimetres, y down. Every size is a multiple of the unit `u`, 1 % of the
//! data's larger side, so that a drawing reads the same at any size.

use super::svg::{escape, num as n, scale_bar_length, FONT};
use crate::plot::placer::Rect;

/// Where everything of a drawing goes (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The data's lower bounds \[mm\] (SVG x and y).
    pub lo: [f64; 2],
    /// The data's upper bounds \[mm\].
    pub hi: [f64; 2],
    /// Whether there was no data (the bounds are then a placeholder).
    pub empty: bool,
    /// The data's width, at least 1 \[mm\].
    pub w: f64,
    /// The unit of every size: 1 % of the data's larger side \[mm\].
    pub u: f64,
    /// The margin around the data \[mm\].
    pub margin: f64,
    /// The font size of the legend, the scale bar and the note \[mm\].
    pub fs: f64,
    /// The height of a legend row \[mm\].
    pub row: f64,
    /// The height of the band that holds the data and the legend \[mm\].
    pub body_h: f64,
    /// The viewBox: x, y, width, height \[mm\].
    pub view: [f64; 4],
}

/// A legend entry's symbol, drawn 6 u wide at the start of its row.
#[derive(Clone, Debug, PartialEq)]
pub enum Symbol {
    /// A line of `colour` and `width` \[mm\], dashed `[on, off]` \[mm\] when given.
    Stroke {
        /// `#rrggbb`.
        colour: String,
        /// Stroke width \[mm\].
        width: f64,
        /// Dash and gap lengths \[mm\].
        dash: Option<[f64; 2]>,
    },
    /// A line ending in the `#arrow` marker of the document's `<defs>`.
    Arrow {
        /// `#rrggbb`.
        colour: String,
        /// Stroke width \[mm\].
        width: f64,
    },
    /// A filled triangle pointing up (a convex corner's marker).
    Triangle {
        /// `#rrggbb`.
        colour: String,
    },
    /// An open circle (a concave corner's marker).
    Ring {
        /// `#rrggbb`.
        colour: String,
    },
    /// A filled rectangle with an outline (an area's colour).
    Swatch {
        /// Fill `#rrggbb` (or `white`).
        fill: String,
        /// Outline `#rrggbb`.
        outline: String,
    },
}

impl Frame {
    /// The frame of data within `bounds` (lo, hi) \[mm\], or of no data (`None`: the
    /// placeholder bounds `blank`), with `legend_rows` legend rows in a column `legend_w` units
    /// wide.
    pub fn new(
        bounds: Option<([f64; 2], [f64; 2])>,
        blank: ([f64; 2], [f64; 2]),
        legend_rows: usize,
        legend_w: f64,
    ) -> Self {
        let ((lo, hi), empty) = match bounds {
            Some(b) => (b, false),
            None => (blank, true),
        };
        let (w, h) = ((hi[0] - lo[0]).max(1.0), (hi[1] - lo[1]).max(1.0));
        let u = w.max(h) / 100.0;
        let margin = 6.0 * u;
        let (title_h, footer_h, legend_w, row) = (8.0 * u, 7.0 * u, legend_w * u, 4.0 * u);
        let body_h = (h + 2.0 * margin).max(legend_rows as f64 * row + 2.0 * margin);
        let view = [
            lo[0] - margin,
            lo[1] - margin - title_h,
            w + 2.0 * margin + legend_w,
            title_h + body_h + footer_h,
        ];
        Frame { lo, hi, empty, w, u, margin, fs: 2.5 * u, row, body_h, view }
    }

    /// The area that labels of the data may take: the data's bounds and their margin (the
    /// legend column and the scale bar are outside it).
    pub fn label_area(&self) -> Rect {
        Rect::new(
            self.lo[0] - self.margin,
            self.lo[1] - self.margin,
            self.hi[0] + self.margin,
            self.hi[1] + self.margin,
        )
    }

    /// The XML declaration, the `<svg>` element, the title, the description `desc`, the
    /// `<defs>` element `defs` when given, and the white background.
    pub fn header(&self, out: &mut impl FnMut(String), title: &str, desc: &str, defs: Option<&str>) {
        let [vx, vy, vw, vh] = self.view;
        out(r#"<?xml version="1.0" encoding="UTF-8" standalone="no"?>"#.into());
        out(format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{}mm" height="{}mm" viewBox="{} {} {} {}">"#,
            n(vw),
            n(vh),
            n(vx),
            n(vy),
            n(vw),
            n(vh)
        ));
        out(format!("<title>{}</title>", escape(title)));
        out(format!("<desc>{}</desc>", escape(desc)));
        if let Some(defs) = defs {
            out(defs.to_string());
        }
        out(format!(
            r#"<rect id="background" x="{}" y="{}" width="{}" height="{}" fill="white"/>"#,
            n(vx),
            n(vy),
            n(vw),
            n(vh)
        ));
    }

    /// The note in the middle of an empty drawing (`<text id="note">`).
    pub fn note(&self, out: &mut impl FnMut(String), text: &str) {
        out(format!(
            r##"<text id="note" x="{}" y="{}" font-family="{FONT}" font-size="{}" text-anchor="middle" fill="#808080">{}</text>"##,
            n((self.lo[0] + self.hi[0]) / 2.0),
            n((self.lo[1] + self.hi[1]) / 2.0),
            n(self.fs),
            escape(text)
        ));
    }

    /// The scale bar under the data, at the left: about a fifth of the data's width, in `ink`.
    pub fn scale_bar(&self, out: &mut impl FnMut(String), ink: &str) {
        let (u, fs) = (self.u, self.fs);
        let (bx, by) = (self.lo[0], self.lo[1] - self.margin + self.body_h + 2.5 * u);
        let (bar, bar_label) = scale_bar_length(self.w / 5.0);
        out(format!(
            r#"<g id="scale-bar" stroke="{ink}" stroke-width="{}" font-family="{FONT}" font-size="{}">"#,
            n(0.25 * u),
            n(fs)
        ));
        out(format!(
            r#"<path d="M{},{} L{},{} M{},{} L{},{} M{},{} L{},{}" fill="none"/>"#,
            n(bx),
            n(by),
            n(bx + bar),
            n(by),
            n(bx),
            n(by - 0.8 * u),
            n(bx),
            n(by + 0.8 * u),
            n(bx + bar),
            n(by - 0.8 * u),
            n(bx + bar),
            n(by + 0.8 * u)
        ));
        out(format!(
            r#"<text x="{}" y="{}" stroke="none" fill="{ink}">{}</text>"#,
            n(bx + bar + 1.5 * u),
            n(by + 0.35 * fs),
            escape(&bar_label)
        ));
        out("</g>".into());
    }

    /// The legend right of the data (`<g id="legend">`): per entry its symbol and its text in
    /// `ink`, a row each from the data's top.
    pub fn legend(&self, out: &mut impl FnMut(String), entries: &[(Symbol, String)], ink: &str) {
        let u = self.u;
        let lx = self.hi[0] + self.margin;
        out(format!(r#"<g id="legend" font-family="{FONT}" font-size="{}">"#, n(self.fs)));
        for (i, (symbol, text)) in entries.iter().enumerate() {
            let y = self.lo[1] + i as f64 * self.row + 0.5 * self.row;
            out(symbol.svg(lx, y, u));
            out(format!(
                r#"<text x="{}" y="{}" fill="{ink}">{}</text>"#,
                n(lx + 6.0 * u + 1.5 * u),
                n(y + 0.35 * self.fs),
                escape(text)
            ));
        }
        out("</g>".into());
    }

    /// The title and the subtitle above the data, in `ink`, and the end of the document.
    pub fn titles(&self, out: &mut impl FnMut(String), title: &str, subtitle: &str, ink: &str) {
        let (x, y, fs) = (self.lo[0], self.view[1] + 4.0 * self.u, self.fs);
        out(format!(
            r#"<text id="title" x="{}" y="{}" font-family="{FONT}" font-size="{}" font-weight="bold" fill="{ink}">{}</text>"#,
            n(x),
            n(y),
            n(1.2 * fs),
            escape(title)
        ));
        out(format!(
            r#"<text id="subtitle" x="{}" y="{}" font-family="{FONT}" font-size="{}" fill="{ink}">{}</text>"#,
            n(x),
            n(y + 1.1 * fs),
            n(0.8 * fs),
            escape(subtitle)
        ));
        out("</svg>".into());
    }
}

impl Symbol {
    /// The symbol's SVG element from `x` on the row's middle `y`, in units `u` \[mm\].
    pub fn svg(&self, x: f64, y: f64, u: f64) -> String {
        let (x1, xm) = (x + 6.0 * u, x + 3.0 * u);
        match self {
            Symbol::Stroke { colour, width, dash } => {
                let dash = match dash {
                    Some([a, b]) => format!(r#" stroke-dasharray="{} {}""#, n(*a), n(*b)),
                    None => String::new(),
                };
                format!(
                    r#"<path d="M{},{} L{},{}" stroke="{colour}" stroke-width="{}"{dash}/>"#,
                    n(x),
                    n(y),
                    n(x1),
                    n(y),
                    n(*width)
                )
            }
            Symbol::Arrow { colour, width } => format!(
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="{}" marker-end="url(#arrow)"/>"#,
                n(x),
                n(y),
                n(x1),
                n(y),
                n(*width)
            ),
            Symbol::Triangle { colour } => format!(
                r#"<path d="M{},{} L{},{} L{},{} z" fill="{colour}"/>"#,
                n(xm),
                n(y - 1.2 * u),
                n(xm + 1.0 * u),
                n(y + 0.6 * u),
                n(xm - 1.0 * u),
                n(y + 0.6 * u)
            ),
            Symbol::Ring { colour } => format!(
                r#"<circle cx="{}" cy="{}" r="{}" fill="none" stroke="{colour}" stroke-width="{}"/>"#,
                n(xm),
                n(y),
                n(1.0 * u),
                n(0.3 * u)
            ),
            Symbol::Swatch { fill, outline } => format!(
                r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{fill}" stroke="{outline}" stroke-width="{}"/>"#,
                n(x),
                n(y - 1.2 * u),
                n(6.0 * u),
                n(2.4 * u),
                n(0.15 * u)
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_box_holds_data_title_legend_and_footer() {
        let f = Frame::new(Some(([0.0, -100.0], [200.0, 0.0])), ([0.0; 2], [1.0; 2]), 3, 40.0);
        assert!(!f.empty);
        assert_eq!(f.u, 2.0);
        let [x, y, w, h] = f.view;
        assert!(
            x < 0.0 && y < -100.0 - 8.0 * f.u && x + w > 200.0 + 40.0 * f.u && y + h > 0.0,
            "{:?}",
            f.view
        );
        let blank = Frame::new(None, ([0.0, -50.0], [100.0, 0.0]), 0, 40.0);
        assert!(blank.empty && blank.lo == [0.0, -50.0]);
        // Many legend rows make the body taller than the data.
        assert!(
            Frame::new(Some(([0.0; 2], [100.0, 10.0])), ([0.0; 2], [1.0; 2]), 30, 40.0).body_h > 30.0 * 4.0
        );
    }

    #[test]
    fn the_legend_writes_one_symbol_and_text_per_entry() {
        let f = Frame::new(Some(([0.0, 0.0], [100.0, 100.0])), ([0.0; 2], [1.0; 2]), 2, 40.0);
        let entries = [
            (
                Symbol::Stroke { colour: "#000000".into(), width: 1.0, dash: Some([1.5, 1.0]) },
                "a & b".to_string(),
            ),
            (Symbol::Swatch { fill: "white".into(), outline: "#808080".into() }, "unexplored".to_string()),
        ];
        let mut s = String::new();
        f.legend(&mut |t| s.push_str(&(t + "\n")), &entries, "#1a1a1a");
        let doc = roxmltree::Document::parse(&s).unwrap();
        let texts: Vec<&str> =
            doc.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text()).collect();
        assert_eq!(texts, ["a & b", "unexplored"]);
        assert!(s.contains(r#"stroke-dasharray="1.500 1.000""#) && s.contains("<rect "), "{s}");
    }
}
