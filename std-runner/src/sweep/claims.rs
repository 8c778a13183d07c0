//! The seed paper's claims, each judged by one pure function of the sweep's numbers:
//! what the sweep shows (`here`) and a verdict ("reproduced", "partly", "not
//! reproduced", "not evaluated", ...). [`all`] gathers them in the report's order from
//! the data and the fits; every other function takes plain numbers and is unit-tested.

use super::data::{
    key, long_time_q, mean_orifice_centre, mean_pk, Ratios, RunPoint, SeedMean, SweepData,
};
use super::fits::{well_determined, JandaFits};
use crate::fit::{janda_d_min, Fit};

/// One row of the claims table.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// The claim, as the seed paper makes it.
    pub claim: String,
    /// What this sweep shows.
    pub here: String,
    /// The verdict.
    pub verdict: String,
}

fn row(claim: &str, here: impl Into<String>, verdict: impl Into<String>) -> Claim {
    Claim {
        claim: claim.to_string(),
        here: here.into(),
        verdict: verdict.into(),
    }
}

/// Every claim of the report, in its order.
pub fn all(data: &SweepData, janda: &JandaFits, pattern: &[(f64, f64)]) -> Vec<Claim> {
    let f0 = key(0.0);
    let static_runs: Vec<StaticOrifice> = data
        .by_fd
        .iter()
        .filter(|((f, _), _)| *f == f0)
        .map(|((_, d), p)| static_orifice(data.dd(*d), p))
        .collect();
    let small_rot: Vec<&RunPoint> = data
        .runs
        .iter()
        .filter(|r| r.f > 0.0 && r.d / data.d_p < 2.5)
        .collect();
    let flowing = small_rot.iter().filter(|r| !r.summary.clogged).count();
    let fits: Vec<(f64, &Fit)> = janda
        .fits
        .iter()
        .map(|(f, fit)| (data.hz(*f), fit))
        .collect();
    let mut out = vec![
        static_clog_threshold(&static_runs),
        rotation_keeps_small_orifices_flowing(flowing, small_rot.len()),
    ];
    out.extend(trend_pair(
        data,
        "Q",
        &|p| long_time_q(p),
        3.3,
        0.8,
        [
            "D ≤ 3.3 d: Q rises strongly with f",
            "D > 3.3 d: Q(f) weakly non-monotonic, minimum ≈ 95 % of Q(f = 1 Hz)",
        ],
    ));
    out.push(janda_constants(&fits));
    out.push(static_d_min(janda.fits.get(&f0), data.d_p));
    out.push(orifice_fields(&orifice_centres(data, 3.3)));
    // ⟨p^k⟩: rising with f for small orifices; a shallow minimum (≈ 95 %) for large ones.
    out.extend(trend_pair(
        data,
        "⟨p^k⟩",
        &|p| mean_pk(p),
        3.45,
        1.0,
        [
            "D ≤ 3.45 d: ⟨p^k⟩ rises monotonically with f",
            "large D: ⟨p^k⟩(f) non-monotonic, minimum ≈ 95 % of its f = 1 Hz value",
        ],
    ));
    out.push(funnel_to_mass_flow(pattern));
    out
}

/// The two trend claims of a value: a rise for D/d ≤ `small_limit`, a dip above.
fn trend_pair(
    data: &SweepData,
    what: &str,
    value: &SeedMean,
    small_limit: f64,
    rise_below: f64,
    labels: [&str; 2],
) -> [Claim; 2] {
    let freqs: Vec<f64> = data.freqs.iter().map(|&f| data.hz(f)).collect();
    let per_d = |small: bool| -> Vec<(f64, Ratios)> {
        data.ds
            .iter()
            .filter(|&&d| (data.dd(d) <= small_limit) == small)
            .filter_map(|&d| Some((data.dd(d), data.ratios(d, value)?)))
            .collect()
    };
    let f_ref = data.hz(data.f_ref);
    [
        trend(
            labels[0],
            what,
            f_ref,
            &freqs,
            &per_d(true),
            true,
            rise_below,
        ),
        trend(
            labels[1],
            what,
            f_ref,
            &freqs,
            &per_d(false),
            false,
            rise_below,
        ),
    ]
}

/// One static orifice of the threshold claim, over its seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticOrifice {
    /// D/d.
    pub dd: f64,
    /// Whether every seed's run ended permanently clogged.
    pub clogged: bool,
    /// For runs to the end (`discharge.until_end`): their permanent-clog criterion (no
    /// exit for this long), s; `None` for runs in a fixed window.
    pub to_end: Option<f64>,
    /// Time from the opening to the start of each clogged run's permanent clog, s.
    pub clog_after_s: Vec<f64>,
}

/// The [`StaticOrifice`] of the runs of one static D: its runs to the end when it has
/// any (the paper's definition of a clog), else all its runs.
pub fn static_orifice(dd: f64, runs: &[&RunPoint]) -> StaticOrifice {
    let to_end: Vec<&RunPoint> = runs
        .iter()
        .copied()
        .filter(|r| r.summary.permanent_clog_time_s.is_some())
        .collect();
    let used: Vec<&RunPoint> = if to_end.is_empty() {
        runs.to_vec()
    } else {
        to_end
    };
    StaticOrifice {
        dd,
        clogged: used.iter().all(|r| r.summary.clogged),
        to_end: used
            .iter()
            .filter_map(|r| r.summary.permanent_clog_time_s)
            .reduce(crate::maths::max),
        clog_after_s: used
            .iter()
            .filter(|r| r.summary.clogged)
            .filter_map(|r| {
                let opened = r.summary.fill?.opening_time_s;
                Some(r.summary.clog_time_s? - opened)
            })
            .collect(),
    }
}

/// "f = 0: permanent clogs below ≈ 4.5–4.8 d", from the static orifices: judged on those
/// run to the end when there are any (the paper's "until empty or clogged"; the clog
/// criterion and each clog's time after the opening are stated), else on all.
pub fn static_clog_threshold(orifices: &[StaticOrifice]) -> Claim {
    const CLAIM: &str = "f = 0: permanent clogs below ≈ 4.5–4.8 d";
    if orifices.is_empty() {
        return row(CLAIM, "no f = 0 runs", "not evaluated");
    }
    let to_end: Vec<&StaticOrifice> = orifices.iter().filter(|o| o.to_end.is_some()).collect();
    let used: Vec<&StaticOrifice> = if to_end.is_empty() {
        orifices.iter().collect()
    } else {
        to_end
    };
    let static_runs: Vec<(f64, bool)> = used.iter().map(|o| (o.dd, o.clogged)).collect();
    let clog_max = static_runs
        .iter()
        .filter(|r| r.1)
        .map(|r| r.0)
        .fold(f64::NAN, crate::maths::max);
    let flow_min = static_runs
        .iter()
        .filter(|r| !r.1)
        .map(|r| r.0)
        .fold(f64::NAN, crate::maths::min);
    let verdict = if clog_max.is_finite() && flow_min.is_finite() && clog_max < flow_min {
        // The threshold lies in [clog_max, flow_min]: does that meet the paper's?
        if clog_max <= 4.8 && flow_min >= 4.5 {
            "reproduced".to_string()
        } else {
            format!(
                "partly: a sharp threshold, at {clog_max:.2}–{flow_min:.2} d instead of 4.5–4.8 d"
            )
        }
    } else if clog_max.is_finite() && flow_min.is_finite() {
        "not reproduced (clogs and flow interleave in D)".to_string()
    } else if clog_max.is_finite() || flow_min.is_finite() {
        "not evaluated (the grid does not bracket the threshold)".to_string()
    } else {
        "not evaluated".to_string()
    };
    let mut here = format!("clogged up to {clog_max:.2} d, flowing from {flow_min:.2} d");
    if let Some(criterion) = used
        .iter()
        .filter_map(|o| o.to_end)
        .reduce(crate::maths::max)
    {
        let times: Vec<String> = used
            .iter()
            .filter(|o| !o.clog_after_s.is_empty())
            .map(|o| {
                let t: Vec<String> = o.clog_after_s.iter().map(|t| format!("{t:.2}")).collect();
                format!("{:.2} d after {} s", o.dd, t.join(", "))
            })
            .collect();
        here = format!(
            "run to the end (permanent clog: no exit for {criterion} s): {here}{}",
            if times.is_empty() {
                String::new()
            } else {
                format!("; clogs: {}", times.join("; "))
            }
        );
    }
    row(CLAIM, here, verdict)
}

/// "rotation keeps D ≈ 2 d flowing", from how many of the `total` rotating runs below
/// 2.5 d ended unclogged.
pub fn rotation_keeps_small_orifices_flowing(flowing: usize, total: usize) -> Claim {
    const CLAIM: &str = "rotation keeps D ≈ 2 d flowing";
    if total == 0 {
        return row(CLAIM, "no rotating runs below 2.5 d", "not evaluated");
    }
    row(
        CLAIM,
        format!("{flowing} of {total} rotating runs below 2.5 d end unclogged"),
        if flowing == total {
            "reproduced"
        } else if flowing > 0 {
            "partly"
        } else {
            "not reproduced"
        },
    )
}

/// A trend claim (`label`) of `what` over f, from the ratios to f_ref of each orifice
/// (`per_d`: D/d and its (f, ratio, half-width) by increasing f); `rising`: a rise to
/// below `rise_below` at the lowest f is claimed, else a dip ([`trend_verdict`]).
pub fn trend(
    label: &str,
    what: &str,
    f_ref: f64,
    freqs: &[f64],
    per_d: &[(f64, Ratios)],
    rising: bool,
    rise_below: f64,
) -> Claim {
    let mut lines = Vec::new();
    let mut verdicts = Vec::new();
    for (dd, r) in per_d {
        lines.push(format!(
            "{dd:.2} d: {}",
            r.iter()
                .map(|x| format!("{:.2}±{:.2}", x.1, x.2))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        verdicts.push(trend_verdict(r, rising, rise_below));
    }
    let verdict = if verdicts.is_empty() {
        format!("not evaluated (needs {what} at 3 or more f)")
    } else if verdicts.iter().all(|&v| v == Trend::Yes) {
        "reproduced".into()
    } else if verdicts.contains(&Trend::Yes) || verdicts.contains(&Trend::Partly) {
        "partly".into()
    } else if verdicts.iter().all(|&v| v == Trend::Unresolved) {
        "not resolved (95 % intervals too wide for the effect)".into()
    } else {
        "not reproduced".into()
    };
    let here = if lines.is_empty() {
        "–".into()
    } else {
        format!(
            "{what} / {what}(f = {f_ref} Hz) at f = {}: {}",
            freqs
                .iter()
                .map(|f| f.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            lines.join("; ")
        )
    };
    row(label, here, verdict)
}

/// "C constant across f; α₁, α₂ change monotonically", from the Janda fits by
/// increasing f (in Hz): C is consistent with one value when the χ² of the weighted mean
/// of the well-determined fits' C per degree of freedom is below 3; α₁ and α₂ only need
/// to be monotonic (nothing is said about significance).
pub fn janda_constants(fits: &[(f64, &Fit)]) -> Claim {
    const CLAIM: &str = "C constant across f; α₁, α₂ change monotonically";
    if fits.len() < 2 {
        return row(
            CLAIM,
            "fewer than two frequencies with a Janda fit",
            "not evaluated",
        );
    }
    let cs: Vec<String> = fits
        .iter()
        .map(|(f, fit)| {
            format!(
                "f = {}: C = {:.0} ± {:.0}",
                f,
                fit.params[0],
                fit.std_error(0)
            )
        })
        .collect();
    let c: Vec<(f64, f64)> = fits
        .iter()
        .filter(|(_, fit)| well_determined(fit))
        .map(|(_, fit)| (fit.params[0], fit.std_error(0)))
        .collect();
    let w: f64 = c.iter().map(|x| 1.0 / (x.1 * x.1)).sum();
    let mean = c.iter().map(|x| x.0 / (x.1 * x.1)).sum::<f64>() / w;
    let chi2 = c
        .iter()
        .map(|x| (x.0 - mean) / x.1 * ((x.0 - mean) / x.1))
        .sum::<f64>()
        / (c.len() - 1) as f64;
    let monotonic = |k: usize| {
        let v: Vec<f64> = fits.iter().map(|(_, fit)| fit.params[k]).collect();
        v.windows(2).all(|w| w[1] >= w[0]) || v.windows(2).all(|w| w[1] <= w[0])
    };
    // Needs two well-determined fits to say anything about C.
    let constant = c.len() >= 2 && chi2.is_finite() && chi2 < 3.0;
    let mono = [monotonic(1), monotonic(2)];
    let verdict = match (constant, mono.iter().filter(|&&m| m).count()) {
        _ if c.len() < 2 => "not evaluated (fewer than two well-determined fits)",
        (true, 2) => "reproduced",
        (false, 0) => "not reproduced",
        _ => "partly",
    };
    row(
        CLAIM,
        format!(
            "{}; {} well-determined fits, χ²/dof of one C over them = {chi2:.2}; α₁ monotonic: {}, α₂ monotonic: {}",
            cs.join("; "),
            c.len(),
            mono[0],
            mono[1]
        ),
        verdict,
    )
}

/// "D_min(f = 0) ≈ 1.5 d", from the Janda fit at f = 0 (`d_p`: the particle diameter).
pub fn static_d_min(fit: Option<&Fit>, d_p: f64) -> Claim {
    const CLAIM: &str = "D_min(f = 0) ≈ 1.5 d";
    match fit {
        Some(fit) => {
            let (dm, e) = janda_d_min(fit);
            row(
                CLAIM,
                format!("{:.2} ± {:.2} d", dm / d_p, e / d_p),
                if (dm / d_p - 1.52).abs() < 2.0 * e / d_p + 0.3 {
                    "reproduced"
                } else {
                    "not reproduced"
                },
            )
        }
        None => row(
            CLAIM,
            "no Janda fit at f = 0 (needs ≥ 4 flowing orifices)",
            "not evaluated",
        ),
    }
}

/// "funnel flow at f = 0 turning to mass flow under rotation", from the flow-pattern
/// index (f in Hz, index) at the largest orifice by increasing f.
pub fn funnel_to_mass_flow(pattern: &[(f64, f64)]) -> Claim {
    const CLAIM: &str = "funnel flow at f = 0 turning to mass flow under rotation";
    match (pattern.first(), pattern.last()) {
        (Some(a), Some(b)) if pattern.len() >= 2 => {
            let here = format!(
                "flow-pattern index {}",
                pattern
                    .iter()
                    .map(|p| format!("{:.2} at {} Hz", p.1, p.0))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let rising = pattern.windows(2).all(|w| w[1].1 >= w[0].1);
            let verdict = if a.1 < 0.5 && b.1 >= 0.5 {
                "reproduced"
            } else if rising && b.1 > 1.2 * a.1 {
                "partly: the wall region speeds up steadily with f, but the flow stays funnel-like"
            } else {
                "not reproduced"
            };
            row(CLAIM, here, verdict)
        }
        _ => row(
            CLAIM,
            "needs fields/fields.csv of two or more f at the largest D",
            "not evaluated",
        ),
    }
}

/// One orifice's centre values over f: (f in Hz, mean over seeds, 95 % half-width) by
/// increasing f, of φ, P_z (kg/(m² s)) and V_z (m/s) at r = 0, z = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct OrificeCentre {
    /// D/d.
    pub dd: f64,
    /// Volume fraction φ.
    pub phi: Vec<(f64, f64, f64)>,
    /// Vertical momentum density P_z.
    pub pz: Vec<(f64, f64, f64)>,
    /// Vertical velocity V_z.
    pub vz: Vec<(f64, f64, f64)>,
}

/// The orifice-centre values of every D above `dd_above` d at the frequencies where φ,
/// P_z and V_z are all known (flowing runs with a `[cg]` table), when there are three
/// or more.
fn orifice_centres(data: &SweepData, dd_above: f64) -> Vec<OrificeCentre> {
    data.ds
        .iter()
        .filter(|&&d| data.dd(d) > dd_above)
        .filter_map(|&d| {
            let mut c = OrificeCentre {
                dd: data.dd(d),
                phi: Vec::new(),
                pz: Vec::new(),
                vz: Vec::new(),
            };
            for &f in &data.freqs {
                let at = |column: &'static str| {
                    let (v, ci) = data.mean(f, d, &|p| mean_orifice_centre(p, column))?;
                    Some((data.hz(f), v, ci))
                };
                if let (Some(phi), Some(pz), Some(vz)) = (
                    at("volume_fraction"),
                    at("momentum_z_kg_m2s"),
                    at("velocity_z_m_s"),
                ) {
                    c.phi.push(phi);
                    c.pz.push(pz);
                    c.vz.push(vz);
                }
            }
            (c.phi.len() >= 3).then_some(c)
        })
        .collect()
}

/// How a value's course over f, (f, value, 95 % half-width) by increasing f, bears on
/// monotonicity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Course {
    /// Some intermediate f lies below (or above) an f before it and one after it
    /// beyond the 95 % intervals: non-monotonic, shown.
    NonMonotonic,
    /// The values themselves go down and up (or up and down), within the intervals.
    Unresolved,
    /// The values are monotonic in f.
    Monotonic,
}

impl Course {
    /// How the report writes it.
    pub fn word(self) -> &'static str {
        match self {
            Course::NonMonotonic => "non-monotonic",
            Course::Unresolved => "unresolved",
            Course::Monotonic => "monotonic",
        }
    }
}

/// The [`Course`] of `v`: (f, value, 95 % half-width) by increasing f.
pub fn course(v: &[(f64, f64, f64)]) -> Course {
    let n = v.len();
    let beyond = |j: usize, below: bool| {
        let apart = |a: &(f64, f64, f64), b: &(f64, f64, f64)| {
            if below {
                a.1 + a.2 < b.1 - b.2
            } else {
                a.1 - a.2 > b.1 + b.2
            }
        };
        v[..j].iter().any(|a| apart(&v[j], a)) && v[j + 1..].iter().any(|b| apart(&v[j], b))
    };
    let point = |j: usize, below: bool| {
        let apart = |a: f64, b: f64| if below { a < b } else { a > b };
        v[..j].iter().any(|a| apart(v[j].1, a.1)) && v[j + 1..].iter().any(|b| apart(v[j].1, b.1))
    };
    if n >= 3 && (1..n - 1).any(|j| beyond(j, true) || beyond(j, false)) {
        Course::NonMonotonic
    } else if n >= 3 && (1..n - 1).any(|j| point(j, true) || point(j, false)) {
        Course::Unresolved
    } else {
        Course::Monotonic
    }
}

/// "large D: orifice φ and P_z non-monotonic in f, V_z monotonic" (§III.B, Fig. 6: P_z
/// and φ at the orifice larger at f = 0 and 1 Hz than at 0.3 Hz; the velocity changes
/// less, monotonically), from the orifice-centre values of each large D. Per D: shown
/// when φ and P_z are non-monotonic beyond the 95 % intervals ([`course`]) and V_z is
/// not; reproduced when shown at every such D whose values all have intervals. A D with
/// a value without one is listed, not judged, and the verdict names the orifices it
/// covers.
pub fn orifice_fields(per_d: &[OrificeCentre]) -> Claim {
    const CLAIM: &str = "large D: orifice φ and P_z non-monotonic in f, V_z monotonic";
    if per_d.is_empty() {
        return row(
            CLAIM,
            "needs fields/orifice_profile.csv ([cg] runs) at 3 or more f for D > 3.3 d",
            "not evaluated",
        );
    }
    let list = |v: &[(f64, f64, f64)], digits: usize| {
        v.iter()
            .map(|x| {
                if x.2.is_finite() {
                    format!("{:.*}±{:.*}", digits, x.1, digits, x.2)
                } else {
                    format!("{:.*} (no interval)", digits, x.1)
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    // A run made before `cg_samples.csv` had the per-sample centre values, alone at its
    // (D, f), gives a value without an interval: that D's courses would be only the
    // points' order, not evidence, so it is listed and not judged.
    let mut lines = Vec::new();
    let mut shown = Vec::new();
    let (mut judged_at, mut unjudged) = (Vec::new(), Vec::new());
    for c in per_d {
        let freqs: Vec<String> = c.phi.iter().map(|x| x.0.to_string()).collect();
        let judged = c
            .phi
            .iter()
            .chain(&c.pz)
            .chain(&c.vz)
            .all(|x| x.2.is_finite());
        let (phi, pz, vz) = (course(&c.phi), course(&c.pz), course(&c.vz));
        let word = |k: Course| {
            if judged {
                format!(" ({})", k.word())
            } else {
                String::new()
            }
        };
        lines.push(format!(
            "{:.2} d at f = {} Hz: φ {}{}; P_z {} kg/(m² s){}; V_z {} m/s{}{}",
            c.dd,
            freqs.join(", "),
            list(&c.phi, 3),
            word(phi),
            list(&c.pz, 1),
            word(pz),
            list(&c.vz, 3),
            word(vz),
            if judged { "" } else { " (not judged)" },
        ));
        if !judged {
            unjudged.push(format!("{:.2} d", c.dd));
            continue;
        }
        judged_at.push(format!("{:.2} d", c.dd));
        shown.push(match (phi, pz, vz) {
            (Course::NonMonotonic, Course::NonMonotonic, v) if v != Course::NonMonotonic => {
                Trend::Yes
            }
            (Course::NonMonotonic, _, _) | (_, Course::NonMonotonic, _) => Trend::Partly,
            (Course::Unresolved, _, _) | (_, Course::Unresolved, _) => Trend::Unresolved,
            _ => Trend::No,
        });
    }
    let judged = if shown.is_empty() {
        "not evaluated: at every orifice some f has a single run without per-sample orifice-centre values in fields/cg_samples.csv (made before they were written), so no 95 % interval; rerun it or add a seed"
    } else if shown.iter().all(|&t| t == Trend::Yes) {
        "reproduced"
    } else if shown.iter().any(|&t| t == Trend::Yes || t == Trend::Partly) {
        "partly"
    } else if shown.iter().all(|&t| t == Trend::Unresolved) {
        "not resolved (95 % intervals too wide for the effect)"
    } else if shown.contains(&Trend::Unresolved) {
        "not resolved or not reproduced (see the orifices)"
    } else {
        "not reproduced"
    };
    let verdict = if unjudged.is_empty() || shown.is_empty() {
        judged.to_string()
    } else {
        format!(
            "{judged} at {} (not judged at {}: a value without an interval)",
            judged_at.join(", "),
            unjudged.join(", ")
        )
    };
    row(CLAIM, lines.join("; "), verdict)
}

/// How one D's ratios r(f) = value(f)/value(f_ref) bear out a claimed trend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trend {
    /// The trend is there beyond the 95 % intervals.
    Yes,
    /// A rise, but with a significant drop on the way.
    Partly,
    /// The intervals are wider than the 5 % effect looked for.
    Unresolved,
    /// The data contradict it.
    No,
}

/// `r`: (f, ratio, 95 % half-width) by increasing f, the last at f_ref (ratio 1).
/// `rising`: the claim is a rise from the lowest f, to below `rise_below` there beyond
/// its interval, with no significant drop between neighbouring f. Otherwise the claim is
/// a dip: some intermediate f lies below both ends beyond the intervals (below the f_ref
/// end only: partly).
pub fn trend_verdict(r: &[(f64, f64, f64)], rising: bool, rise_below: f64) -> Trend {
    if r.len() < 3 || r.iter().any(|x| !(x.1.is_finite() && x.2.is_finite())) {
        return Trend::Unresolved;
    }
    if rising {
        let rise = r[0].1 + r[0].2 < rise_below;
        let drops = r.windows(2).any(|w| w[1].1 + w[1].2 < w[0].1 - w[0].2);
        return match (rise, drops) {
            (true, false) => Trend::Yes,
            (true, true) => Trend::Partly,
            _ => Trend::No,
        };
    }
    let inner = &r[1..r.len() - 1];
    let min = *inner
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("three points");
    if min.1 + min.2 < 1.0 && min.1 + min.2 < r[0].1 - r[0].2 {
        Trend::Yes
    } else if min.1 + min.2 < 1.0 {
        // Below the f_ref end only.
        Trend::Partly
    } else if min.2 > 0.05 {
        Trend::Unresolved
    } else {
        Trend::No
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::Fit;

    #[test]
    fn trend_verdicts_need_the_effect_beyond_the_intervals() {
        let rise = [(0.0, 0.5, 0.05), (0.3, 0.8, 0.05), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&rise, true, 0.8), Trend::Yes);
        // The same ratios with intervals as wide as the rise: not shown.
        let wide = [(0.0, 0.5, 0.4), (0.3, 0.8, 0.4), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&wide, true, 0.8), Trend::No);
        // A rise with a significant drop on the way.
        let bumpy = [
            (0.0, 0.5, 0.02),
            (0.3, 1.3, 0.02),
            (0.6, 0.9, 0.02),
            (1.0, 1.0, 0.0),
        ];
        assert_eq!(trend_verdict(&bumpy, true, 0.8), Trend::Partly);
        // A 5 % dip resolved by 1 % intervals; unresolved by 8 % ones; absent.
        let dip = [(0.0, 1.0, 0.01), (0.3, 0.95, 0.01), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&dip, false, 1.0), Trend::Yes);
        let one_sided = [(0.0, 0.95, 0.01), (0.3, 0.95, 0.01), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&one_sided, false, 1.0), Trend::Partly);
        let noisy = [(0.0, 1.0, 0.08), (0.3, 0.95, 0.08), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&noisy, false, 1.0), Trend::Unresolved);
        let flat = [(0.0, 1.0, 0.01), (0.3, 1.02, 0.01), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&flat, false, 1.0), Trend::No);
    }

    fn window(dd: f64, clogged: bool) -> StaticOrifice {
        StaticOrifice {
            dd,
            clogged,
            to_end: None,
            clog_after_s: if clogged { vec![0.5] } else { Vec::new() },
        }
    }

    #[test]
    fn the_static_threshold_must_bracket_the_papers() {
        let v = |runs: &[(f64, bool)]| {
            let o: Vec<StaticOrifice> = runs.iter().map(|&(d, c)| window(d, c)).collect();
            static_clog_threshold(&o).verdict
        };
        assert_eq!(v(&[]), "not evaluated");
        assert_eq!(v(&[(4.0, true), (5.0, false)]), "reproduced");
        assert_eq!(
            v(&[(3.0, true), (3.5, false)]),
            "partly: a sharp threshold, at 3.00–3.50 d instead of 4.5–4.8 d"
        );
        assert_eq!(
            v(&[(3.0, false), (4.0, true)]),
            "not reproduced (clogs and flow interleave in D)"
        );
        assert_eq!(
            v(&[(3.0, true)]),
            "not evaluated (the grid does not bracket the threshold)"
        );
        let c = static_clog_threshold(&[window(4.0, true), window(5.0, false)]);
        assert_eq!(c.here, "clogged up to 4.00 d, flowing from 5.00 d");
    }

    #[test]
    fn the_static_threshold_uses_the_runs_to_the_end_when_present() {
        let to_end = |dd, clogged, after: &[f64]| StaticOrifice {
            dd,
            clogged,
            to_end: Some(5.0),
            clog_after_s: after.to_vec(),
        };
        // In a window, 3.5 d flowed; run to the end, 4 d clogged too (after 3.1 s).
        let c = static_clog_threshold(&[
            window(3.0, true),
            window(3.5, false),
            window(4.0, false),
            window(5.0, false),
            to_end(3.0, true, &[0.4, 0.7]),
            to_end(4.0, true, &[3.1]),
            to_end(5.0, false, &[]),
        ]);
        assert_eq!(c.verdict, "reproduced");
        assert_eq!(
            c.here,
            "run to the end (permanent clog: no exit for 5 s): clogged up to 4.00 d, \
             flowing from 5.00 d; clogs: 3.00 d after 0.40, 0.70 s; 4.00 d after 3.10 s"
        );
        // The window runs alone give the lower threshold.
        let w = static_clog_threshold(&[window(3.0, true), window(3.5, false)]);
        assert!(w.verdict.starts_with("partly"), "{}", w.verdict);
    }

    #[test]
    fn monotonicity_needs_the_reversal_beyond_the_intervals() {
        // The paper's P_z: larger (in magnitude) at 0 and 1 Hz than at 0.3 Hz.
        let dip = [(0.0, -330.0, 5.0), (0.3, -310.0, 5.0), (1.0, -335.0, 5.0)];
        assert_eq!(course(&dip), Course::NonMonotonic);
        let wide = [
            (0.0, -330.0, 15.0),
            (0.3, -310.0, 15.0),
            (1.0, -335.0, 15.0),
        ];
        assert_eq!(course(&wide), Course::Unresolved);
        // Beyond one end only: not shown.
        let one_end = [(0.0, -315.0, 5.0), (0.3, -310.0, 5.0), (1.0, -335.0, 5.0)];
        assert_eq!(course(&one_end), Course::Unresolved);
        let mono = [
            (0.0, -0.40, 0.01),
            (0.3, -0.41, 0.01),
            (0.6, -0.41, 0.01),
            (1.0, -0.43, 0.01),
        ];
        assert_eq!(course(&mono), Course::Monotonic);
        // A bump is as non-monotonic as a dip; undefined intervals resolve nothing.
        let bump = [(0.0, 0.30, 0.002), (0.3, 0.33, 0.002), (1.0, 0.31, 0.002)];
        assert_eq!(course(&bump), Course::NonMonotonic);
        let nan = [
            (0.0, 0.30, f64::NAN),
            (0.3, 0.33, f64::NAN),
            (1.0, 0.31, f64::NAN),
        ];
        assert_eq!(course(&nan), Course::Unresolved);
    }

    #[test]
    fn the_orifice_fields_claim_wants_phi_and_pz_non_monotonic_and_vz_monotonic() {
        let c = |phi: [f64; 3], pz: [f64; 3], vz: [f64; 3], ci: [f64; 3]| OrificeCentre {
            dd: 5.0,
            phi: (0..3)
                .map(|k| ([0.0, 0.3, 1.0][k], phi[k], ci[0]))
                .collect(),
            pz: (0..3).map(|k| ([0.0, 0.3, 1.0][k], pz[k], ci[1])).collect(),
            vz: (0..3).map(|k| ([0.0, 0.3, 1.0][k], vz[k], ci[2])).collect(),
        };
        let paper = c(
            [0.31, 0.29, 0.315],
            [-330.0, -310.0, -335.0],
            [-0.40, -0.405, -0.41],
            [0.005, 5.0, 0.01],
        );
        let v = |cs: &[OrificeCentre]| orifice_fields(cs).verdict;
        assert_eq!(v(std::slice::from_ref(&paper)), "reproduced");
        assert!(orifice_fields(std::slice::from_ref(&paper))
            .here
            .starts_with(
            "5.00 d at f = 0, 0.3, 1 Hz: φ 0.310±0.005, 0.290±0.005, 0.315±0.005 (non-monotonic)"
        ));
        // The velocity non-monotonic too: partly; everything within wide intervals.
        let vz_too = c(
            [0.31, 0.29, 0.315],
            [-330.0, -310.0, -335.0],
            [-0.40, -0.30, -0.41],
            [0.005, 5.0, 0.01],
        );
        assert_eq!(v(&[vz_too]), "partly");
        let wide = c(
            [0.31, 0.29, 0.315],
            [-330.0, -310.0, -335.0],
            [-0.40, -0.405, -0.41],
            [0.05, 50.0, 0.1],
        );
        assert_eq!(
            v(&[wide]),
            "not resolved (95 % intervals too wide for the effect)"
        );
        // One seed: values without intervals are listed as such and judge nothing, even
        // when the points alone would look like the paper's.
        let one_seed = c(
            [0.31, 0.29, 0.315],
            [-330.0, -310.0, -335.0],
            [-0.40, -0.405, -0.41],
            [f64::NAN, f64::NAN, f64::NAN],
        );
        let claim = orifice_fields(std::slice::from_ref(&one_seed));
        assert!(
            claim.verdict.starts_with("not evaluated"),
            "{}",
            claim.verdict
        );
        assert!(
            claim
                .here
                .contains("φ 0.310 (no interval), 0.290 (no interval)"),
            "{}",
            claim.here
        );
        assert!(!claim.here.contains("NaN"), "{}", claim.here);
        assert!(!claim.here.contains("monotonic"), "{}", claim.here);
        // An orifice with intervals is judged beside one without, which is named.
        let older = OrificeCentre {
            dd: 6.0,
            ..one_seed.clone()
        };
        let mixed = orifice_fields(&[paper.clone(), older]);
        assert_eq!(
            mixed.verdict,
            "reproduced at 5.00 d (not judged at 6.00 d: a value without an interval)"
        );
        assert!(
            mixed.here.contains("(non-monotonic)") && mixed.here.ends_with("(not judged)"),
            "{}",
            mixed.here
        );
        let monotonic = c(
            [0.29, 0.30, 0.31],
            [-300.0, -310.0, -320.0],
            [-0.40, -0.405, -0.41],
            [0.005, 5.0, 0.01],
        );
        assert_eq!(v(&[monotonic]), "not reproduced");
        assert_eq!(v(&[]), "not evaluated");
    }

    #[test]
    fn small_orifices_under_rotation_count_unclogged_runs() {
        let v = |f, t| rotation_keeps_small_orifices_flowing(f, t).verdict;
        assert_eq!(v(0, 0), "not evaluated");
        assert_eq!(v(3, 3), "reproduced");
        assert_eq!(v(1, 3), "partly");
        assert_eq!(v(0, 3), "not reproduced");
        assert_eq!(
            rotation_keeps_small_orifices_flowing(1, 3).here,
            "1 of 3 rotating runs below 2.5 d end unclogged"
        );
    }

    #[test]
    fn a_trend_claim_lists_the_ratios_and_needs_every_orifice() {
        let freqs = [0.0, 0.5, 1.0];
        let rise = vec![(0.0, 0.5, 0.05), (0.5, 0.8, 0.05), (1.0, 1.0, 0.0)];
        let flat = vec![(0.0, 1.0, 0.01), (0.5, 1.0, 0.01), (1.0, 1.0, 0.0)];
        let c = trend(
            "Q rises",
            "Q",
            1.0,
            &freqs,
            &[(2.0, rise.clone())],
            true,
            0.8,
        );
        assert_eq!(c.verdict, "reproduced");
        assert_eq!(
            c.here,
            "Q / Q(f = 1 Hz) at f = 0, 0.5, 1: 2.00 d: 0.50±0.05, 0.80±0.05, 1.00±0.00"
        );
        let both = [(2.0, rise), (3.0, flat)];
        assert_eq!(
            trend("", "Q", 1.0, &freqs, &both, true, 0.8).verdict,
            "partly"
        );
        let none = trend("", "Q", 1.0, &freqs, &[], true, 0.8);
        assert_eq!(none.verdict, "not evaluated (needs Q at 3 or more f)");
        assert_eq!(none.here, "–");
    }

    fn fit(params: [f64; 3], errors: [f64; 3]) -> Fit {
        let covariance = (0..3)
            .map(|i| {
                (0..3)
                    .map(|j| if i == j { errors[i] * errors[i] } else { 0.0 })
                    .collect()
            })
            .collect();
        Fit {
            params: params.to_vec(),
            covariance,
            chi2: 1.0,
            dof: 1,
            iterations: 1,
            weighted: true,
        }
    }

    #[test]
    fn janda_constants_need_two_fits_one_c_and_monotonic_alphas() {
        let a = fit([600.0, 0.8, 0.008], [10.0, 0.01, 0.001]);
        let b = fit([605.0, 0.9, 0.009], [10.0, 0.01, 0.001]);
        let c = fit([900.0, 0.7, 0.010], [10.0, 0.01, 0.001]);
        assert_eq!(janda_constants(&[(0.0, &a)]).verdict, "not evaluated");
        let same = janda_constants(&[(0.0, &a), (1.0, &b)]);
        assert_eq!(same.verdict, "reproduced");
        assert!(
            same.here
                .starts_with("f = 0: C = 600 ± 10; f = 1: C = 605 ± 10; 2 well-determined fits"),
            "{}",
            same.here
        );
        // C jumps (χ²/dof ≫ 3) and α₁ turns: partly.
        assert_eq!(
            janda_constants(&[(0.0, &a), (0.5, &b), (1.0, &c)]).verdict,
            "partly"
        );
    }

    #[test]
    fn d_min_at_rest_is_judged_within_its_error() {
        assert_eq!(static_d_min(None, 0.005).verdict, "not evaluated");
        // D_min = α₂ ln α₁.
        let d_p = 0.005;
        let alpha1 = 2.0f64;
        let alpha2 = 1.52 * d_p / libm::log(alpha1);
        let near = fit([600.0, alpha1, alpha2], [10.0, 0.01, 1e-5]);
        assert_eq!(static_d_min(Some(&near), d_p).verdict, "reproduced");
        let far = fit([600.0, alpha1, 3.0 * alpha2], [10.0, 0.01, 1e-5]);
        assert_eq!(static_d_min(Some(&far), d_p).verdict, "not reproduced");
    }

    #[test]
    fn funnel_to_mass_flow_needs_the_index_to_cross_one_half() {
        assert_eq!(funnel_to_mass_flow(&[(0.0, 0.2)]).verdict, "not evaluated");
        assert_eq!(
            funnel_to_mass_flow(&[(0.0, 0.2), (1.0, 0.7)]).verdict,
            "reproduced"
        );
        assert!(funnel_to_mass_flow(&[(0.0, 0.2), (1.0, 0.3)])
            .verdict
            .starts_with("partly"));
        assert_eq!(
            funnel_to_mass_flow(&[(0.0, 0.3), (1.0, 0.2)]).verdict,
            "not reproduced"
        );
        assert_eq!(
            funnel_to_mass_flow(&[(0.0, 0.2), (1.0, 0.7)]).here,
            "flow-pattern index 0.20 at 0 Hz, 0.70 at 1 Hz"
        );
    }
}
