//! The CDR decoder against hand-written messages in both byte orders: every primitive,
//! alignment, arrays, sequences and nested repeats, the empty message, compile errors,
//! malformed messages and hostile counts; and [`W`], the CDR writer the other ROS 2 tests use.

use super::super::msg::Definitions;
use super::*;

/// A CDR writer for tests: XCDR1, either byte order.
pub(crate) struct W {
    pub buf: Vec<u8>,
    big: bool,
}

impl W {
    pub fn new(big: bool) -> W {
        W { buf: vec![0, u8::from(!big), 0, 0], big }
    }
    fn align(&mut self, a: usize) {
        while !(self.buf.len() - 4).is_multiple_of(a) {
            self.buf.push(0);
        }
    }
    fn put(&mut self, le: &[u8]) {
        self.align(le.len());
        if self.big {
            self.buf.extend(le.iter().rev());
        } else {
            self.buf.extend_from_slice(le);
        }
    }
    pub fn u8(&mut self, v: u8) -> &mut W {
        self.put(&[v]);
        self
    }
    pub fn i16(&mut self, v: i16) -> &mut W {
        self.put(&v.to_le_bytes());
        self
    }
    pub fn i32(&mut self, v: i32) -> &mut W {
        self.put(&v.to_le_bytes());
        self
    }
    pub fn u32(&mut self, v: u32) -> &mut W {
        self.put(&v.to_le_bytes());
        self
    }
    pub fn i64(&mut self, v: i64) -> &mut W {
        self.put(&v.to_le_bytes());
        self
    }
    pub fn f32(&mut self, v: f32) -> &mut W {
        self.put(&v.to_le_bytes());
        self
    }
    pub fn f64(&mut self, v: f64) -> &mut W {
        self.put(&v.to_le_bytes());
        self
    }
    pub fn str(&mut self, s: &str) -> &mut W {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
        self
    }
}

/// Records what the decoder hands over, as text lines.
#[derive(Default)]
struct Log(Vec<String>);
impl<'m> Sink<'m> for Log {
    fn num(&mut self, slot: usize, value: f64) {
        self.0.push(format!("n{slot}={value}"));
    }
    fn str(&mut self, slot: usize, value: &'m [u8]) {
        self.0.push(format!("s{slot}={}", String::from_utf8_lossy(value)));
    }
    fn begin(&mut self, group: usize) {
        self.0.push(format!("<{group}"));
    }
    fn end(&mut self, group: usize) {
        self.0.push(format!(">{group}"));
    }
}

fn plan(text: &str, nums: &[&str], strs: &[&str]) -> Plan {
    Plan::compile(&Definitions::parse("t/T", text).unwrap(), nums, strs).unwrap()
}

fn decode(p: &Plan, bytes: &[u8]) -> Result<Vec<String>> {
    let mut log = Log::default();
    p.decode(bytes, &mut log)?;
    Ok(log.0)
}

const ALL: &str = "bool b\nbyte y\nchar c\nint8 i8\nuint8 u8\nint16 i16\nuint16 u16\nint32 i32\n\
                       uint32 u32\nint64 i64\nuint64 u64\nfloat32 f32\nfloat64 f64\nstring s\n";

#[test]
fn every_primitive_in_both_byte_orders() {
    let names = ["b", "y", "c", "i8", "u8", "i16", "u16", "i32", "u32", "i64", "u64", "f32", "f64"];
    let p = plan(ALL, &names, &["s"]);
    for big in [false, true] {
        let mut w = W::new(big);
        w.u8(1).u8(200).u8(65).u8(0xfe).u8(255).i16(-300).i16(-2); // -2 as u16 = 65534
        w.i32(-70000).u32(4_000_000_000).i64(-5_000_000_000).i64(-1).f32(1.5).f64(-0.25).str("héllo");
        let got = decode(&p, &w.buf).unwrap();
        let want = "n0=1 n1=200 n2=65 n3=-2 n4=255 n5=-300 n6=65534 n7=-70000 n8=4000000000 \
                        n9=-5000000000 n10=18446744073709552000 n11=1.5 n12=-0.25 s0=héllo";
        assert_eq!(got.join(" "), want, "big endian: {big}");
    }
}

#[test]
fn alignment_is_relative_to_the_data_start() {
    // uint8 at 0, float64 padded to 8, uint16 at 16, int32 padded to 20.
    let p = plan("uint8 a\nfloat64 b\nuint16 c\nint32 d\n", &["a", "b", "c", "d"], &[]);
    let mut w = W::new(false);
    w.u8(7).f64(2.5).i16(9).i32(-4);
    assert_eq!(w.buf.len(), 4 + 24);
    assert_eq!(decode(&p, &w.buf).unwrap().join(" "), "n0=7 n1=2.5 n2=9 n3=-4");
}

#[test]
fn arrays_sequences_and_nested_repeats() {
    let text = "uint8 tag\nfloat64[] empty\nuint8 after_empty\nfloat64[2] pair\nint16[<=3] few\n\
                    string[] names\nstring<=4[2] two\nItem[] items\nItem[2] fixed\nfloat64 last\n\
                    ===\nMSG: t/Item\nstring name\nPart[] parts\nfloat32 w\n\
                    ===\nMSG: t/Part\nuint8 k\n";
    let p = plan(text, &["tag", "after_empty", "items.w", "items.parts.k", "last"], &["items.name"]);
    assert_eq!(p.num_group(0), None);
    assert_eq!(p.num_group(3), Some(0)); // parts: inner, numbered first
    assert_eq!(p.num_group(2), Some(1));
    assert_eq!(p.str_group(0), Some(1));
    assert_eq!(p.groups(), 2);
    for big in [false, true] {
        let mut w = W::new(big);
        w.u8(1).u32(0).u8(2); // an empty float64 sequence is not padded
        w.f64(0.5).f64(0.75);
        w.u32(2).i16(1).i16(2);
        w.u32(2).str("a").str("bc");
        w.str("x").str("yz");
        w.u32(2);
        w.str("first").u32(2).u8(10).u8(11).f32(1.0);
        w.str("second").u32(0).f32(2.0);
        for _ in 0..2 {
            w.str("f").u32(1).u8(0).f32(0.0);
        }
        w.f64(9.0);
        let got = decode(&p, &w.buf).unwrap().join(" ");
        assert_eq!(
            got, "n0=1 n1=2 <1 s0=first <0 n3=10 >0 <0 n3=11 >0 n2=1 >1 <1 s0=second n2=2 >1 n4=9",
            "big endian: {big}"
        );
    }
}

#[test]
fn empty_message_is_one_byte() {
    let p = plan("Empty e\nuint8 x\n===\nMSG: t/Empty\n# nothing\n", &["x"], &[]);
    let mut w = W::new(false);
    w.u8(0).u8(42);
    assert_eq!(decode(&p, &w.buf).unwrap(), ["n0=42"]);
}

#[test]
fn compile_errors() {
    let defs = Definitions::parse("t/T", "float64 x\nstring s\nfloat64[3] v\n").unwrap();
    let e = |n: &[&str], s: &[&str]| Plan::compile(&defs, n, s).unwrap_err().to_string();
    assert!(e(&["y"], &[]).contains("no numeric field `y` (its fields: x, s, v)"));
    assert!(e(&[], &["x"]).contains("is a float64, not a string"));
    assert!(e(&["s"], &[]).contains("is a string, not a number"));
    assert!(e(&["v"], &[]).contains("an array of 3 float64, not a single field"));
    assert!(e(&["x.y"], &[]).contains("no numeric field `x.y`"));
    let defs = Definitions::parse("t/T", "float64 x\nwstring w\n").unwrap();
    assert!(Plan::compile(&defs, &[], &[]).unwrap_err().to_string().contains("wstring"));
    // A schema that multiplies its fields through nesting is refused, not expanded.
    let mut text = String::from("A0 a\nA0 b\n");
    for k in 0..20 {
        text += &format!("===\nMSG: t/A{k}\nA{n} a\nA{n} b\n", n = k + 1);
    }
    text += "===\nMSG: t/A20\nfloat64 x\n";
    let defs = Definitions::parse("t/T", &text).unwrap();
    let e = Plan::compile(&defs, &[], &[]).unwrap_err().to_string();
    assert!(e.contains("more than 65536 fields"), "{e}");
}

#[test]
fn malformed_messages_are_errors() {
    let p = plan(ALL, &[], &["s"]);
    let err = |b: &[u8]| p.decode(b, &mut Log::default()).unwrap_err().to_string();
    assert!(err(&[0, 1]).contains("shorter than the 4-byte encapsulation header"));
    assert!(err(&[0, 3, 0, 0]).contains("PL_CDR"));
    assert!(err(&[0, 7, 0, 0, 1]).contains("XCDR2"));
    assert!(err(&[1, 1, 0, 0]).contains("not a known CDR encapsulation"));
    let p = plan("string s\nItem[] items\n===\nMSG: t/Item\nfloat64 x\n", &[], &[]);
    let err = |b: &[u8]| p.decode(b, &mut Log::default()).unwrap_err().to_string();
    let mut w = W::new(false);
    w.u32(100).u8(b'a');
    let e = err(&w.buf);
    assert!(e.contains("string `s` of length 100 at byte 4 runs past the end of the 9-byte message"), "{e}");
    let mut w = W::new(false);
    w.u32(2).u8(b'a').u8(b'b');
    assert!(err(&w.buf).contains("has no terminating NUL"));
    let mut w = W::new(false);
    w.str("").u32(u32::MAX);
    let e = err(&w.buf);
    assert!(e.contains("field `items` at byte 12: 4294967295 elements of at least 8 bytes"), "{e}");
    let mut w = W::new(false);
    w.str("").u32(1).f64(1.0);
    w.buf.pop();
    let e = err(&w.buf);
    assert!(e.contains("items[].x` needs 8 bytes at byte 20, the message has 27 bytes"), "{e}");
}

#[test]
fn huge_counts_of_skipped_fields_are_errors() {
    for text in ["float64[] v\n", "string[] v\n", "float64[100000000] v\n", "string[100000000] v\n"] {
        let p = plan(text, &[], &[]);
        let mut w = W::new(false);
        w.u32(u32::MAX).u32(0);
        assert!(p.decode(&w.buf, &mut Log::default()).is_err(), "{text}");
    }
}
