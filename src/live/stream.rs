//! A stream's arrivals on the live robot's clock: its rate, measured at the start, and its age.

/// One stream's arrivals: for its rate and its age.
#[derive(Clone, Debug, Default)]
pub struct Stream {
    /// Messages taken.
    pub count: u64,
    /// When the last one arrived, on the robot's clock \[ns\].
    pub last_arrival: Option<i64>,
    /// The stamps of the first messages, for the rate.
    first: Vec<i64>,
}

/// How many arrivals measure a stream's rate.
const RATE_SAMPLES: usize = 50;

impl Stream {
    /// A message stamped `stamp` arrived at `now` (both \[ns\]).
    pub(crate) fn arrived(&mut self, now: i64, stamp: i64) {
        self.count += 1;
        self.last_arrival = Some(now);
        if self.first.len() < RATE_SAMPLES {
            self.first.push(stamp);
        }
    }

    /// The stream's period, the median interval of its first messages' stamps \[ns\] (`None`
    /// before three): the sender's rate, which the receiver's polling does not blur.
    pub fn period_ns(&self) -> Option<i64> {
        let mut d: Vec<i64> = self.first.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0).collect();
        if d.len() < 2 {
            return None;
        }
        d.sort_unstable();
        Some(d[d.len() / 2])
    }

    /// Its rate \[Hz\].
    pub fn rate_hz(&self) -> Option<f64> {
        self.period_ns().map(|p| 1e9 / p as f64)
    }
}
