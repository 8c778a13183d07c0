//! Flow rate and clogging from the exit events of a discharge.
//!
//! A clog is a gap of at least `clog_time` with no particle out. The flowing intervals
//! are the stretches between clogs. Q is the discharged mass over the flowing time
//! (the slope of M(t) over the flowing intervals); its 95 % interval comes from batch
//! means: the flowing time is cut into equal batches, and the spread of the batch rates
//! gives a Student-t interval for the mean rate.

use serde::{Deserialize, Serialize};

/// One particle leaving the silo.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exit {
    /// When it was removed, s.
    pub time: f64,
    /// Its mass, kg.
    pub mass: f64,
}

/// A clog: no exit from `start` for `duration` seconds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clog {
    /// Time of the last exit before the clog (or the opening), s.
    pub start: f64,
    /// Length of the gap, s (to the end of the run if permanent).
    pub duration: f64,
    /// Whether the run ended inside it.
    pub permanent: bool,
}

/// The flow measurement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FlowRate {
    /// Q, kg/s (None when fewer than two exits flow).
    pub mass_rate: Option<f64>,
    /// Half-width of the 95 % interval of Q, kg/s (None with fewer than 4 batches).
    pub mass_ci95: Option<f64>,
    /// Particles per second.
    pub count_rate: Option<f64>,
    /// Half-width of its 95 % interval.
    pub count_ci95: Option<f64>,
    /// Flowing intervals used for Q, [start, end] in s.
    pub flowing: Vec<[f64; 2]>,
    /// Total flowing time, s.
    pub flowing_time: f64,
    /// Clogs (gaps of at least `clog_time`).
    pub clogs: Vec<Clog>,
}

/// Measure Q from `exits` (in time order) between `from` and `to`; `opened` is the
/// opening time (a gap before the first exit counts as a clog too).
pub fn measure(
    exits: &[Exit],
    opened: f64,
    from: f64,
    to: f64,
    clog_time: f64,
    batches: usize,
) -> FlowRate {
    // Clogs over the whole discharge.
    let mut clogs = Vec::new();
    let mut last = opened;
    for e in exits {
        if e.time - last >= clog_time {
            clogs.push(Clog {
                start: last,
                duration: e.time - last,
                permanent: false,
            });
        }
        last = e.time;
    }
    if to - last >= clog_time {
        clogs.push(Clog {
            start: last,
            duration: to - last,
            permanent: true,
        });
    }
    // Flowing intervals inside the measurement window.
    let window: Vec<Exit> = exits
        .iter()
        .copied()
        .filter(|e| e.time >= from && e.time <= to)
        .collect();
    let mut flowing: Vec<(usize, usize)> = Vec::new(); // index ranges into `window`
    let mut start = 0;
    for k in 1..=window.len() {
        let split = k == window.len() || window[k].time - window[k - 1].time >= clog_time;
        if split {
            if k - start >= 2 {
                flowing.push((start, k - 1));
            }
            start = k;
        }
    }
    let flowing_time: f64 = flowing
        .iter()
        .map(|&(a, b)| window[b].time - window[a].time)
        .sum();
    let mut out = FlowRate {
        mass_rate: None,
        mass_ci95: None,
        count_rate: None,
        count_ci95: None,
        flowing: flowing
            .iter()
            .map(|&(a, b)| [window[a].time, window[b].time])
            .collect(),
        flowing_time,
        clogs,
    };
    if flowing_time <= 0.0 {
        return out;
    }
    // The first exit of an interval opens it; the mass that flows is what follows.
    let mass: f64 = flowing
        .iter()
        .map(|&(a, b)| window[a + 1..=b].iter().map(|e| e.mass).sum::<f64>())
        .sum();
    let count: usize = flowing.iter().map(|&(a, b)| b - a).sum();
    out.mass_rate = Some(mass / flowing_time);
    out.count_rate = Some(count as f64 / flowing_time);
    // Batch means over the flowing time laid end to end.
    let batches = batches.max(1);
    let width = flowing_time / batches as f64;
    let mut bm = vec![0.0f64; batches];
    let mut bc = vec![0.0f64; batches];
    let mut offset = 0.0;
    for &(a, b) in &flowing {
        let t0 = window[a].time;
        for e in &window[a + 1..=b] {
            let pos = offset + (e.time - t0);
            let k = ((pos / width) as usize).min(batches - 1);
            bm[k] += e.mass;
            bc[k] += 1.0;
        }
        offset += window[b].time - t0;
    }
    if batches >= 4 && count >= 4 * batches {
        let half = |v: &[f64]| {
            let rates: Vec<f64> = v.iter().map(|x| x / width).collect();
            crate::stats::mean_ci95(&rates).1
        };
        out.mass_ci95 = Some(half(&bm));
        out.count_ci95 = Some(half(&bc));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_flow_rate_and_interval() {
        // 100 exits a second of 1 g each, with a little jitter.
        let exits: Vec<Exit> = (0..1000)
            .map(|k| Exit {
                time: 0.1 + k as f64 * 0.01 + 0.003 * ((k * 7919 % 13) as f64 / 13.0 - 0.5),
                mass: 1e-3,
            })
            .collect();
        let q = measure(&exits, 0.0, 0.0, 10.2, 1.0, 10);
        let rate = q.mass_rate.unwrap();
        assert!((rate - 0.1).abs() < 1e-3, "{rate}");
        let ci = q.mass_ci95.unwrap();
        assert!(ci > 0.0 && ci < 0.01, "{ci}");
        assert!(q.clogs.is_empty());
        assert_eq!(q.flowing.len(), 1);
    }

    #[test]
    fn clogs_split_the_flow_and_a_final_one_is_permanent() {
        let mut exits: Vec<Exit> = (0..100)
            .map(|k| Exit {
                time: k as f64 * 0.01,
                mass: 1.0,
            })
            .collect();
        exits.extend((0..100).map(|k| Exit {
            time: 3.0 + k as f64 * 0.01,
            mass: 1.0,
        }));
        let q = measure(&exits, 0.0, 0.0, 6.0, 1.0, 4);
        assert_eq!(q.flowing.len(), 2);
        assert_eq!(q.clogs.len(), 2);
        assert!(!q.clogs[0].permanent && q.clogs[1].permanent);
        assert!((q.clogs[0].duration - (3.0 - 0.99)).abs() < 1e-12);
        // 198 particles over 2 × 0.99 s
        assert!((q.count_rate.unwrap() - 198.0 / 1.98).abs() < 1e-9);
    }

    #[test]
    fn no_exits_no_rate() {
        let q = measure(&[], 0.0, 0.0, 5.0, 1.0, 10);
        assert!(q.mass_rate.is_none());
        assert_eq!(q.clogs.len(), 1);
        assert!(q.clogs[0].permanent);
    }
}
