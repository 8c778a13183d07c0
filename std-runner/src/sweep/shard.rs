//! `silodem sweep SWEEP.toml --shard K/N`: one of N deterministic shares of a grid, for
//! the tasks of a job array (Slurm: `--shard $((SLURM_ARRAY_TASK_ID + 1))/$SLURM_ARRAY_TASK_COUNT`
//! with `--array=0-(N-1)`). Share K holds the runs whose index i in the grid's order
//! (`sweep::jobs`, the order of `results.csv`) has i mod N = K − 1: the shares are
//! disjoint, cover the grid, depend only on the sweep file, and the shards of one grid
//! differ by at most one run. All shards may write into one output folder: each runs
//! only its share and rewrites `results.csv` from every run finished in the folder, so
//! once all have finished it is the unsharded table.

use super::Job;

/// Share `index + 1` of `count` (stored from 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K − 1.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// Parse `K/N` (whole numbers, 1 ≤ K ≤ N); the error names the value and the range.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = |why: String| format!("--shard {text}: {why}");
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 3/8 (share K of N)".into()))?;
        let whole = |s: &str, what: &str| {
            s.trim().parse::<usize>().map_err(|_| {
                bad(format!(
                    "{what} = {s:?} is not a whole number (K/N: 1 ≤ K ≤ N)"
                ))
            })
        };
        let (k, n) = (whole(k, "K")?, whole(n, "N")?);
        if n == 0 {
            return Err(bad("N = 0: the number of shares must be at least 1".into()));
        }
        if k == 0 || k > n {
            return Err(bad(format!("K = {k} is outside 1..={n} (K/N: 1 ≤ K ≤ N)")));
        }
        Ok(Shard {
            index: k - 1,
            count: n,
        })
    }

    /// Whether the run at `index` in the grid's order is in this share.
    pub fn holds(&self, index: usize) -> bool {
        index % self.count == self.index
    }

    /// This share of `jobs` (in the grid's order).
    pub fn select(&self, jobs: &[Job]) -> Vec<Job> {
        jobs.iter()
            .enumerate()
            .filter(|(i, _)| self.holds(*i))
            .map(|(_, j)| j.clone())
            .collect()
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index + 1, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_are_disjoint_cover_the_grid_and_are_balanced() {
        for n in 1..=7 {
            let shards: Vec<Shard> = (1..=n)
                .map(|k| Shard::parse(&format!("{k}/{n}")).unwrap())
                .collect();
            for i in 0..50 {
                assert_eq!(
                    shards.iter().filter(|s| s.holds(i)).count(),
                    1,
                    "{i} of {n}"
                );
            }
            let sizes: Vec<usize> = shards
                .iter()
                .map(|s| (0..50).filter(|&i| s.holds(i)).count())
                .collect();
            assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1);
        }
        assert_eq!(Shard::parse("2/3").unwrap().to_string(), "2/3");
    }

    #[test]
    fn bad_shares_name_the_value_and_the_range() {
        for (text, says) in [
            ("0/4", "--shard 0/4: K = 0 is outside 1..=4"),
            ("5/4", "--shard 5/4: K = 5 is outside 1..=4"),
            (
                "1/0",
                "--shard 1/0: N = 0: the number of shares must be at least 1",
            ),
            ("3", "--shard 3: expected K/N, e.g. 3/8"),
            (
                "a/4",
                "--shard a/4: K = \"a\" is not a whole number (K/N: 1 ≤ K ≤ N)",
            ),
            ("1/-2", "--shard 1/-2: N = \"-2\" is not a whole number"),
        ] {
            let e = Shard::parse(text).unwrap_err();
            assert!(e.starts_with(says), "{text}: {e}");
        }
    }
}
