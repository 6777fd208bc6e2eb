//! Monte Carlo beyond one machine: `boresight --batch MISSION --monte-carlo N --shard I/K` runs
//! only shard I's runs and writes a shard directory; `boresight merge SHARD_DIR... --out DIR`
//! combines K such directories into the ensemble files of one unsharded run.
//!
//! **Shards.** Shard `I` of `K` (I from 1) runs the contiguous block of runs
//! `⌊(I−1)·N/K⌋ .. ⌊I·N/K⌋` (0-based), each with seed `sim.seed + run` as in one run. Its
//! directory holds [`FILE`]: the mission, N, I/K and every run reduced (the same figures an
//! unsharded run keeps, at full precision); the shard holding run 0 also writes run 0's own
//! report there (time series, plots, report.md, a summary.json without the Monte Carlo section)
//! and keeps run 0's summary in [`FILE`].
//!
//! **Merging** ([`crate::report::merge`]) checks ([`read_all`]) that the shards are of one mission (the same mission, every field), seed
//! and N, that their I/K cover 1..K once each, and that every shard ran to its end; then it
//! writes `monte_carlo.csv`, `summary.json` (run 0's, with the `monte_carlo` section) and the
//! band plots, byte for byte those of the unsharded run apart from `wall_clock`, whatever the
//! order the shards are given in.
//!
//! **Limits.** A shard's file grows with its runs and the duration (the window's pointing errors
//! of every run); report.md and run 0's other files stay in the first shard's directory.

use crate::failure::Failure;
use crate::monte_carlo::Run;
use boresight_core::scenario::Mission;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A shard's file.
pub const FILE: &str = "shard.json";

/// The format tag of [`FILE`].
const FORMAT: &str = "boresight-shard-1";

/// Shard `index` (from 1) of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, from 1.
    pub index: u32,
    /// How many.
    pub count: u32,
}

impl Shard {
    /// Parses `I/K` (1 ≤ I ≤ K).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("expected I/K with 1 ≤ I ≤ K (for example 2/8), got \"{text}\"");
        let (i, k) = text.split_once('/').ok_or_else(bad)?;
        let index: u32 = i.trim().parse().map_err(|_| bad())?;
        let count: u32 = k.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The runs (0-based) of this shard of `runs`.
    pub fn runs(self, runs: usize) -> std::ops::Range<usize> {
        let at = |i: u32| (i as u128 * runs as u128 / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Run 0's part of a shard file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Nominal {
    /// Run 0's summary.json object, without `monte_carlo` and `wall_clock`.
    pub summary: serde_json::Value,
    /// The satellites the band plots show (indices in the mission).
    pub plotted: Vec<usize>,
    /// The end of the band plots' time axis \[s\].
    pub t_end_s: f64,
}

/// A shard's file ([`FILE`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShardFile {
    /// The format tag, `boresight-shard-1`.
    pub format: String,
    /// The mission as run (after `--duration` and `--seed`).
    pub mission: Mission,
    /// The mission file as given.
    pub mission_file: String,
    /// N of `--monte-carlo N`.
    pub runs_requested: usize,
    /// I/K.
    pub shard: Shard,
    /// Whether every run of the shard reached its end.
    pub complete: bool,
    /// The completed runs, reduced, in run order.
    pub runs: Vec<Run>,
    /// Run 0's figures, in the shard that ran it.
    pub nominal: Option<Nominal>,
}

impl ShardFile {
    /// A shard file of the given parts.
    pub fn new(
        mission: &Mission,
        mission_file: &str,
        runs_requested: usize,
        shard: Shard,
        runs: Vec<Run>,
        nominal: Option<Nominal>,
    ) -> ShardFile {
        let complete = runs.len() == shard.runs(runs_requested).len();
        ShardFile {
            format: FORMAT.to_string(),
            mission: mission.clone(),
            mission_file: mission_file.to_string(),
            runs_requested,
            shard,
            complete,
            runs,
            nominal,
        }
    }

    /// The file's text.
    pub fn to_json(&self) -> Result<String, String> {
        serde_json::to_string(self)
            .map(|t| t + "\n")
            .map_err(|e| format!("cannot encode {FILE}: {e}"))
    }

    /// Reads `dir/shard.json`.
    pub fn read(dir: &Path) -> Result<ShardFile, Failure> {
        let path = dir.join(FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            Failure::input(format!(
                "error: {}: cannot read {}: {e} (is it a shard directory, written with --shard?)",
                dir.display(),
                path.display()
            ))
        })?;
        let file: ShardFile = serde_json::from_str(&text).map_err(|e| {
            Failure::input(format!(
                "error: {}:{}:{}: not a shard file: {e}",
                path.display(),
                e.line(),
                e.column()
            ))
        })?;
        if file.format != FORMAT {
            return Err(Failure::input(format!(
                "error: {}: format \"{}\", expected \"{FORMAT}\" (written by another version of boresight)",
                path.display(),
                file.format
            )));
        }
        Ok(file)
    }
}

/// The shards of `dirs`, checked (see the module docs) and ordered by I, with their directories.
pub fn read_all(dirs: &[PathBuf]) -> Result<Vec<(PathBuf, ShardFile)>, Failure> {
    let mut shards = Vec::with_capacity(dirs.len());
    for d in dirs {
        shards.push((d.clone(), ShardFile::read(d)?));
    }
    shards.sort_by_key(|(_, s)| s.shard.index);
    let Some((first_dir, first)) = shards.first() else {
        return Err(Failure::input(
            "error: merge: no shard directory given".into(),
        ));
    };
    let refuse = |dir: &Path, what: String| {
        Failure::input(format!(
            "error: merge: {} and {} are not shards of one ensemble: {what}",
            first_dir.display(),
            dir.display()
        ))
    };
    for (dir, s) in &shards[1..] {
        if s.mission.sim.seed != first.mission.sim.seed {
            return Err(refuse(
                dir,
                format!(
                    "seed {} against {}",
                    first.mission.sim.seed, s.mission.sim.seed
                ),
            ));
        }
        if s.runs_requested != first.runs_requested {
            return Err(refuse(
                dir,
                format!(
                    "--monte-carlo {} against {}",
                    first.runs_requested, s.runs_requested
                ),
            ));
        }
        if s.shard.count != first.shard.count {
            return Err(refuse(
                dir,
                format!("shard {} against {}", first.shard, s.shard),
            ));
        }
        if s.mission != first.mission {
            return Err(refuse(
                dir,
                format!(
                    "different missions (\"{}\" from {} against \"{}\" from {})",
                    first.mission.name, first.mission_file, s.mission.name, s.mission_file
                ),
            ));
        }
    }
    let count = first.shard.count;
    for i in 1..=count {
        let with: Vec<&PathBuf> = shards
            .iter()
            .filter(|(_, s)| s.shard.index == i)
            .map(|(d, _)| d)
            .collect();
        match with.as_slice() {
            [] => {
                return Err(Failure::input(format!(
                    "error: merge: shard {i}/{count} is missing (give all {count} shard directories)"
                )));
            }
            [_] => {}
            [a, b, ..] => {
                return Err(Failure::input(format!(
                    "error: merge: shard {i}/{count} is given twice ({} and {})",
                    a.display(),
                    b.display()
                )));
            }
        }
    }
    if let Some((dir, s)) = shards.iter().find(|(_, s)| !s.complete) {
        return Err(Failure::input(format!(
            "error: merge: shard {} in {} was interrupted ({} of its {} runs complete); run it again",
            s.shard,
            dir.display(),
            s.runs.len(),
            s.shard.runs(s.runs_requested).len()
        )));
    }
    Ok(shards)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_split_the_runs_once() {
        // The truth: every run in exactly one shard, in order, for counts that do and do not
        // divide evenly.
        for (n, k) in [(10, 3), (7, 7), (3, 5), (100, 8)] {
            let mut all = Vec::new();
            for i in 1..=k {
                all.extend(Shard { index: i, count: k }.runs(n));
            }
            assert_eq!(all, (0..n).collect::<Vec<_>>(), "{n} runs in {k}");
        }
        assert_eq!(Shard { index: 2, count: 3 }.runs(10), 3..6);
        assert_eq!(Shard::parse("2/8"), Ok(Shard { index: 2, count: 8 }));
        for bad in ["0/3", "4/3", "2", "a/b", "1/0", "-1/3"] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }
}
