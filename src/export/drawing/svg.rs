//! SVG text as the hand-written drawings write it: numbers with three decimals (1 µm when user
//! units are millimetres), escaped text, path data, the font family, and the 1-2-5 lengths of
//! scale bars.

use crate::export::fixed;

/// The font family of the drawings' text: DejaVu Sans (the plots' bundled font) where the
/// viewer has it, else fonts of about its widths.
pub const FONT: &str = "DejaVu Sans, Verdana, Arial, sans-serif";

/// A number of a drawing: three decimals, never `-0.000`.
pub fn num(v: f64) -> String {
    fixed(v, 3)
}

/// `s` with the five XML special characters escaped (and the control characters XML 1.0
/// forbids, but tab and newlines, as `?`).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

/// The `d` of a path through `pts`: `M x,y L x,y …`, numbers as [`num`].
pub fn path_d(pts: &[[f64; 2]]) -> String {
    let mut d = String::with_capacity(pts.len() * 20);
    for (i, p) in pts.iter().enumerate() {
        d.push_str(if i == 0 { "M" } else { " L" });
        d.push_str(&num(p[0]));
        d.push(',');
        d.push_str(&num(p[1]));
    }
    d
}

/// A length of 1, 2 or 5 × 10^k mm close to `target` \[mm\] (on a log scale), with its label
/// (`100 mm`, `0.05 mm`); 1 mm for a target that is not a positive number.
pub fn scale_bar_length(target: f64) -> (f64, String) {
    let target = if target.is_finite() && target > 0.0 { target } else { 1.0 };
    let k = target.log10().floor() as i32;
    let base = 10f64.powi(k);
    // The mantissa nearest to target/base on a log scale, among 1, 2, 5, 10.
    let r = target / base;
    let m = [1u32, 2, 5, 10]
        .into_iter()
        .min_by(|a, b| {
            let da = (r / f64::from(*a)).ln().abs();
            let db = (r / f64::from(*b)).ln().abs();
            da.total_cmp(&db)
        })
        .unwrap_or(1);
    let (m, k) = if m == 10 { (1, k + 1) } else { (m, k) };
    let label = if k >= 0 {
        format!("{}{} mm", m, "0".repeat(k as usize))
    } else {
        format!("0.{}{} mm", "0".repeat((-k - 1) as usize), m)
    };
    (f64::from(m) * 10f64.powi(k), label)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_bar_is_one_two_or_five() {
        assert_eq!(scale_bar_length(88.0), (100.0, "100 mm".into()));
        assert_eq!(scale_bar_length(40.0), (50.0, "50 mm".into()));
        assert_eq!(scale_bar_length(2.3), (2.0, "2 mm".into()));
        assert_eq!(scale_bar_length(0.3).1, "0.2 mm");
        assert_eq!(scale_bar_length(0.04).1, "0.05 mm");
        assert_eq!(scale_bar_length(7.9).1, "10 mm");
        assert_eq!(scale_bar_length(f64::NAN).1, "1 mm");
    }

    #[test]
    fn text_is_escaped_and_paths_have_three_decimals() {
        assert_eq!(escape("a<b & \"c\" 'd'\u{1}"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;?");
        assert_eq!(path_d(&[[0.0, -0.0001], [1.5, 2.0]]), "M0.000,0.000 L1.500,2.000");
    }
}
