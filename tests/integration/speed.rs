//! At speed: Method 1 and Method 2 at 0.125 m/s on the paper's objects and on the unseen scenes
//! of `tests/scenes` (steps, a ramp, a cliff, an arch on a pedestal, an overhang), with the
//! realistic sensor, map their corners to within 1 mm and 1.5° and find no false one.

use haptimap::control::Method;
use haptimap::sim::NoisePreset;
use haptimap::sweep::{self, plan::Axes, plan::Plan, Options, Silent};

/// The scenes: the built-in ones and every file of `tests/scenes`.
fn scenes() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| p.display().to_string())
        .collect();
    files.sort();
    assert!(files.len() >= 5, "the unseen scenes: {files:?}");
    ["stool", "triangle", "box"].iter().map(|s| s.to_string()).chain(files).collect()
}

#[test]
fn methods_1_and_2_at_0_125_m_s_complete_and_map_right() {
    let axes = Axes {
        scenes: scenes(),
        methods: vec![Method::M1, Method::M2],
        speeds: vec![0.125],
        seeds: vec![0, 1],
        noise: vec![NoisePreset::Realistic],
        ..Axes::default()
    };
    let plan = Plan::new(&axes).unwrap();
    let s = sweep::run(&plan, &Options::default(), &Silent).unwrap();
    assert_eq!(s.rows.len(), axes.scenes.len() * 4);
    for r in &s.rows {
        let m = r.result.as_ref().unwrap_or_else(|| panic!("{}: did not run", r.id));
        assert!(m.completed, "{}: {:?}", r.id, m.abort_reason);
        assert_eq!((m.corners_matched, m.corners_false), (m.corners_true, 0), "{}: {m:?}", r.id);
        assert!(m.angle_error_deg_max <= 1.5, "{}: corner turned {}° off", r.id, m.angle_error_deg_max);
        // The cardboard box dents 10 N / 3000 N/m = 3.3 mm under the roller: its map is the
        // dented surface; the hard objects dent 0.1–0.2 mm.
        let bound = if r.scene == "box" { 3.33 + 0.5 } else { 1.0 };
        assert!(m.hausdorff_mm <= bound, "{}: Hausdorff {} mm", r.id, m.hausdorff_mm);
        assert!(m.position_error_mm_max <= bound, "{}: corner {} mm off", r.id, m.position_error_mm_max);
    }
}
