//! The JSON messages of haptimap's own logs (`haptimap.WrenchStamped`, `foxglove.PoseInFrame`),
//! decoded into [`WrenchMsg`] and [`PoseMsg`].
//!
//! A message in exactly the layout this crate's writer gives it (its keys in order, no
//! whitespace, a frame id without escapes) is read by a template: the literal
//! bytes between the values compared, each number checked against JSON's grammar and parsed in
//! place (`fast_float2` rounds correctly, as serde_json does with `float_roundtrip`: the same
//! f64s, which the tests check bit for bit). Any other message — another writer's layout, keys
//! in another order, spaces, escapes, numbers out of range — is decoded in full by serde_json,
//! so the two give the same values and the same refusals.

use super::message::{PoseMsg, WrenchMsg};
use serde::Deserialize;

/// A JSON time of haptimap's logs: seconds and nanoseconds.
#[derive(Deserialize)]
pub(crate) struct JTime {
    sec: i64,
    nsec: i64,
}
/// A JSON 3-vector of haptimap's logs.
#[derive(Deserialize)]
pub(crate) struct JV3 {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}
#[derive(Deserialize)]
struct JQ {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}
#[derive(Deserialize)]
struct JWrench {
    timestamp: JTime,
    force: JV3,
    torque: JV3,
}
#[derive(Deserialize)]
struct JPose {
    position: JV3,
    orientation: JQ,
}
#[derive(Deserialize)]
struct JPoseInFrame {
    timestamp: JTime,
    pose: JPose,
}

/// A JSON time in nanoseconds (saturating).
pub(crate) fn stamp(t: &JTime) -> i64 {
    t.sec.saturating_mul(1_000_000_000).saturating_add(t.nsec)
}

fn stamp_of(sec: i64, nsec: i64) -> i64 {
    sec.saturating_mul(1_000_000_000).saturating_add(nsec)
}

/// A haptimap log's wrench message (JSON, `haptimap.WrenchStamped`).
///
/// # Errors
/// serde_json's message when it does not decode.
pub fn json_wrench(data: &[u8]) -> std::result::Result<WrenchMsg, String> {
    if let Some(([sec, nsec], [fx, fy, fz, tx, ty, tz])) = WRENCH.read::<6>(data) {
        let (force, torque) = ([fx, fy, fz], [tx, ty, tz]);
        return Ok(WrenchMsg { stamp: stamp_of(sec, nsec), force, torque, in_sensor_frame: true });
    }
    let j: JWrench = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    Ok(WrenchMsg {
        stamp: stamp(&j.timestamp),
        force: [j.force.x, j.force.y, j.force.z],
        torque: [j.torque.x, j.torque.y, j.torque.z],
        in_sensor_frame: true,
    })
}

/// A haptimap log's pose message (JSON, `foxglove.PoseInFrame`).
///
/// # Errors
/// serde_json's message when it does not decode.
pub fn json_pose(data: &[u8]) -> std::result::Result<PoseMsg, String> {
    if let Some(([sec, nsec], [x, y, z, qx, qy, qz, qw])) = POSE.read::<7>(data) {
        return Ok(PoseMsg {
            stamp: stamp_of(sec, nsec),
            position: [x, y, z],
            orientation: [qx, qy, qz, qw],
        });
    }
    let j: JPoseInFrame = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    let (p, o) = (j.pose.position, j.pose.orientation);
    Ok(PoseMsg { stamp: stamp(&j.timestamp), position: [p.x, p.y, p.z], orientation: [o.x, o.y, o.z, o.w] })
}

/// One piece of a [`Template`].
#[derive(Clone, Copy)]
enum Part {
    /// These bytes, exactly.
    Lit(&'static [u8]),
    /// A JSON integer that fits an i64.
    Int,
    /// A JSON number, as the nearest f64 (finite).
    Num,
    /// A string's contents up to its closing quote, with no escape and no control character.
    Str,
}

/// The layout of a message as this crate's writer writes it: two integers (the stamp's seconds
/// and nanoseconds), then the numbers, between literal bytes.
struct Template(&'static [Part]);

use Part::{Int, Lit, Num, Str};

/// `haptimap.WrenchStamped` as `log::writer` writes it.
const WRENCH: Template = Template(&[
    Lit(br#"{"timestamp":{"sec":"#),
    Int,
    Lit(br#","nsec":"#),
    Int,
    Lit(br#"},"frame_id":""#),
    Str,
    Lit(br#"","force":{"x":"#),
    Num,
    Lit(br#","y":"#),
    Num,
    Lit(br#","z":"#),
    Num,
    Lit(br#"},"torque":{"x":"#),
    Num,
    Lit(br#","y":"#),
    Num,
    Lit(br#","z":"#),
    Num,
    Lit(b"}}"),
]);

/// `foxglove.PoseInFrame` as `log::writer` writes it.
const POSE: Template = Template(&[
    Lit(br#"{"timestamp":{"sec":"#),
    Int,
    Lit(br#","nsec":"#),
    Int,
    Lit(br#"},"frame_id":""#),
    Str,
    Lit(br#"","pose":{"position":{"x":"#),
    Num,
    Lit(br#","y":"#),
    Num,
    Lit(br#","z":"#),
    Num,
    Lit(br#"},"orientation":{"x":"#),
    Num,
    Lit(br#","y":"#),
    Num,
    Lit(br#","z":"#),
    Num,
    Lit(br#","w":"#),
    Num,
    Lit(b"}}}"),
]);

impl Template {
    /// The two integers and `N` numbers of `data`, when `data` is exactly in this layout (to its
    /// last byte); `None` otherwise (the caller then decodes it in full).
    fn read<const N: usize>(&self, data: &[u8]) -> Option<([i64; 2], [f64; N])> {
        let (mut ints, mut nums) = ([0i64; 2], [0.0; N]);
        let (mut ni, mut nn, mut at) = (0, 0, 0);
        for part in self.0 {
            match *part {
                Lit(bytes) => {
                    if !data.get(at..)?.starts_with(bytes) {
                        return None;
                    }
                    at += bytes.len();
                }
                Int => {
                    let (v, n) = integer_at(&data[at..])?;
                    *ints.get_mut(ni)? = v;
                    (ni, at) = (ni + 1, at + n);
                }
                Num => {
                    let (v, n) = number_at(&data[at..])?;
                    *nums.get_mut(nn)? = v;
                    (nn, at) = (nn + 1, at + n);
                }
                Str => {
                    let n = memchr::memchr(b'"', &data[at..])?;
                    let s = &data[at..at + n];
                    if s.iter().any(|&b| b == b'\\' || b < 0x20)
                        || (!s.is_ascii() && std::str::from_utf8(s).is_err())
                    {
                        return None;
                    }
                    at += n;
                }
            }
        }
        (at == data.len() && ni == 2 && nn == N).then_some((ints, nums))
    }
}

/// The JSON integer at the start of `s` (`-?(0|[1-9][0-9]*)`, not followed by a fraction or an
/// exponent) and its length, when it fits an i64. One pass over its digits.
fn integer_at(s: &[u8]) -> Option<(i64, usize)> {
    let neg = s.first() == Some(&b'-');
    let mut i = usize::from(neg);
    let first = *s.get(i)?;
    if !first.is_ascii_digit() || (first == b'0' && s.get(i + 1).is_some_and(u8::is_ascii_digit)) {
        return None;
    }
    let mut v: i64 = 0;
    while let Some(&d) = s.get(i).filter(|d| d.is_ascii_digit()) {
        let d = i64::from(d - b'0');
        v = v.checked_mul(10)?;
        v = if neg { v.checked_sub(d)? } else { v.checked_add(d)? };
        i += 1;
    }
    (!matches!(s.get(i), Some(b'.' | b'e' | b'E'))).then_some((v, i))
}

/// The JSON number at the start of `s` as the nearest f64 (finite), and its length: parsed by
/// `fast_float2` in one pass, then held to JSON's grammar where `fast_float2`'s is wider (a
/// sign, a leading dot, `inf`, leading zeros, a dot with no digit after it).
fn number_at(s: &[u8]) -> Option<(f64, usize)> {
    let (v, n): (f64, usize) = fast_float2::parse_partial(s).ok()?;
    let span = &s[..n];
    let digits = span.strip_prefix(b"-").unwrap_or(span);
    let (&first, rest) = digits.split_first()?;
    let leading_zero = first == b'0' && rest.first().is_some_and(u8::is_ascii_digit);
    if !first.is_ascii_digit() || leading_zero || !v.is_finite() {
        return None;
    }
    if let Some(dot) = memchr::memchr(b'.', span) {
        if !span.get(dot + 1).is_some_and(u8::is_ascii_digit) {
            return None;
        }
    }
    Some((v, n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn n(x: f64) -> String {
        serde_json::to_string(&x).unwrap()
    }

    fn wrench_text(sec: i64, nsec: i64, v: &[f64; 6]) -> String {
        format!(
            "{{\"timestamp\":{{\"sec\":{sec},\"nsec\":{nsec}}},\"frame_id\":\"ft_sensor\",\"force\":{{\"x\":{},\"y\":{},\"z\":{}}},\"torque\":{{\"x\":{},\"y\":{},\"z\":{}}}}}",
            n(v[0]), n(v[1]), n(v[2]), n(v[3]), n(v[4]), n(v[5])
        )
    }

    fn pose_text(sec: i64, nsec: i64, v: &[f64; 7]) -> String {
        format!(
            "{{\"timestamp\":{{\"sec\":{sec},\"nsec\":{nsec}}},\"frame_id\":\"world\",\"pose\":{{\"position\":{{\"x\":{},\"y\":{},\"z\":{}}},\"orientation\":{{\"x\":{},\"y\":{},\"z\":{},\"w\":{}}}}}}}",
            n(v[0]), n(v[1]), n(v[2]), n(v[3]), n(v[4]), n(v[5]), n(v[6])
        )
    }

    /// serde_json's decoding of a wrench message, the reference.
    fn serde_wrench(text: impl AsRef<[u8]>) -> Result<WrenchMsg, String> {
        let j: JWrench = serde_json::from_slice(text.as_ref()).map_err(|e| e.to_string())?;
        Ok(WrenchMsg {
            stamp: stamp(&j.timestamp),
            force: [j.force.x, j.force.y, j.force.z],
            torque: [j.torque.x, j.torque.y, j.torque.z],
            in_sensor_frame: true,
        })
    }

    fn bits(w: &WrenchMsg) -> (i64, Vec<u64>) {
        (w.stamp, w.force.iter().chain(&w.torque).map(|x| x.to_bits()).collect())
    }

    proptest! {
        /// The template reads the writer's layout to serde_json's f64s, bit for bit.
        #[test]
        fn the_template_reads_serde_jsons_numbers(
            v in proptest::array::uniform6(any::<f64>().prop_filter("finite", |x| x.is_finite())),
            sec in any::<i64>(), nsec in any::<i64>(),
        ) {
            let text = wrench_text(sec, nsec, &v);
            prop_assert!(WRENCH.read::<6>(text.as_bytes()).is_some(), "the writer's layout: {}", text);
            let fast = json_wrench(text.as_bytes()).unwrap();
            prop_assert_eq!(bits(&fast), bits(&serde_wrench(&text).unwrap()));
        }

        #[test]
        fn the_template_reads_serde_jsons_poses(
            v in proptest::array::uniform7(any::<f64>().prop_filter("finite", |x| x.is_finite())),
            sec in 0i64..4_000_000_000, nsec in 0i64..1_000_000_000,
        ) {
            let text = pose_text(sec, nsec, &v);
            let p = json_pose(text.as_bytes()).unwrap();
            let j: JPoseInFrame = serde_json::from_str(&text).unwrap();
            let theirs = [j.pose.position.x, j.pose.position.y, j.pose.position.z,
                j.pose.orientation.x, j.pose.orientation.y, j.pose.orientation.z, j.pose.orientation.w];
            let ours: Vec<f64> = p.position.iter().chain(&p.orientation).copied().collect();
            prop_assert_eq!(p.stamp, stamp(&j.timestamp));
            for (a, b) in ours.iter().zip(theirs) {
                prop_assert_eq!(a.to_bits(), b.to_bits());
            }
        }

        /// Any text at all decodes as serde_json decodes it: the same values, or an error both
        /// times.
        #[test]
        fn any_text_decodes_as_serde_json_does(cut in 0usize..200, byte in any::<u8>(), at in 0usize..200) {
            let mut text = wrench_text(1_767_225_600, 4_000_000, &[0.5, -1e-3, 10.0, 0.0, -2.5e-7, 1e300]).into_bytes();
            if at < text.len() {
                text[at] = byte;
            }
            text.truncate(text.len().saturating_sub(cut % 8));
            let ours = json_wrench(&text).map(|w| bits(&w));
            let theirs = serde_wrench(&text).map(|w| bits(&w));
            prop_assert_eq!(ours.is_ok(), theirs.is_ok(), "{:?}", String::from_utf8_lossy(&text));
            if let (Ok(a), Ok(b)) = (ours, theirs) {
                prop_assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn other_layouts_are_decoded_in_full() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let ours = wrench_text(1, 2, &v);
        for other in [
            // Keys in another order, spaces, an escaped frame id, an extra field, a float stamp.
            r#"{ "torque": {"x": 4, "y": 5, "z": 6}, "force": {"z": 3, "y": 2, "x": 1}, "timestamp": {"sec": 1, "nsec": 2} }"#.to_string(),
            ours.replace("ft_sensor", "ft\\u005fsensor"),
            ours.replace("\"frame_id\"", "\"extra\":[1,2],\"frame_id\""),
        ] {
            assert!(WRENCH.read::<6>(other.as_bytes()).is_none(), "{other}");
            let w = json_wrench(other.as_bytes()).unwrap();
            assert_eq!((w.stamp, w.force, w.torque), (1_000_000_002, [1.0, 2.0, 3.0], [4.0, 5.0, 6.0]));
        }
        // Numbers JSON does not allow, or that overflow: refused by both.
        for bad in ["01.0", "1.", ".5", "+1", "1e999", "NaN", "inf"] {
            let text = ours.replacen(":1.0,", &format!(":{bad},"), 1);
            assert!(json_wrench(text.as_bytes()).is_err(), "{text}");
        }
        assert!(json_wrench(ours.replace("\"sec\":1,", "\"sec\":1.5,").as_bytes()).is_err());
        // Zeros, long integers, exponents: read as serde_json reads them.
        for lit in ["-0", "0", "-0.0", "12345678901234567890", "-9007199254740993", "1e2"] {
            let text = ours.replacen(":1.0,", &format!(":{lit},"), 1);
            assert_eq!(
                bits(&json_wrench(text.as_bytes()).unwrap()),
                bits(&serde_wrench(&text).unwrap()),
                "{lit}"
            );
        }
        assert!(json_wrench(b"{\"force\": 1}").is_err());
    }

    #[test]
    fn json_number_grammar() {
        for (s, v, len) in [("0,", 0.0, 1), ("-12.5e-3}", -12.5e-3, 8), ("12", 12.0, 2), ("1e+2,", 100.0, 4)]
        {
            assert_eq!(number_at(s.as_bytes()), Some((v, len)), "{s}");
        }
        for s in ["01", "+1", ".5", "1.", "1.e3", "-", "inf", "NaN", "1e999", "-.5", "a"] {
            assert_eq!(number_at(s.as_bytes()), None, "{s}");
        }
        assert_eq!(integer_at(b"-42,"), Some((-42, 3)));
        assert_eq!(integer_at(b"9223372036854775807}"), Some((i64::MAX, 19)));
        assert_eq!(integer_at(b"-9223372036854775808}"), Some((i64::MIN, 20)));
        for s in ["9223372036854775808", "1.5", "1e3", "01", "-", ""] {
            assert_eq!(integer_at(s.as_bytes()), None, "{s}");
        }
    }
}
