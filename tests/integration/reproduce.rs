//! `haptimap reproduce`: six completed runs, the figure (decoded here; the conformance suite
//! opens it with Pillow and CairoSVG), the claims with verdicts and numbers, and the same bytes
//! whatever the job count.

use crate::harness::{read_json, run_in, said, tempdir};
use std::path::Path;

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    v.sort();
    v
}

#[test]
fn reproduce_is_complete_and_the_same_with_one_or_two_jobs() {
    let d = tempdir();
    for (out, jobs) in [("one", "1"), ("two", "2")] {
        let o = run_in(d.path(), &["reproduce", "--out", out, "--jobs", jobs]);
        assert!(o.status.success(), "{}", said(&o));
        let s = String::from_utf8_lossy(&o.stdout);
        assert!(s.contains("reproduced Table I") && s.contains("claim (d)"), "{s}");
    }
    let (a, b) = (d.path().join("one"), d.path().join("two"));
    let names = files(&a);
    assert_eq!(names, files(&b));
    for want in [
        "table1.png",
        "table1.svg",
        "metrics.md",
        "metrics.json",
        "claims.md",
        "timing.md",
        "stool-m1.mcap",
        "box-m2.json",
        "triangle-m2-force.png",
    ] {
        assert!(names.iter().any(|n| n == want), "{want} missing: {names:?}");
    }
    for n in &names {
        if n.starts_with("timing.") {
            continue; // wall times: the one output that varies
        }
        assert!(
            std::fs::read(a.join(n)).unwrap() == std::fs::read(b.join(n)).unwrap(),
            "{n} differs between --jobs 1 and --jobs 2"
        );
    }

    let m = read_json(&a.join("metrics.json"));
    let runs = m["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 6);
    for r in runs {
        assert_eq!(r["completed"], true, "{r}");
        for k in ["rms_force_error_n", "max_force_n", "contact_losses", "sim_time_s"] {
            assert!(r[k].is_number(), "{k} in {r}");
        }
        assert!(!r["corners"]["peaks_n"].as_array().unwrap().is_empty());
        assert_eq!(r["map"]["corners_matched"], r["map"]["corners_true"], "{r}");
    }
    let claims = m["claims"].as_array().unwrap();
    let ids: Vec<&str> = claims.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["a", "b", "c", "d"]);
    for c in claims {
        let v = c["verdict"].as_str().unwrap();
        assert!(["supported", "refuted", "partly supported"].contains(&v), "{c}");
        let ev = c["evidence"].as_array().unwrap();
        assert!(
            !ev.is_empty() && ev.iter().all(|e| e.as_str().unwrap().chars().any(|ch| ch.is_ascii_digit())),
            "{c}"
        );
    }
    let md = std::fs::read_to_string(a.join("metrics.md")).unwrap();
    assert_eq!(md.lines().filter(|l| l.starts_with("| ") && l.contains(" | yes |")).count(), 6, "{md}");
    let claims_md = std::fs::read_to_string(a.join("claims.md")).unwrap();
    for h in ["## (a)", "## (b)", "## (c)", "## (d)"] {
        assert!(claims_md.contains(h), "{h} missing");
    }
    let timing = read_json(&a.join("timing.json"));
    assert!(
        timing["total_wall_s"].as_f64().unwrap() > 0.0 && timing["sum_sim_time_s"].as_f64().unwrap() > 150.0,
        "{timing}"
    );

    // The figure: the PNG decodes at its size and is not blank; the SVG is well-formed, of the
    // same size. (The conformance suite opens them with Pillow and CairoSVG.)
    let figure = std::fs::read(a.join("table1.png")).unwrap();
    let mut decoder = png::Decoder::new(std::io::Cursor::new(&figure[..]));
    // A palette expanded to its colours.
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG data decodes");
    assert_eq!((info.width, info.height), (1920, 950));
    let (colour, depth) = reader.output_color_type();
    assert_eq!(depth, png::BitDepth::Eight);
    let luma = |p: &[u8]| match p {
        [r, g, b, ..] => 0.299 * f64::from(*r) + 0.587 * f64::from(*g) + 0.114 * f64::from(*b),
        [y, ..] => f64::from(*y),
        [] => unreachable!(),
    };
    let dark = buf[..info.buffer_size()].chunks(colour.samples()).filter(|p| luma(p) < 128.0).count();
    assert!(dark > 10000, "{dark} dark pixels");
    let svg = std::fs::read_to_string(a.join("table1.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
    let root = doc.root_element();
    assert_eq!([root.attribute("width"), root.attribute("height")], [Some("1920"), Some("950")]);
}
