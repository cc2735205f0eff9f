//! A sweep's tables: `sweep.csv` (a row per run, the fields of [`Row`] in the order of
//! `sweep.json`, wall time last), `sweep.md` (completion and peak force by speed for each scene
//! and method, then where the runs that did not complete stopped), and the curves of the
//! speed-limit figure.

use super::{Measured, Row, Sweep};
use crate::plot::speed::{SpeedCurve, SpeedPoint};
use serde_json::Value;

/// The columns of `sweep.csv`: the keys of a row of `sweep.json`, in its order.
pub const COLUMNS: [&str; 26] = [
    "index",
    "id",
    "scene",
    "method",
    "speed_m_s",
    "seed",
    "noise",
    "ran",
    "completed",
    "abort_reason",
    "abort_t_s",
    "abort_x_m",
    "abort_z_m",
    "abort_place",
    "rms_force_error_n",
    "max_force_n",
    "contact_fraction",
    "contact_losses",
    "hausdorff_mm",
    "corners_true",
    "corners_matched",
    "corners_false",
    "angle_error_deg_max",
    "position_error_mm_max",
    "sim_time_s",
    "wall_time_s",
];

/// `sweep.csv`: a header, then a row per run with the numbers as `sweep.json` writes them
/// (shortest round-trip decimals); empty cells for `null` and for the figures of runs that did
/// not run.
pub fn csv(rows: &[Row]) -> String {
    let mut s = COLUMNS.join(",") + "\n";
    for r in rows {
        let v = serde_json::to_value(r).expect("a row serialises");
        let cells: Vec<String> = COLUMNS
            .iter()
            .map(|k| match v.get(*k) {
                None | Some(Value::Null) => String::new(),
                Some(Value::String(t)) => quote(t),
                Some(other) => other.to_string(),
            })
            .collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// A CSV cell (RFC 4180): quoted when it holds a comma, a quote or a line break.
fn quote(t: &str) -> String {
    if t.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", t.replace('"', "\"\""))
    } else {
        t.to_string()
    }
}

/// The speeds of the plan, lowest first.
fn speeds(sweep: &Sweep) -> Vec<f64> {
    let mut v = sweep.plan.speeds.clone();
    v.sort_by(f64::total_cmp);
    v
}

/// The figures of the runs that ran with `pick`.
fn measured<'a>(
    sweep: &'a Sweep,
    pick: impl Fn(&Row) -> bool + 'a,
) -> impl Iterator<Item = &'a Measured> + 'a {
    sweep.rows.iter().filter(move |r| pick(r)).filter_map(|r| r.result.as_ref())
}

/// The lowest and highest of `v`, if any.
fn span(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    v.fold(None, |acc, x| Some(acc.map_or((x, x), |(a, b): (f64, f64)| (a.min(x), b.max(x)))))
}

/// `a` or `a–b`, with `digits` decimals.
fn range(span: (f64, f64), digits: usize) -> String {
    let (a, b) = (format!("{:.*}", digits, span.0), format!("{:.*}", digits, span.1));
    if a == b {
        a
    } else {
        format!("{a}–{b}")
    }
}

/// The curves of the speed-limit figure: for each method, at each speed, the completion rate
/// and the peak true force over the runs that ran (every scene, seed and noise preset).
pub fn speed_curves(sweep: &Sweep) -> Vec<SpeedCurve> {
    sweep
        .plan
        .methods
        .iter()
        .map(|m| {
            let points = speeds(sweep)
                .into_iter()
                .filter_map(|v| {
                    let at = |r: &Row| r.method == m.as_str() && r.speed_m_s == v;
                    let runs: Vec<&Measured> = measured(sweep, at).collect();
                    let (lo, hi) = span(runs.iter().map(|r| r.max_force_n))?;
                    Some(SpeedPoint {
                        speed: v,
                        runs: runs.len(),
                        completed: runs.iter().filter(|r| r.completed).count(),
                        peak_mean: runs.iter().map(|r| r.max_force_n).sum::<f64>() / runs.len() as f64,
                        peak_min: lo,
                        peak_max: hi,
                    })
                })
                .collect();
            SpeedCurve { method: m.as_str().into(), points }
        })
        .collect()
}

/// `sweep.md`: the plan, the completion and peak force of each scene and method by speed, and
/// where the runs that did not complete stopped.
pub fn markdown(sweep: &Sweep) -> String {
    let p = &sweep.plan;
    let list = |v: Vec<String>| v.join(", ");
    let mut s = format!(
        "# Sweep\n\nPlan `{}`: scenes {} × methods {} × speeds {} m/s × seeds {} × noise {} ({} runs{}); force {} N, time limit {} s.\n",
        sweep.plan_hash,
        list(p.scenes.clone()),
        list(p.methods.iter().map(|m| m.as_str().to_string()).collect()),
        list(p.speeds.iter().map(|v| v.to_string()).collect()),
        list(p.seeds.iter().map(|v| v.to_string()).collect()),
        list(p.noise.iter().map(|n| n.as_str().to_string()).collect()),
        sweep.runs_total,
        sweep.shard.map(|sh| format!(", of which shard {sh}: {}", sweep.rows.len())).unwrap_or_default(),
        p.force,
        p.max_time,
    );
    speed_table(sweep, &mut s);
    abort_table(sweep, &mut s);
    let not_run: Vec<&str> = sweep.rows.iter().filter(|r| !r.ran).map(|r| r.id.as_str()).collect();
    if !not_run.is_empty() {
        s.push_str(&format!(
            "\n## Not run\n\nThe sweep was stopped before {} of its runs: {}.\n",
            not_run.len(),
            not_run.join(", ")
        ));
    }
    s
}

/// The completion and the peak force of each scene and method, by speed.
fn speed_table(sweep: &Sweep, s: &mut String) {
    let p = &sweep.plan;
    let columns: Vec<(String, String)> = p
        .scenes
        .iter()
        .flat_map(|sc| p.methods.iter().map(move |m| (sc.clone(), m.as_str().to_string())))
        .collect();
    s.push_str("\n## Completion and peak force by speed\n\n| speed [m/s] |");
    for (sc, m) in &columns {
        s.push_str(&format!(" {sc} {m} |"));
    }
    s.push_str(&format!("\n| --- |{}\n", " --- |".repeat(columns.len())));
    for v in speeds(sweep) {
        s.push_str(&format!("| {v} |"));
        for (sc, m) in &columns {
            let runs: Vec<&Measured> =
                measured(sweep, |r| &r.scene == sc && &r.method == m && r.speed_m_s == v).collect();
            match span(runs.iter().map(|r| r.max_force_n)) {
                None => s.push_str(" not run |"),
                Some(peak) => s.push_str(&format!(
                    " {}/{}, {} N |",
                    runs.iter().filter(|r| r.completed).count(),
                    runs.len(),
                    range(peak, 1)
                )),
            }
        }
        s.push('\n');
    }
    let abort = crate::control::SafetyLimits::for_force(p.force).abort_force;
    s.push_str(&format!(
        "\nEach cell: the runs that completed / the runs, over the seeds and noise presets; the peak true contact force [N] over them, lowest–highest. The safety wrapper aborts a run when the *measured* force passes {abort} N.\n"
    ));
}

/// Where the runs that did not complete stopped: grouped by scene, method, speed and reason,
/// in the plan's order.
fn abort_table(sweep: &Sweep, s: &mut String) {
    let mut groups: Vec<(&Row, String, Vec<&Measured>)> = Vec::new();
    for r in &sweep.rows {
        let Some(m) = r.result.as_ref().filter(|m| !m.completed) else { continue };
        let reason = m.abort_reason.as_deref().unwrap_or("?");
        let kind = reason.split(':').next().unwrap_or(reason).to_string();
        let same = |g: &&mut (&Row, String, Vec<&Measured>)| {
            g.0.scene == r.scene && g.0.method == r.method && g.0.speed_m_s == r.speed_m_s && g.1 == kind
        };
        match groups.iter_mut().find(same) {
            Some(g) => g.2.push(m),
            None => groups.push((r, kind, vec![m])),
        }
    }
    s.push_str("\n## Where the runs that did not complete stopped\n\n");
    if groups.is_empty() {
        s.push_str("Every run that ran completed.\n");
    } else {
        s.push_str("| scene | method | speed [m/s] | runs | reason | t [s] | roller axis x [m] | roller axis z [m] | where | peak true force [N] |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
        for (r, kind, ms) in &groups {
            let get = |f: fn(&Measured) -> Option<f64>| span(ms.iter().filter_map(|m| f(m)));
            let fmt = |x: Option<(f64, f64)>, d: usize| x.map(|x| range(x, d)).unwrap_or_else(|| "—".into());
            let mut places: Vec<&str> = Vec::new();
            for m in ms {
                let p = m.abort_place.as_deref().unwrap_or("?");
                if !places.contains(&p) {
                    places.push(p);
                }
            }
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.scene,
                r.method,
                r.speed_m_s,
                ms.len(),
                kind,
                fmt(get(|m| m.abort_t_s), 2),
                fmt(get(|m| m.abort_x_m), 4),
                fmt(get(|m| m.abort_z_m), 4),
                places.join("; "),
                fmt(span(ms.iter().map(|m| m.max_force_n)), 1),
            ));
        }
        s.push_str("\nThe roller axis is the measured one at the last cycle. *Where*: at a true corner when the axis was within r + 10 mm of it, else on the faces before or after one; corners are numbered in traversal order, as `haptimap scenes` lists them.\n");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(index: usize, result: Option<Measured>) -> Row {
        Row {
            index,
            id: format!("stool-m1-0.1-s{index}-none"),
            scene: "stool".into(),
            method: "m1".into(),
            speed_m_s: 0.1,
            seed: index as u64,
            noise: "none".into(),
            ran: result.is_some(),
            result,
        }
    }

    fn aborted() -> Measured {
        Measured {
            completed: false,
            abort_reason: Some("over-force: measured 51.0 N > 50.0 N at t = 4.100 s".into()),
            abort_t_s: Some(4.1),
            abort_x_m: Some(0.0791),
            abort_z_m: Some(0.02),
            abort_place: Some("corner 1 (concave)".into()),
            rms_force_error_n: 1.5,
            max_force_n: 52.5,
            contact_fraction: 1.0,
            contact_losses: 0,
            hausdorff_mm: 0.2,
            corners_true: 0,
            corners_matched: 0,
            corners_false: 0,
            angle_error_deg_max: 0.0,
            position_error_mm_max: 0.0,
            sim_time_s: 4.1,
            wall_time_s: 0.01,
        }
    }

    #[test]
    fn the_csv_has_every_field_of_a_row_in_order_wall_time_last() {
        let full = serde_json::to_value(row(0, Some(aborted()))).unwrap();
        let keys: Vec<&str> = full.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(keys, COLUMNS);
        let text = csv(&[row(0, Some(aborted())), row(1, None)]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0].split(',').count(), 26);
        assert!(lines[0].ends_with(",wall_time_s"));
        assert_eq!(
            lines[1],
            "0,stool-m1-0.1-s0-none,stool,m1,0.1,0,none,true,false,over-force: measured 51.0 N > 50.0 N at t = 4.100 s,4.1,0.0791,0.02,corner 1 (concave),1.5,52.5,1.0,0,0.2,0,0,0,0.0,0.0,4.1,0.01"
        );
        assert_eq!(lines[2], format!("1,stool-m1-0.1-s1-none,stool,m1,0.1,1,none,false{}", ",".repeat(18)));
        assert_eq!(quote("a,\"b\""), "\"a,\"\"b\"\"\"");
    }
}
