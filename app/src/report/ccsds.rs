//! The run's CCSDS messages (DESIGN.md §10): `chief.oem`, and `<satellite>.oem` and
//! `<satellite>.aem` for every satellite with its own time series, in KVN.
//!
//! **Versions** (`report.ccsds`): `V2` writes OEM 2.0 (CCSDS 502.0-B-2) and AEM 2.0 (CCSDS
//! 504.0-B-2), which Orekit and STK read; `V1` writes OEM 1.0 and AEM 1.0 (502.0-B-1,
//! 504.0-B-1), which GMAT reads, with `ATTITUDE_DIR = A2B` and `QUATERNION_TYPE = LAST`; `None`
//! writes neither. The version is the first line of every file.
//!
//! **Frames and units.** `REF_FRAME = GCRF` (the run's inertial frame, GCRS axes),
//! `CENTER_NAME = EARTH`, `TIME_SYSTEM = UTC`. OEM data lines are the epoch, the position
//! \[km\] to 1 µm and the velocity [km/s] to 1 nm/s; AEM data lines the epoch and the
//! quaternion `Q1 Q2 Q3 QC` (scalar last, `QC ≥ 0`) to 1e-12, with `A(q)` mapping GCRF
//! components to `SC_BODY_1` components: `A(q_bn) = A(q_bh) dcm_hn`, composed from the time
//! series' LVLH state ([`boresight_core::ccsds`]). Epochs are UTC calendar instants to the
//! microsecond, or to the nanosecond when the epoch or the output interval needs it.
//!
//! **Interpolation.** OEMs say `INTERPOLATION = LAGRANGE` with the lowest degree at which
//! the output interval reproduces the chief's orbit to 0.1 mm
//! ([`boresight_core::ccsds::lagrange_degree`]), capped by the samples written. AEMs say no
//! interpolation: between control instants the attitude follows held torques, not a
//! polynomial a reader could assume.
//!
//! **Writing.** The data lines stream into an unnamed temporary file as the run goes; at the
//! end the header (whose `START_TIME`, `STOP_TIME` and degree need the last sample) is written
//! with the data into the target atomically ([`super::atomic`]). A run stopped early writes
//! what it simulated.
//!
//! **Limits.** `CREATION_DATE` is when the run started: the one line that differs between two
//! runs of a mission and seed. Characters KVN cannot carry (not printable ASCII) become `_` in
//! the mission's name in its comment and in a satellite's `OBJECT_NAME` (and its default
//! `OBJECT_ID`), with a warning from the mission's check; a `ccsds_id` KVN forbids is an
//! error there.

use super::atomic::AtomicFile;
use super::timeseries::file_stem;
use boresight_core::attitude::Quat;
use boresight_core::ccsds::{GcrfState, kvn_text, lagrange_degree};
use boresight_core::earth::{Epoch, UtcCalendar};
use boresight_core::scenario::{Ccsds, Mission, Scenario};
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The chief's ephemeris file.
pub const CHIEF_FILE: &str = "chief.oem";

/// The chief's `OBJECT_NAME` and `OBJECT_ID`.
const CHIEF_NAME: &str = "CHIEF";

/// The OEM and AEM files of the satellite `name` (named as its time series is,
/// [`file_stem`]).
pub fn files(name: &str) -> [String; 2] {
    let stem = file_stem(name);
    [format!("{stem}.oem"), format!("{stem}.aem")]
}

/// An error for a satellite of `scenario` whose `<stem>.oem` would be the chief's
/// [`CHIEF_FILE`], when the mission writes CCSDS files.
pub fn check_names(scenario: &Scenario) -> Result<(), String> {
    let spec = scenario.mission();
    if spec.report.ccsds == Ccsds::None {
        return Ok(());
    }
    match spec
        .satellites
        .iter()
        .find(|s| files(&s.name)[0] == CHIEF_FILE)
    {
        Some(s) => Err(format!(
            "satellite \"{}\" would be written to {CHIEF_FILE}, the chief's ephemeris; rename it, or write no CCSDS files with report: (ccsds: None)",
            s.name
        )),
        None => Ok(()),
    }
}

/// What every message of one run shares.
#[derive(Debug)]
pub struct Messages {
    version: &'static str,
    v1: bool,
    epoch: Epoch,
    created: String,
    /// The header's comment lines (without `COMMENT `).
    comments: Vec<String>,
    /// Digits after the second in the epochs.
    decimals: usize,
    interval_s: f64,
    radius_m: f64,
    n_rad_s: f64,
}

impl Messages {
    /// The messages of `scenario`'s run started at `created_unix_s`, or `None` when the mission
    /// writes none.
    pub fn of(scenario: &Scenario, created_unix_s: f64) -> Option<Arc<Messages>> {
        let spec = scenario.mission();
        let (version, v1) = match spec.report.ccsds {
            Ccsds::None => return None,
            Ccsds::V1 => ("1.0", true),
            Ccsds::V2 => ("2.0", false),
        };
        let epoch = scenario.target().earth().epoch().clone();
        let interval_s = spec.sim.output_interval_s;
        let whole_us = |s: f64| ((s * 1e6).round() - s * 1e6).abs() <= 1e-6 * (s * 1e6).abs();
        let exact = epoch.utc_at(0.0).nanosecond.is_multiple_of(1000)
            && whole_us(interval_s)
            && whole_us(spec.sim.dt_s);
        let mut created = String::new();
        write_epoch(&mut created, &UtcCalendar::from_unix_s(created_unix_s), 3);
        Some(Arc::new(Messages {
            version,
            v1,
            epoch,
            created,
            comments: comments(spec),
            decimals: if exact { 6 } else { 9 },
            interval_s,
            radius_m: scenario.orbit().radius_m(),
            n_rad_s: scenario.orbit().mean_motion_rad_s(),
        }))
    }

    /// The chief's OEM, in `dir`.
    pub fn chief(self: &Arc<Self>, dir: &Path) -> std::io::Result<Message> {
        let comment = "The chief: the formation's reference point, a free point under the same gravity as the satellites, whose LVLH frame the time series are in";
        Message::create(
            self,
            Kind::Oem,
            dir.join(CHIEF_FILE),
            CHIEF_NAME,
            CHIEF_NAME,
            comment,
        )
    }

    /// A satellite's OEM and AEM, in `dir` ([`files`]).
    pub fn satellite(
        self: &Arc<Self>,
        dir: &Path,
        name: &str,
        id: &str,
    ) -> std::io::Result<[Message; 2]> {
        let [oem, aem] = files(name);
        let object = kvn_text(name);
        let comment = format!("Satellite {object}: its true state and attitude in the run");
        Ok([
            Message::create(self, Kind::Oem, dir.join(oem), &object, id, &comment)?,
            Message::create(self, Kind::Aem, dir.join(aem), &object, id, &comment)?,
        ])
    }
}

/// The header's comments: the mission, the frames, the perturbations flown.
fn comments(spec: &Mission) -> Vec<String> {
    let ascii = kvn_text(&spec.name);
    let p = &spec.perturbations;
    let mut on: Vec<&str> = Vec::new();
    if p.j2 {
        on.push("J2");
    }
    if p.drag.is_some() {
        on.push("drag (exponential atmosphere)");
    }
    if p.gravity_gradient {
        on.push("gravity-gradient torque");
    }
    if p.aero_torque {
        on.push("aerodynamic torque");
    }
    if p.magnetic.is_some() {
        on.push("magnetic torque (IGRF tilted dipole)");
    }
    let flown = if on.is_empty() {
        "none (point-mass Earth, circular chief)".to_string()
    } else {
        on.join(", ")
    };
    vec![
        format!(
            "Boresight {} simulation of the mission \"{ascii}\"",
            env!("CARGO_PKG_VERSION")
        ),
        "GCRF is the run's inertial frame N (GCRS axes; Earth orientation IAU 2006/2000A)".into(),
        "LVLH of the chief: y = r/|r| (radial out), z = h/|h| (orbit normal), x = y cross z".into(),
        "From LVLH: r = r_chief + dcm_nh r_lvlh, v = v_chief + dcm_nh (v_lvlh + w_hn x r_lvlh)"
            .into(),
        format!("Perturbations flown: {flown}"),
    ]
}

/// The two kinds of message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Oem,
    Aem,
}

/// One message being written (see the module docs).
#[derive(Debug)]
pub struct Message {
    messages: Arc<Messages>,
    kind: Kind,
    path: PathBuf,
    object_name: String,
    object_id: String,
    comment: String,
    data: BufWriter<File>,
    line: String,
    error: Option<std::io::Error>,
    first_s: Option<f64>,
    last_s: f64,
    lines: usize,
}

impl Message {
    fn create(
        messages: &Arc<Messages>,
        kind: Kind,
        path: PathBuf,
        object_name: &str,
        object_id: &str,
        comment: &str,
    ) -> std::io::Result<Message> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Ok(Message {
            messages: Arc::clone(messages),
            kind,
            object_name: object_name.to_string(),
            object_id: object_id.to_string(),
            comment: comment.to_string(),
            data: BufWriter::with_capacity(1 << 16, tempfile::tempfile_in(dir)?),
            path,
            line: String::new(),
            error: None,
            first_s: None,
            last_s: 0.0,
            lines: 0,
        })
    }

    /// The file's name in its directory.
    pub fn file_name(&self) -> &str {
        self.path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
    }

    /// Starts a data line at `t_s`.
    fn begin(&mut self, t_s: f64) {
        self.first_s.get_or_insert(t_s);
        self.last_s = t_s;
        self.lines += 1;
        let m = &self.messages;
        write_epoch(&mut self.line, &m.epoch.utc_at(t_s), m.decimals);
    }

    fn end(&mut self) {
        self.line.push('\n');
        if self.error.is_none()
            && let Err(e) = self.data.write_all(self.line.as_bytes())
        {
            self.error = Some(e);
        }
        self.line.clear();
    }

    /// An OEM's data line: the state at `t_s`.
    pub fn state(&mut self, t_s: f64, s: &GcrfState) {
        debug_assert_eq!(self.kind, Kind::Oem);
        self.begin(t_s);
        for v in s.r_m.iter() {
            self.line.push(' ');
            write_fixed(&mut self.line, v / 1e3, 9);
        }
        for v in s.v_m_s.iter() {
            self.line.push(' ');
            write_fixed(&mut self.line, v / 1e3, 12);
        }
        self.end();
    }

    /// An AEM's data line: the attitude GCRF → body at `t_s`.
    pub fn attitude(&mut self, t_s: f64, q_bn: &Quat) {
        debug_assert_eq!(self.kind, Kind::Aem);
        self.begin(t_s);
        for v in q_bn.to_array() {
            self.line.push(' ');
            write_fixed(&mut self.line, v, 12);
        }
        self.end();
    }

    /// The header and metadata, with the first and last epochs written.
    fn header(&self) -> String {
        let m = &self.messages;
        let mut h = String::new();
        let version = match self.kind {
            Kind::Oem => "CCSDS_OEM_VERS",
            Kind::Aem => "CCSDS_AEM_VERS",
        };
        kv(&mut h, version, m.version);
        for c in &m.comments {
            kv_comment(&mut h, c);
        }
        kv(&mut h, "CREATION_DATE", &m.created);
        kv(&mut h, "ORIGINATOR", "BORESIGHT");
        h.push_str("\nMETA_START\n");
        kv_comment(&mut h, &self.comment);
        if self.kind == Kind::Aem {
            kv_comment(
                &mut h,
                "Quaternion Q1 Q2 Q3 QC, scalar last (QC >= 0), rotating GCRF into SC_BODY_1: A(q) maps GCRF components to body components",
            );
            kv_comment(
                &mut h,
                "A(q_bn) = A(q_bh) dcm_hn, q_bh the time series' LVLH-to-body attitude; the instrument boresight is body +z",
            );
        }
        kv(&mut h, "OBJECT_NAME", &self.object_name);
        kv(&mut h, "OBJECT_ID", &self.object_id);
        kv(&mut h, "CENTER_NAME", "EARTH");
        let epoch = |t_s: f64| {
            let mut e = String::new();
            write_epoch(&mut e, &m.epoch.utc_at(t_s), m.decimals);
            e
        };
        let (start, stop) = (epoch(self.first_s.unwrap_or(0.0)), epoch(self.last_s));
        match self.kind {
            Kind::Oem => {
                kv(&mut h, "REF_FRAME", "GCRF");
                kv(&mut h, "TIME_SYSTEM", "UTC");
                kv(&mut h, "START_TIME", &start);
                kv(&mut h, "STOP_TIME", &stop);
                kv(&mut h, "INTERPOLATION", "LAGRANGE");
                let degree = lagrange_degree(m.interval_s, m.radius_m, m.n_rad_s, self.lines);
                kv(&mut h, "INTERPOLATION_DEGREE", &degree.to_string());
                h.push_str("META_STOP\n\n");
            }
            Kind::Aem => {
                kv(&mut h, "REF_FRAME_A", "GCRF");
                kv(&mut h, "REF_FRAME_B", "SC_BODY_1");
                if m.v1 {
                    kv(&mut h, "ATTITUDE_DIR", "A2B");
                }
                kv(&mut h, "TIME_SYSTEM", "UTC");
                kv(&mut h, "START_TIME", &start);
                kv(&mut h, "STOP_TIME", &stop);
                kv(&mut h, "ATTITUDE_TYPE", "QUATERNION");
                if m.v1 {
                    kv(&mut h, "QUATERNION_TYPE", "LAST");
                }
                h.push_str("META_STOP\n\nDATA_START\n");
            }
        }
        h
    }

    /// Writes the file (header, data, and the AEM's `DATA_STOP`) atomically, or returns the
    /// first error (naming the file) and leaves the target as it was.
    pub fn commit(self) -> Result<(), String> {
        let header = self.header();
        let Message {
            kind,
            path,
            data,
            error,
            ..
        } = self;
        let write = || -> std::io::Result<()> {
            if let Some(e) = error {
                return Err(e);
            }
            let mut data = data.into_inner().map_err(|e| e.into_error())?;
            data.rewind()?;
            let mut out = AtomicFile::create(&path)?;
            out.write_all(header.as_bytes())?;
            std::io::copy(&mut data, &mut out)?;
            if kind == Kind::Aem {
                out.write_all(b"DATA_STOP\n")?;
            }
            out.commit()
        };
        write().map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}

fn kv(h: &mut String, key: &str, value: &str) {
    let _ = writeln!(h, "{key} = {value}");
}

fn kv_comment(h: &mut String, text: &str) {
    let _ = writeln!(h, "COMMENT {text}");
}

/// `YYYY-MM-DDThh:mm:ss` and `decimals` digits of the second (none for 0; at most 9).
fn write_epoch(line: &mut String, c: &UtcCalendar, decimals: usize) {
    write_digits(line, c.year.unsigned_abs() as u64, 4);
    for (sep, v) in [
        ('-', c.month),
        ('-', c.day),
        ('T', c.hour),
        (':', c.minute),
        (':', c.second),
    ] {
        line.push(sep);
        write_digits(line, u64::from(v), 2);
    }
    if decimals > 0 {
        let decimals = decimals.min(9);
        line.push('.');
        let digits = c.nanosecond / 10u32.pow(9 - decimals as u32);
        write_digits(line, u64::from(digits), decimals);
    }
}

/// `v` in decimal, zero-padded to at least `width` digits.
fn write_digits(line: &mut String, mut v: u64, width: usize) {
    let mut buf = [b'0'; 20];
    let mut i = buf.len();
    while v > 0 || buf.len() - i < width {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
    }
    for &b in &buf[i..] {
        line.push(b as char);
    }
}

/// `v` with `decimals` digits after the point (1 to 15, `|v| · 10^decimals` below 9e18),
/// rounded half away from zero; no sign for a value that rounds to zero.
fn write_fixed(line: &mut String, v: f64, decimals: usize) {
    let m = (v * 10f64.powi(decimals as i32)).round() as i64;
    if m < 0 {
        line.push('-');
    }
    let m = m.unsigned_abs();
    let unit = 10u64.pow(decimals as u32);
    write_digits(line, m / unit, 1);
    line.push('.');
    write_digits(line, m % unit, decimals);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_numbers_and_epochs() {
        let f = |v: f64, d: usize| {
            let mut s = String::new();
            write_fixed(&mut s, v, d);
            s
        };
        assert_eq!(f(6878.137, 9), "6878.137000000");
        assert_eq!(f(-0.5e-9, 6), "0.000000");
        assert_eq!(f(-7.612_345_678_901_23, 12), "-7.612345678901");
        assert_eq!(f(0.999_999_999_999_9, 12), "1.000000000000");
        assert_eq!(f(-6_878.000_000_000_4, 9), "-6878.000000000");
        let c = UtcCalendar {
            year: 2027,
            month: 3,
            day: 21,
            hour: 1,
            minute: 30,
            second: 5,
            nanosecond: 123_456_789,
        };
        let e = |d: usize| {
            let mut s = String::new();
            write_epoch(&mut s, &c, d);
            s
        };
        assert_eq!(e(6), "2027-03-21T01:30:05.123456");
        assert_eq!(e(9), "2027-03-21T01:30:05.123456789");
        assert_eq!(e(0), "2027-03-21T01:30:05");
        assert_eq!(f(0.0, 3), "0.000");
    }
}
