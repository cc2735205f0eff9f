//! Values of the command line checked where they are parsed: a number outside its documented
//! range is a usage error (exit 2) that names the flag's range, before anything runs.

use haptimap::config::{self, Range};

/// Parses a finite number in `range`, or says why not.
fn in_range(s: &str, range: Range) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number"))?;
    range.check(v)
}

/// Parses a finite number in `[lo, hi]` (`lo` excluded when `open_lo`), or says why not.
fn ranged(s: &str, lo: f64, hi: f64, open_lo: bool, unit: &'static str) -> Result<f64, String> {
    in_range(s, Range { lo, hi, open_lo, unit })
}

/// Declares a parser for a number in a documented range.
macro_rules! range_parser {
    ($(#[$doc:meta])* $name:ident, $lo:expr, $hi:expr, $open:expr, $unit:expr) => {
        $(#[$doc])*
        pub fn $name(s: &str) -> Result<f64, String> {
            ranged(s, $lo, $hi, $open, $unit)
        }
    };
}

/// A speed along the surface: (0, 0.25] m/s, the set-point speed limit ([`config::SPEED`]).
pub fn speed(s: &str) -> Result<f64, String> {
    in_range(s, config::SPEED)
}

/// A desired normal force: [0.5, 50] N ([`config::FORCE`]).
pub fn force(s: &str) -> Result<f64, String> {
    in_range(s, config::FORCE)
}

/// A duration: (0, 3600] s ([`config::DURATION`]).
pub fn duration(s: &str) -> Result<f64, String> {
    in_range(s, config::DURATION)
}

range_parser!(
    /// A low-pass cut-off: [0.1, 1000] Hz (and below half the sample rate, checked on the data).
    lowpass, 0.1, 1000.0, false, "Hz"
);
range_parser!(
    /// A roller radius: [0.001, 0.5] m.
    radius, 0.001, 0.5, false, "m"
);
range_parser!(
    /// A tare window: (0, 60] s.
    tare_seconds, 0.0, 60.0, true, "s"
);
range_parser!(
    /// A mass carried below the sensor: [0, 100] kg.
    tool_mass, 0.0, 100.0, false, "kg"
);

/// A tare: `auto` (the no-contact stretch before the first press), `off`, or a window of S
/// seconds, (0, 60].
pub fn tare(s: &str) -> Result<haptimap::ingest::Tare, String> {
    use haptimap::ingest::Tare;
    match s.trim() {
        "auto" => Ok(Tare::Auto),
        "off" | "none" => Ok(Tare::Off),
        n => tare_seconds(n).map(Tare::Seconds).map_err(|e| format!("{e}, or auto, or off")),
    }
}

/// A roller axis offset, or `auto` (from the torques).
pub fn offset_or_auto(s: &str) -> Result<haptimap::ingest::Given<[f64; 3]>, String> {
    use haptimap::ingest::Given;
    match s.trim() {
        "auto" => Ok(Given::Auto),
        _ => offset(s).map(Given::Value).map_err(|e| format!("{e} (or auto)")),
    }
}

/// A point `X,Y,Z` in metres within ±2 m (a centre of mass in the sensor frame).
pub fn point(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("`{s}`: {e}"))?;
    match v.as_slice() {
        [x, y, z] if v.iter().all(|a| a.is_finite() && a.abs() <= 2.0) => Ok([*x, *y, *z]),
        [_, _, _] => Err(format!("`{s}`: each component must be within ±2 m")),
        _ => Err(format!("`{s}` is not X,Y,Z (three numbers)")),
    }
}

/// A frame name: not empty, printable.
pub fn frame(s: &str) -> Result<String, String> {
    if s.is_empty() || s.chars().any(char::is_control) {
        return Err(format!("`{s}` is not a frame name"));
    }
    Ok(s.to_string())
}

/// A chunk limit in MiB: 1 to 4096, as bytes.
pub fn chunk_mib(s: &str) -> Result<u64, String> {
    let n: u64 = s.trim().parse().map_err(|_| format!("`{s}` is not a whole number"))?;
    if !(1..=4096).contains(&n) {
        return Err(format!("{n} is out of range: 1 to 4096 MiB"));
    }
    Ok(n << 20)
}

/// A seed: a whole number from 0 to 2⁶⁴ − 1 (a negative one is read as a value, not a flag,
/// and said as such).
pub fn seed(s: &str) -> Result<u64, String> {
    s.trim().parse().map_err(|_| format!("`{s}` is not a seed: a whole number from 0 to {}", u64::MAX))
}

/// A number of parallel jobs: 1 to 64.
pub fn jobs(s: &str) -> Result<usize, String> {
    let n: usize = s.trim().parse().map_err(|_| format!("`{s}` is not a whole number"))?;
    if !(1..=64).contains(&n) {
        return Err(format!("{n} is out of range: 1 to 64"));
    }
    Ok(n)
}

/// A roller axis offset `X,Y,Z` in metres: each within ±2 m, at least 5 mm from the sensor.
pub fn offset(s: &str) -> Result<[f64; 3], String> {
    let [x, y, z] = point(s)?;
    let n = (x * x + y * y + z * z).sqrt();
    if n < 0.005 {
        return Err(format!("`{s}` puts the roller axis {:.1} mm from the sensor: at least 5 mm", n * 1e3));
    }
    Ok([x, y, z])
}

/// `PARENT:CHILD`, two non-empty frame names.
pub fn frames(s: &str) -> Result<(String, String), String> {
    match s.split_once(':') {
        Some((p, c)) if !p.is_empty() && !c.is_empty() => Ok((p.to_string(), c.to_string())),
        _ => Err(format!("`{s}` is not PARENT:CHILD")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_refuse_what_they_document() {
        assert_eq!(speed("0.02"), Ok(0.02));
        for bad in ["0", "-1", "1e9", "NaN", "inf", "x"] {
            assert!(speed(bad).is_err(), "{bad}");
        }
        assert!(force("1e6").is_err() && force("1e-300").is_err() && force("-10").is_err());
        assert_eq!(force("10"), Ok(10.0));
        assert!(radius("1e300").is_err() && radius("0").is_err());
        assert!(jobs("0").is_err() && jobs("1000").is_err() && jobs("6") == Ok(6));
        assert!(offset("0,0,0").is_err() && offset("0,0,-0.1").is_ok() && offset("1,2").is_err());
        assert!(offset("0,0,-1e300").is_err());
        assert!(tare("1e300").is_err());
        assert_eq!(tare("auto"), Ok(haptimap::ingest::Tare::Auto));
        assert_eq!(tare("0.5"), Ok(haptimap::ingest::Tare::Seconds(0.5)));
        assert!(offset_or_auto("0,0,0").is_err() && offset_or_auto("auto").is_ok());
        assert!(point("0,0,0").is_ok() && point("0,0,3").is_err() && point("1,2").is_err());
        assert!(speed("2").unwrap_err().contains("(0, 0.25] m/s"));
        assert!(seed("-1").unwrap_err().contains("not a seed: a whole number from 0"));
        assert_eq!(seed("7"), Ok(7));
    }
}

range_parser!(
    /// A length to go: (0, 10] m.
    length, 0.0, 10.0, true, "m"
);
range_parser!(
    /// A coordinate in the fixed frame: within ±100 m.
    coordinate, -100.0, 100.0, false, "m"
);
range_parser!(
    /// A control rate: [50, 1000] Hz.
    rate, 50.0, 1000.0, false, "Hz"
);
range_parser!(
    /// An arm's Cartesian stiffness: (0, 100000] N/m.
    stiffness, 0.0, 100_000.0, true, "N/m"
);
range_parser!(
    /// A damping: [0, 10000] N·s/m.
    damping, 0.0, 10_000.0, false, "N·s/m"
);
range_parser!(
    /// A force that aborts a run: (0, 500] N.
    abort_force, 0.0, 500.0, true, "N"
);
range_parser!(
    /// A tracking-error limit: (0, 0.5] m.
    tracking, 0.0, 0.5, true, "m"
);
range_parser!(
    /// A start height above the surface: [0, 0.5] m.
    clearance, 0.0, 0.5, false, "m"
);
range_parser!(
    /// An apparent mass: [0.2, 100] kg.
    mass, 0.2, 100.0, false, "kg"
);

/// A box `X0,X1,Y0,Y1,Z0,Z1` in metres, each low end below its high end.
pub fn workspace(s: &str) -> Result<[f64; 6], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("`{s}`: {e}"))?;
    let b: [f64; 6] = v.try_into().map_err(|_| format!("`{s}` is not X0,X1,Y0,Y1,Z0,Z1 (six numbers)"))?;
    if b.iter().any(|x| !x.is_finite() || x.abs() > 100.0) {
        return Err(format!("`{s}`: each bound must be within ±100 m"));
    }
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        if b[2 * k] >= b[2 * k + 1] {
            return Err(format!("`{s}`: the {axis} range {} to {} is empty", b[2 * k], b[2 * k + 1]));
        }
    }
    Ok(b)
}

range_parser!(
    /// A pace: (0, 1000] times real time.
    realtime, 0.0, 1000.0, true, "x real time"
);
