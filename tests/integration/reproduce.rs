//! `haptimap reproduce`: six completed runs, the figure (checked by independent decoders and
//! renderers), the claims with verdicts and numbers, and the same bytes whatever the job count.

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

    // The figure, opened by independent code: Pillow decodes the PNG, CairoSVG renders the SVG.
    let script = r#"
import sys, io
from PIL import Image
import cairosvg
png = Image.open(sys.argv[1]); png.load()
assert png.size == (1920, 950), png.size
svg = Image.open(io.BytesIO(cairosvg.svg2png(url=sys.argv[2])))
assert svg.size == (1920, 950), svg.size
dark = sum(1 for p in svg.convert("L").getdata() if p < 128)
assert dark > 10000, dark
print("ok", png.size, dark)
"#;
    let o = crate::harness::python()
        .args(["-c", script])
        .arg(a.join("table1.png"))
        .arg(a.join("table1.svg"))
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "independent renderers refuse the figure (pip install pillow cairosvg): {}",
        String::from_utf8_lossy(&o.stderr)
    );
}
