//! The pictures do not mislead: no label covers another label or a marked corner, no label or
//! legend covers the data, the legends say what white means. Checked on the layouts the
//! renderers draw (text boxes from the bundled font's metrics): Table I's twelve panels, the
//! pyramid's contour plot, surface view and plan-view SVG, and maps made up for it — random
//! corner sets, corners crowded together, a corner where the legend would go.

use haptimap::map::{ContourMap, CornerKind, Discontinuity, Source, ToolInfo};
use haptimap::plot::placer::{Layout, Rect};
use proptest::prelude::*;
use std::process::Command;

fn overlap(a: &Rect, b: &Rect) -> bool {
    a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1
}

/// The rule, checked here on the layout's boxes, and by the layout's own full check (lines,
/// marks, the area).
fn check(what: &str, l: &Layout) {
    for (i, a) in l.labels.iter().enumerate() {
        for b in &l.labels[i + 1..] {
            assert!(!overlap(&a.rect, &b.rect), "{what}: labels {:?} and {:?} overlap", a.text, b.text);
        }
        for m in &l.markers {
            assert!(!overlap(&a.rect, m), "{what}: label {:?} covers a corner marker", a.text);
        }
        if let Some(g) = &l.legend {
            assert!(!overlap(&a.rect, g), "{what}: the legend covers label {:?}", a.text);
        }
    }
    if let Some(g) = &l.legend {
        for m in &l.markers {
            assert!(!overlap(g, m), "{what}: the legend {g:?} covers a corner marker {m:?}");
        }
    }
    let o = l.overlaps();
    assert!(o.is_empty(), "{what}: {o:?}");
}

/// The maps and traces of Table I's six runs, as `haptimap reproduce` draws them.
fn table_one_rows() -> Vec<haptimap::plot::table1::Row> {
    use haptimap::plot::table1::{Row, Side};
    use haptimap::reproduce::{configs, object_name};
    use haptimap::session::Recorder;
    let runs: Vec<_> = configs(0, haptimap::sim::NoisePreset::None)
        .into_iter()
        .map(|cfg| {
            let run = Recorder::new(&cfg, cfg.map_params(), None, None)
                .explore(&cfg, &mut [], &mut haptimap::explore::Quiet)
                .expect("a Table I run");
            (cfg, run)
        })
        .collect();
    runs.chunks(2)
        .map(|pair| {
            let side = |(cfg, run): &(haptimap::config::RunConfig, haptimap::session::ExploredRun)| Side {
                map: ContourMap { samples: None, ..run.map.clone() },
                trace: run.trace.clone(),
                desired: cfg.control.force,
                corner_times: haptimap::plot::corner_times(&run.map),
            };
            let scene = &pair[0].0.scene;
            Row {
                object: object_name(&scene.name).into(),
                truth: scene.profile().points,
                m1: side(&pair[0]),
                m2: side(&pair[1]),
            }
        })
        .collect()
}

#[test]
fn table_one_keeps_its_labels_and_legends_off_the_data_and_each_other() {
    let rows = table_one_rows();
    let layouts = haptimap::plot::table1::layouts(&rows).unwrap();
    assert_eq!(layouts.len(), 12);
    for (k, l) in layouts.iter().enumerate() {
        let (row, col) = (&rows[k / 4], k % 4);
        let what = format!("Table I, {}, panel {}", row.object, col + 1);
        check(&what, l);
        assert!(l.legend.is_some(), "{what}: no legend");
        if col < 2 {
            // Every corner of a surface panel is marked and labelled.
            let map = if col == 0 { &row.m1.map } else { &row.m2.map };
            assert_eq!(l.markers.len(), map.discontinuities.len(), "{what}");
            assert_eq!(l.labels.len(), map.discontinuities.len(), "{what}: dropped {:?}", l.dropped);
        }
    }
    // The stool's right convex corner, which the legend covered: its label is placed, and the
    // legend is clear of it.
    let stool = &layouts[0];
    let right = stool.markers.iter().max_by(|a, b| (a.x0 - a.y0).total_cmp(&(b.x0 - b.y0))).unwrap();
    assert!(!overlap(stool.legend.as_ref().unwrap(), right));
}

/// The pyramid's map as `haptimap scan --scene pyramid --method m1 --noise realistic` makes it
/// (the committed `maps/scan/` pictures).
fn pyramid() -> haptimap::map3d::Map3d {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("scan");
    let o = Command::new(env!("CARGO_BIN_EXE_haptimap"))
        .args([
            "scan",
            "--scene",
            "pyramid",
            "--method",
            "m1",
            "--noise",
            "realistic",
            "--jobs",
            "2",
            "-q",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = out.join("pyramid-m1.map3d.json");
    haptimap::map3d::Map3d::from_json(&std::fs::read_to_string(&p).unwrap(), &p).unwrap()
}

#[test]
fn the_pyramid_pictures_keep_their_labels_apart_and_say_what_white_is() {
    let m = pyramid();
    let edges = m.edges.len();
    assert!(edges >= 4, "{edges} edges");
    let layouts = [
        ("contour plot", haptimap::plot3d::contour_layout(&m).unwrap()),
        ("surface view", haptimap::plot3d::surface_layout(&m).unwrap()),
        ("plan view", haptimap::export3d::svg::layout(&m)),
    ];
    for (what, l) in &layouts {
        check(what, l);
        // Every edge's dihedral angle is there.
        let angles = l.labels.iter().filter(|x| x.text.ends_with('°')).count();
        assert_eq!(angles, edges, "{what}: dropped {:?}", l.dropped);
    }
    // The contour plot and the plan view label most of the levels.
    for (what, l) in [&layouts[0], &layouts[2]] {
        let mut levels: Vec<&str> =
            l.labels.iter().filter(|x| x.text.ends_with(" mm")).map(|x| x.text.as_str()).collect();
        levels.dedup();
        levels.sort_unstable();
        levels.dedup();
        assert!(
            2 * levels.len() >= m.contours.len(),
            "{what}: levels labelled {levels:?} of {}",
            m.contours.len()
        );
    }
    // The legends say what white is.
    let (_, contours) = haptimap::plot3d::contour_plot(&m).unwrap();
    let plan = String::from_utf8(haptimap::export3d::render(&m, haptimap::export3d::Format3d::Svg).unwrap())
        .unwrap();
    for (what, svg) in [("contour plot", &contours), ("plan view", &plan)] {
        assert!(svg.contains("unexplored (white)"), "{what} does not say what white is");
    }
}

/// A map of the table with `corners` (x, z) \[m\] along its polyline, kinds and turns given.
fn map_with(corners: &[([f64; 2], bool, f64)]) -> ContourMap {
    let tool = ToolInfo { roller_radius: 0.02, axis_offset: [0.0, -0.1] };
    let source = Source {
        kind: "simulation".into(),
        scene: Some("made".into()),
        log: None,
        method: Some("m1".into()),
        settings: serde_json::json!({}),
    };
    let mut m = ContourMap::empty(tool, source);
    m.polyline.push([0.0, 0.0]);
    for (p, _, _) in corners {
        m.polyline.push(*p);
    }
    m.polyline.push([0.45, 0.0]);
    m.discontinuities = corners
        .iter()
        .enumerate()
        .map(|(k, (p, convex, turn))| {
            let kind = if *convex { CornerKind::Convex } else { CornerKind::Concave };
            Discontinuity {
                position: *p,
                kind,
                turn_deg: *turn,
                interior_deg: 180.0 - turn,
                confidence: 0.9,
                t: 1.0 + k as f64,
                vertex: k + 1,
            }
        })
        .collect();
    m
}

fn truth_of(m: &ContourMap) -> Vec<haptimap::math::Point> {
    m.polyline.iter().map(|p| haptimap::math::pt(p[0], p[1])).collect()
}

/// Every layout of a made-up map: the surface figure and the SVG drawing.
fn check_map(what: &str, m: &ContourMap) -> Vec<Layout> {
    let truth = truth_of(m);
    let figure = haptimap::plot::surface_layout(what, m, Some(&truth), haptimap::plot::SIZE).unwrap();
    let drawing = haptimap::export::svg::layout(m, Some(&truth));
    for (k, l) in [&figure, &drawing].into_iter().enumerate() {
        let what = format!("{what} ({})", ["figure", "SVG"][k]);
        check(&what, l);
        assert_eq!(l.markers.len(), m.discontinuities.len(), "{what}");
        assert_eq!(l.labels.len() + l.dropped.len(), m.discontinuities.len(), "{what}");
    }
    vec![figure, drawing]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_corners_keep_their_labels_clear(
        corners in proptest::collection::vec(((0.02f64..0.43, 0.0f64..0.2), any::<bool>(), 1.0f64..179.0), 1..9)
    ) {
        let mut c: Vec<([f64; 2], bool, f64)> = corners.into_iter().map(|((x, z), k, t)| ([x, z], k, t)).collect();
        c.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]));
        check_map("random corners", &map_with(&c));
    }
}

#[test]
fn crowded_corners_keep_their_labels_clear() {
    // Eight corners within 4 mm of each other, on a step.
    let c: Vec<([f64; 2], bool, f64)> = (0..8)
        .map(|k| ([0.2 + 0.0005 * k as f64, 0.1 + 0.0005 * (k % 3) as f64], k % 2 == 0, 80.0 + k as f64))
        .collect();
    let layouts = check_map("crowded corners", &map_with(&c));
    for l in &layouts {
        assert!(!l.labels.is_empty(), "no corner labelled at all");
    }
}

#[test]
fn a_corner_where_the_legend_would_go_moves_the_legend() {
    // A spike at the upper right of the data: the surface figure's legend goes upper right.
    let m = map_with(&[([0.40, 0.0], false, 80.0), ([0.41, 0.15], true, 160.0), ([0.42, 0.0], false, 80.0)]);
    let layouts = check_map("a corner at the legend's place", &m);
    let figure = &layouts[0];
    assert_eq!(figure.labels.len(), 3, "dropped {:?}", figure.dropped);
    let spike = figure.markers[1];
    let legend = figure.legend.unwrap();
    assert!(!overlap(&legend, &spike));
    // The force figure: a corner's line where its legend goes (lower right).
    let t: Vec<f64> = (0..400).map(|i| f64::from(i) * 0.1).collect();
    let trace = haptimap::plot::ForceTrace { force: t.iter().map(|_| 10.0).collect(), t };
    let corners = [(37.0, CornerKind::Convex), (38.5, CornerKind::Concave)];
    let l = haptimap::plot::force_layout("force", &trace, 10.0, &corners, haptimap::plot::SIZE).unwrap();
    check("force figure", &l);
    assert!(l.legend.is_some());
}

#[test]
fn the_legend_of_a_full_plot_goes_above_it() {
    // Corners every second across the whole run: no free place inside for the legend.
    let t: Vec<f64> = (0..400).map(|i| f64::from(i) * 0.1).collect();
    let trace =
        haptimap::plot::ForceTrace { force: t.iter().map(|t| 10.0 + 5.0 * (t * 7.0).sin()).collect(), t };
    let corners: Vec<(f64, CornerKind)> = (1..40).map(|k| (f64::from(k), CornerKind::Convex)).collect();
    let l = haptimap::plot::force_layout("force", &trace, 10.0, &corners, haptimap::plot::SIZE).unwrap();
    check("crowded force figure", &l);
    let legend = l.legend.unwrap();
    assert!(legend.y1 <= l.area.y0, "the legend {legend:?} is not above the plot {:?}", l.area);
}
