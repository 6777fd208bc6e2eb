//! What a report keeps of a run as it goes (a [`Recorder`]): each chosen satellite's rows
//! streamed to its `timeseries_<name>.csv` (and its CCSDS `<name>.oem` and `<name>.aem`, with
//! the chief's `chief.oem`: [`super::ccsds`], each instant's chief frame computed once for
//! every satellite), its samples in a bounded plot store ([`crate::store`]), and, for a large
//! formation, the formation's row of each instant
//! ([`super::formation`]) streamed to `formation_timeseries.csv` and stored for its figures.
//!
//! **Files.** Every CSV file is an atomic stream ([`super::atomic::CsvStream`]): rows are
//! written as they are simulated into a temporary file in the output directory, which
//! [`Collector::finish`] renames over the target. A run stopped early (Ctrl-C) finishes with
//! every row simulated so far; a run that fails leaves the old files (or none).
//!
//! **Memory.** A few buffers per file and the bounded stores, bounded whatever the duration;
//! the budget check's samples in the pointing window reduced as they come to the largest
//! twentieth of each index, which is what their exact 95th percentiles need ([`RunWindow`]).
//! One store grows with the run: for a ground target, the pointing errors inside the passes
//! (summary.json's exact median of them needs half of them; passes are a small part of a run).

use super::atomic::CsvStream;
use super::ccsds::{self as kvn, Message, Messages};
use super::columns::{Column, Targets, csv_header, target_columns};
use super::formation::{self, FormationRow};
use super::timeseries::{write_row, write_values};
use crate::budget_report::RunWindow;
use crate::store::{SampleStore, Store};
use boresight_core::ccsds;
use boresight_core::chief::{ChiefPath, Lvlh};
use boresight_core::scenario::{PointingWindow, Scenario};
use boresight_core::sim::{Block, Recorded, Recorder, SatelliteBlock};
use boresight_core::target::Pass;
use std::path::Path;
use std::sync::Arc;

/// One satellite's outputs.
#[derive(Debug)]
struct Outputs {
    csv: Option<CsvStream>,
    /// Its OEM and AEM, with its CSV.
    ccsds: Option<Box<[Message; 2]>>,
    store: Option<SampleStore>,
    /// The target's columns of its CSV rows.
    target_columns: &'static [Column],
}

impl Outputs {
    fn none(target_columns: &'static [Column]) -> Outputs {
        Outputs {
            csv: None,
            ccsds: None,
            store: None,
            target_columns,
        }
    }
}

/// The chief's frame along the run, for the CCSDS files, and the chief's own OEM.
#[derive(Debug)]
struct Chief {
    path: ChiefPath,
    oem: Message,
    /// The frame at each instant of the block being recorded.
    frames: Vec<Lvlh>,
}

impl Chief {
    /// The frames of the instants at `times`, and the chief's lines.
    fn record(&mut self, times: impl Iterator<Item = f64>) {
        self.frames.clear();
        for t in times {
            let lvlh = self.path.lvlh(t);
            self.oem.state(t, &ccsds::chief_state(&lvlh));
            self.frames.push(lvlh);
        }
    }
}

/// Every satellite's pointing errors at the samples inside a pass over a ground target after
/// the manoeuvre, for summary.json's `pointing_in_pass_arcsec`.
#[derive(Debug)]
struct InPass {
    passes: Vec<Pass>,
    from_s: f64,
    /// By the satellite's index in the mission, then by pass.
    values: Vec<Vec<Vec<f64>>>,
}

impl InPass {
    fn record(&mut self, r: &Recorded<'_>) {
        let t = r.sample.t_s;
        if t < self.from_s {
            return;
        }
        if let Some(k) = self.passes.iter().position(|p| p.contains(t)) {
            self.values[r.satellite][k].push(r.sample.pointing_error_arcsec);
        }
    }
}

#[derive(Debug)]
/// A timeline's entries: the formation's pointing errors inside each (from its start, after
/// the slew and the settling, to its end), and each satellite's Δv at each entry's end.
struct InEntries {
    /// `[from, to)` of each entry \[s\].
    entries: Vec<(f64, f64)>,
    /// By entry: every satellite's pointing errors \[arcsec\].
    values: Vec<Vec<f64>>,
    /// By satellite, then entry: its Δv at the last sample at or before the entry's end.
    dv_at_end: Vec<Vec<Option<f64>>>,
}

impl InEntries {
    fn record(&mut self, r: &Recorded<'_>) {
        let t = r.sample.t_s;
        // The first entry not ended before t.
        let k = self.entries.partition_point(|&(_, to)| to < t);
        if let Some(&(from, to)) = self.entries.get(k) {
            if t >= from && t < to {
                self.values[k].push(r.sample.pointing_error_arcsec);
            }
            self.dv_at_end[r.satellite][k] = Some(r.sample.delta_v_m_s);
        }
    }

    /// Each entry's p50, p95 and maximum pointing error (`None` without a sample) and the
    /// formation's Δv from the end of the entry before it (t = 0 for the first) to its end.
    fn finish(self) -> Vec<EntryStats> {
        let n = self.entries.len();
        let mut dv = vec![0.0; n];
        for by_entry in &self.dv_at_end {
            let mut before = 0.0;
            for (k, at) in by_entry.iter().enumerate() {
                // An entry with no sample at or before its end spent nothing past the last.
                let now = at.unwrap_or(before);
                dv[k] += now - before;
                before = now;
            }
        }
        self.values
            .into_iter()
            .zip(dv)
            .map(|(mut v, delta_v_m_s)| EntryStats {
                pointing_arcsec: (!v.is_empty()).then(|| formation::p50_p95_max(&mut v)),
                delta_v_m_s,
            })
            .collect()
    }
}

/// What a run made of one timeline entry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EntryStats {
    /// The formation's nearest-rank p50, p95 and maximum pointing error inside it \[arcsec\].
    pub pointing_arcsec: Option<[f64; 3]>,
    /// The formation's Δv (summed over the satellites) from the end of the entry before it to
    /// its end: the retarget and the entry [m/s].
    pub delta_v_m_s: f64,
}

/// Every satellite's samples in the pointing window that the pointing budget is checked on
/// (a formation with sensors, not a large one), reduced as they come to what their 95th
/// percentiles need ([`RunWindow`]).
#[derive(Debug)]
struct InWindow {
    window: PointingWindow,
    /// By the satellite's index in the mission.
    values: Vec<RunWindow>,
}

impl InWindow {
    fn record(&mut self, r: &Recorded<'_>) {
        if self.window.contains(r.sample.t_s) {
            self.values[r.satellite].record(r.sample);
        }
    }
}

/// The formation's outputs.
#[derive(Debug)]
struct FormationOutputs {
    csv: CsvStream,
    store: Store,
    row: FormationRow,
}

/// A report's recorder (see the module docs).
#[derive(Debug)]
pub struct Collector {
    /// By the satellite's index in the mission; `None` for a satellite not kept.
    satellites: Vec<Option<Outputs>>,
    formation: Option<FormationOutputs>,
    in_pass: Option<InPass>,
    in_window: Option<InWindow>,
    in_entries: Option<InEntries>,
    chief: Option<Chief>,
}

/// What a [`Collector`] kept, once its files are committed.
#[derive(Debug, Default)]
pub struct Collected {
    /// The stored satellites (index in the mission) and their stores, in mission order.
    pub stores: Vec<(usize, SampleStore)>,
    /// The formation's rows ([`formation::COLUMNS`]), for a large formation.
    pub formation: Option<Store>,
    /// Every satellite's nearest-rank p50, p95 and maximum pointing error \[arcsec\] inside
    /// passes after the manoeuvre (`None` without such a sample); empty without passes.
    pub in_pass: Vec<Option<[f64; 3]>>,
    /// The same p50, p95 and maximum per pass: by satellite, then by pass.
    pub by_pass: Vec<Vec<Option<[f64; 3]>>>,
    /// Every satellite's pointing errors and budget samples in the pointing window, reduced
    /// (see [`crate::budget_report`]); empty without sensors or for a large formation.
    pub in_window: Vec<RunWindow>,
    /// Each timeline entry's figures, in time order; empty without a timeline.
    pub entries: Vec<EntryStats>,
    /// The CCSDS files committed (the chief's first, then each satellite's OEM and AEM, in
    /// mission order); empty without them.
    pub message_files: Vec<String>,
}

impl Collector {
    /// A collector writing into `out` the CSV file `csv[j].1` of satellite `csv[j].0` (and,
    /// with `messages`, its CCSDS files and the chief's), storing the satellites in `stored`,
    /// and with `formation` the formation's rows.
    pub fn new(
        out: &Path,
        scenario: &Scenario,
        csv: &[(usize, &str)],
        messages: Option<&Arc<Messages>>,
        stored: &[usize],
        formation: bool,
    ) -> Result<Collector, String> {
        let n = scenario.mission().satellites.len();
        let samples = scenario.samples_per_satellite();
        let create = |file: &str, header: &str| {
            let p = out.join(file);
            CsvStream::create(&p, header).map_err(|e| format!("cannot write {}: {e}", p.display()))
        };
        let mut satellites: Vec<Option<Outputs>> = (0..n).map(|_| None).collect();
        let kind = Targets::of(scenario);
        let none = || Outputs::none(target_columns(kind));
        let cannot = |file: &str, e: std::io::Error| {
            format!("cannot write {}: {e}", out.join(file).display())
        };
        for &(i, file) in csv {
            let thrusters = scenario.thrusters(i).len();
            let stream = create(file, &csv_header(thrusters, kind))?;
            let o = satellites[i].get_or_insert_with(none);
            o.csv = Some(stream);
            if let Some(m) = messages {
                let s = &scenario.mission().satellites[i];
                o.ccsds = Some(Box::new(
                    m.satellite(out, &s.name, &s.object_id())
                        .map_err(|e| cannot(&kvn::files(&s.name)[0], e))?,
                ));
            }
        }
        let chief = match messages {
            Some(m) if !csv.is_empty() => Some(Chief {
                path: scenario.target().chief().clone(),
                oem: m.chief(out).map_err(|e| cannot(kvn::CHIEF_FILE, e))?,
                frames: Vec::new(),
            }),
            _ => None,
        };
        for &i in stored {
            satellites[i].get_or_insert_with(none).store =
                Some(SampleStore::new(scenario.thrusters(i).len(), samples));
        }
        let passes = scenario.passes();
        let in_pass = (!passes.is_empty()).then(|| InPass {
            passes: passes.to_vec(),
            from_s: scenario.mission().maneuver_s,
            values: vec![vec![Vec::new(); passes.len()]; n],
        });
        let in_entries = scenario.campaign().map(|c| {
            let entries: Vec<(f64, f64)> = c
                .timeline
                .entries()
                .iter()
                .map(|e| (e.from_s, e.to_s))
                .collect();
            InEntries {
                values: vec![Vec::new(); entries.len()],
                dv_at_end: vec![vec![None; entries.len()]; n],
                entries,
            }
        });
        let formation = if formation {
            Some(FormationOutputs {
                csv: create(formation::FILE, &formation::COLUMNS.join(","))?,
                store: Store::new(formation::COLUMNS.len(), samples),
                row: FormationRow::default(),
            })
        } else {
            None
        };
        let spec = scenario.mission();
        let in_window = (spec.sensors.is_some() && formation.is_none()).then(|| InWindow {
            window: scenario.pointing_window(),
            values: vec![RunWindow::new(samples); n],
        });
        Ok(Collector {
            satellites,
            formation,
            in_pass,
            in_window,
            in_entries,
            chief,
        })
    }

    /// Commits the CSV and CCSDS files of the satellites `keep` accepts (with the chief's
    /// OEM if any) and of the formation (dropping the others, whose targets stay as they
    /// were), and returns the stores. On an error some
    /// files may be committed and others not; each is whole or absent.
    pub fn finish(self, keep: impl Fn(usize) -> bool) -> Result<Collected, String> {
        use rayon::prelude::*;
        let mut stores = Vec::new();
        let mut commits: Vec<Commit> = Vec::new();
        let mut messages: Vec<Message> = Vec::new();
        for (i, o) in self.satellites.into_iter().enumerate() {
            let Some(o) = o else { continue };
            if keep(i) {
                commits.extend(o.csv.map(Commit::Csv));
                messages.extend(o.ccsds.into_iter().flat_map(|m| *m));
            }
            if let Some(store) = o.store {
                stores.push((i, store));
            }
        }
        // The chief's ephemeris goes (first) with the satellites' messages.
        if !messages.is_empty()
            && let Some(c) = self.chief
        {
            messages.insert(0, c.oem);
        }
        let message_files = messages.iter().map(|m| m.file_name().to_string()).collect();
        commits.extend(messages.into_iter().map(Commit::Message));
        let formation = self.formation.map(|f| {
            commits.push(Commit::Csv(f.csv));
            f.store
        });
        // Each file synced before its rename: in parallel, so the syncs overlap.
        commits.into_par_iter().try_for_each(Commit::commit)?;
        let stats = |mut v: Vec<f64>| (!v.is_empty()).then(|| formation::p50_p95_max(&mut v));
        let values = self.in_pass.map_or_else(Vec::new, |p| p.values);
        let in_pass = values.iter().map(|v| stats(v.concat())).collect();
        let by_pass = values
            .into_iter()
            .map(|v| v.into_iter().map(stats).collect())
            .collect();
        Ok(Collected {
            stores,
            formation,
            in_pass,
            by_pass,
            in_window: self.in_window.map_or_else(Vec::new, |w| w.values),
            entries: self.in_entries.map_or_else(Vec::new, InEntries::finish),
            message_files,
        })
    }
}

/// A file streamed during the run, committed at its end.
#[derive(Debug)]
enum Commit {
    Csv(CsvStream),
    Message(Message),
}

impl Commit {
    fn commit(self) -> Result<(), String> {
        match self {
            Commit::Csv(c) => c.commit(),
            Commit::Message(m) => m.commit(),
        }
    }
}

impl Outputs {
    /// Writes one sample's row (and its CCSDS lines, in the chief's frame `lvlh` at its
    /// instant) and stores it.
    fn record(&mut self, r: &Recorded<'_>, lvlh: Option<&Lvlh>) {
        if let Some(csv) = &mut self.csv {
            write_row(csv.line(), r.sample, self.target_columns, r.thrusts_n);
            csv.end_line();
        }
        if let (Some(m), Some(lvlh)) = (&mut self.ccsds, lvlh) {
            let s = r.sample;
            let [oem, aem] = &mut **m;
            oem.state(s.t_s, &ccsds::gcrf_state(lvlh, &s.r_h_m, &s.v_h_m_s));
            aem.attitude(s.t_s, &ccsds::q_bn(lvlh, &s.q_bh));
        }
        if let Some(store) = &mut self.store {
            store.push(r.sample, r.thrusts_n);
        }
    }
}

impl FormationOutputs {
    /// Writes and stores the formation's row of one instant.
    fn record(&mut self, samples: &[Recorded<'_>]) {
        let row = self.row.of(samples);
        write_values(self.csv.line(), row.iter().copied());
        self.csv.end_line();
        self.store.push(&row);
    }
}

impl Recorder for Collector {
    fn instant(&mut self, samples: &[Recorded<'_>]) {
        if let Some(c) = &mut self.chief {
            c.record(samples.first().map(|r| r.sample.t_s).into_iter());
        }
        let lvlh = self.chief.as_ref().and_then(|c| c.frames.first());
        for r in samples {
            if let Some(Some(o)) = self.satellites.get_mut(r.satellite) {
                o.record(r, lvlh);
            }
            if let Some(p) = &mut self.in_pass {
                p.record(r);
            }
            if let Some(w) = &mut self.in_window {
                w.record(r);
            }
            if let Some(e) = &mut self.in_entries {
                e.record(r);
            }
        }
        if let Some(f) = &mut self.formation {
            f.record(samples);
        }
    }

    /// The block's rows, each satellite's files on its own thread (formatting the numbers is
    /// most of a report's cost during the run), then the formation's rows.
    fn block(&mut self, block: &Block<'_>) {
        use rayon::prelude::*;
        let mut work: Vec<(&mut Outputs, &SatelliteBlock<'_>)> = Vec::new();
        let mut outputs = self.satellites.iter_mut().enumerate();
        for b in &block.satellites {
            // Both in ascending mission order.
            for (i, o) in outputs.by_ref() {
                if i == b.satellite {
                    if let Some(o) = o {
                        work.push((o, b));
                    }
                    break;
                }
            }
        }
        if let (Some(c), Some(first)) = (&mut self.chief, block.satellites.first()) {
            c.record(first.samples.iter().map(|s| s.t_s));
        }
        let frames = self.chief.as_ref().map(|c| c.frames.as_slice());
        work.into_par_iter().for_each(|(o, b)| {
            for k in 0..b.samples.len() {
                o.record(&b.recorded(k), frames.and_then(|f| f.get(k)));
            }
        });
        for b in &block.satellites {
            for k in 0..b.samples.len() {
                if let Some(p) = &mut self.in_pass {
                    p.record(&b.recorded(k));
                }
                if let Some(w) = &mut self.in_window {
                    w.record(&b.recorded(k));
                }
                if let Some(e) = &mut self.in_entries {
                    e.record(&b.recorded(k));
                }
            }
        }
        if let Some(f) = &mut self.formation {
            let mut at = Vec::with_capacity(block.satellites.len());
            for k in 0..block.instants() {
                block.at(k, &mut at);
                f.record(&at);
            }
        }
    }
}
