//! The analysis of the trade study: the reference point, each point's Q deviation and
//! worst error, the pooled deviations per Y, and the Pareto front of cost against
//! accuracy. Pure functions of the measured points.

use super::{Trade, TradePoint};
use crate::fit::ratio_ci;

impl Trade {
    /// The reference: the stiffest Y at its smallest dt that has a Q.
    pub fn reference(&self) -> Option<&TradePoint> {
        let y = self
            .points
            .iter()
            .filter(|p| p.q().is_some())
            .map(|p| p.youngs)
            .fold(f64::NAN, crate::maths::max);
        self.points
            .iter()
            .filter(|p| p.youngs == y && p.q().is_some())
            .min_by(|a, b| a.dt.total_cmp(&b.dt))
    }

    /// (Q − Q_ref)/Q_ref and its 95 % half-width.
    pub fn q_deviation(&self, p: &TradePoint) -> Option<(f64, f64)> {
        let (q, c) = p.q()?;
        let (q0, c0) = self.reference()?.q()?;
        let (r, e) = ratio_ci(q, c, q0, c0);
        Some((r - 1.0, e))
    }

    /// Q's deviation when it is significant (|deviation| above its 95 % half-width), else 0.
    fn significant_q_deviation(&self, p: &TradePoint) -> Option<f64> {
        let (d, e) = self.q_deviation(p)?;
        Some(if d.abs() > e { d.abs() } else { 0.0 })
    }

    /// The worst of a point's errors: restitution error, energy drift, the mean contact
    /// overlap in the silo over d (the departure from the paper's nearly rigid spheres;
    /// the mean, as the largest overlap of one snapshot is one transient impact), and Q's
    /// deviation where significant — the point's own, or that of its Y pooled over the
    /// time steps (one run resolves ≈ ±13 %, the pool ≈ ±6 %).
    pub fn worst_error(&self, p: &TradePoint) -> Option<f64> {
        let pooled = self
            .pooled_q_deviation()
            .into_iter()
            .find(|x| x.0 == p.youngs)
            .map_or(0.0, |(_, d, e)| if d.abs() > e { d.abs() } else { 0.0 });
        Some(
            [
                p.energy_drift?,
                p.silo_mean_overlap?,
                self.significant_q_deviation(p)?,
                pooled,
            ]
            .into_iter()
            .fold(p.restitution_error()?, crate::maths::max),
        )
    }

    /// Per Y: (Y, deviation of the pooled Q from the stiffest Y's, its 95 % half-width).
    pub fn pooled_q_deviation(&self) -> Vec<(f64, f64, f64)> {
        let pooled = self.pooled_q();
        // The stiffest Y, wherever `--youngs` listed it.
        let Some(&(_, q0, c0, _)) = pooled.iter().max_by(|a, b| a.0.total_cmp(&b.0)) else {
            return Vec::new();
        };
        pooled
            .iter()
            .map(|&(y, q, c, _)| {
                let (r, e) = ratio_ci(q, c, q0, c0);
                (y, r - 1.0, e)
            })
            .collect()
    }

    /// Q pooled over every dt of one Y (dt barely matters once the restitution error is
    /// small, so pooling resolves the Y dependence better): (Y, mean, 95 % half-width,
    /// discharges: every seed of every dt).
    pub fn pooled_q(&self) -> Vec<(f64, f64, f64, usize)> {
        let mut ys: Vec<f64> = self.points.iter().map(|p| p.youngs).collect();
        ys.dedup();
        ys.into_iter()
            .filter_map(|y| {
                let of_y = || self.points.iter().filter(|p| p.youngs == y);
                let qs: Vec<(f64, f64)> = of_y().filter_map(TradePoint::q).collect();
                if qs.is_empty() {
                    return None;
                }
                let runs = of_y()
                    .filter(|p| p.q().is_some())
                    .map(|p| p.discharges.len())
                    .sum();
                let mean = qs.iter().map(|q| q.0).sum::<f64>() / qs.len() as f64;
                // Independent runs: the half-widths add in quadrature.
                let halves: Vec<f64> = qs.iter().map(|q| q.1).collect();
                let ci = crate::stats::combined_ci95(&halves);
                Some((y, mean, ci, runs))
            })
            .collect()
    }

    /// The points that no other point beats on both wall time and worst error (the Pareto
    /// front of cost against accuracy), cheapest first.
    pub fn pareto(&self) -> Vec<&TradePoint> {
        let scored: Vec<(&TradePoint, (f64, f64))> = self
            .points
            .iter()
            .filter_map(|p| Some((p, (p.wall_s()?, self.worst_error(p)?))))
            .collect();
        let costs: Vec<(f64, f64)> = scored.iter().map(|s| s.1).collect();
        pareto_front(&costs)
            .into_iter()
            .map(|k| scored[k].0)
            .collect()
    }
}

/// The indices of the (cost, error) pairs that no other pair beats on both (at least as
/// good on both and better on one), by increasing cost.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&k| {
            let a = points[k];
            !points
                .iter()
                .any(|b| b.0 <= a.0 && b.1 <= a.1 && (b.0 < a.0 || b.1 < a.1))
        })
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::Summary;

    /// A point of Young's modulus `y` whose one discharge has Q = `q` ± `c` kg/s.
    fn point(y: f64, q: f64, c: f64) -> TradePoint {
        let mut s: Summary = serde_json::from_str(include_str!(
            "../../../results/trade-long/runs/Y=3e9_k=25/summary.json"
        ))
        .expect("a committed trade summary");
        s.flow_rate_kg_per_s = Some(q);
        s.flow_rate_ci95_kg_per_s = Some(c);
        TradePoint {
            youngs: y,
            divisor: 25.0,
            dt: 1e-5,
            discharges: vec![s],
            ..TradePoint::default()
        }
    }

    #[test]
    fn pooled_deviations_are_from_the_stiffest_y_in_any_order() {
        // Softer Y listed first (`--youngs 3e7,3e9`): the reference is still 3e9.
        let t = Trade {
            points: vec![point(3e7, 0.0835, 0.0014), point(3e9, 0.0866, 0.0017)],
            models: Vec::new(),
        };
        let d = t.pooled_q_deviation();
        assert_eq!(d.len(), 2);
        assert_eq!((d[0].0, d[1].0), (3e7, 3e9));
        assert_eq!(d[1].1, 0.0);
        assert!((d[0].1 - (0.0835 / 0.0866 - 1.0)).abs() < 1e-12, "{d:?}");
        assert_eq!(t.reference().map(|p| p.youngs), Some(3e9));
    }
}
