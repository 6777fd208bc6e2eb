//! The sensors' fields the workbench edits (mission field `sensors`): the list `m` shows, in
//! its order, each field's name in the file, its unit, its value and how a typed value is
//! written back. The values are the file's (arcsec, seconds, degrees); whether they are valid
//! is decided by the core's check ([`crate::mission::Mission::check`]), not here.
//!
//! **Adding a field**: a variant of [`SensorField`], then one arm in each of
//! [`SensorField::key`], [`SensorField::what`], [`SensorField::unit`], [`SensorField::get`] and
//! [`SensorField::set`] (a three-number field also in [`SensorField::count`]), and the variant in
//! [`fields`] where the list should show it. The prompt, the check and undo come with it.

use crate::mission::Sensors;

/// One editable field of the sensors. A tracker's fields carry its index in
/// `sensors.star_trackers`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorField {
    /// `sensors.gyro.arw_arcsec_per_sqrt_s`, the angle random walk σ_v.
    GyroArw,
    /// `sensors.gyro.rrw_arcsec_per_s_sqrt_s`, the rate random walk σ_u.
    GyroRrw,
    /// `sensors.star_trackers[j].interval_s`.
    Interval(usize),
    /// `sensors.star_trackers[j].noise_arcsec`.
    Noise(usize),
    /// `sensors.star_trackers[j].misalignment_arcsec`, three numbers (x, y, z).
    Misalignment(usize),
    /// `sensors.star_trackers[j].sun_exclusion_deg`.
    SunExclusion(usize),
    /// `sensors.star_trackers[j].earth_exclusion_deg`.
    EarthExclusion(usize),
}

/// Every editable field of `sensors`, in the order the list shows them: the gyro's, then each
/// star tracker's.
pub fn fields(sensors: &Sensors) -> Vec<SensorField> {
    let mut out = vec![SensorField::GyroArw, SensorField::GyroRrw];
    for j in 0..sensors.star_trackers.len() {
        out.extend([
            SensorField::Interval(j),
            SensorField::Noise(j),
            SensorField::Misalignment(j),
            SensorField::SunExclusion(j),
            SensorField::EarthExclusion(j),
        ]);
    }
    out
}

impl SensorField {
    /// The star tracker it belongs to, `None` for the gyro's.
    pub fn tracker(self) -> Option<usize> {
        match self {
            SensorField::GyroArw | SensorField::GyroRrw => None,
            SensorField::Interval(j)
            | SensorField::Noise(j)
            | SensorField::Misalignment(j)
            | SensorField::SunExclusion(j)
            | SensorField::EarthExclusion(j) => Some(j),
        }
    }

    /// Its key in the file, within the gyro or the tracker.
    pub fn key(self) -> &'static str {
        match self {
            SensorField::GyroArw => "arw_arcsec_per_sqrt_s",
            SensorField::GyroRrw => "rrw_arcsec_per_s_sqrt_s",
            SensorField::Interval(_) => "interval_s",
            SensorField::Noise(_) => "noise_arcsec",
            SensorField::Misalignment(_) => "misalignment_arcsec",
            SensorField::SunExclusion(_) => "sun_exclusion_deg",
            SensorField::EarthExclusion(_) => "earth_exclusion_deg",
        }
    }

    /// Its whole path in the file, as the check names it: `sensors.star_trackers[0].noise_arcsec`.
    pub fn path(self) -> String {
        match self.tracker() {
            None => format!("sensors.gyro.{}", self.key()),
            Some(j) => format!("sensors.star_trackers[{j}].{}", self.key()),
        }
    }

    /// What it is, for the list and the prompt.
    pub fn what(self) -> &'static str {
        match self {
            SensorField::GyroArw => "angle random walk σ_v",
            SensorField::GyroRrw => "rate random walk σ_u",
            SensorField::Interval(_) => "interval between readings",
            SensorField::Noise(_) => "noise σ per axis",
            SensorField::Misalignment(_) => "misalignment x, y, z (truth only)",
            SensorField::SunExclusion(_) => "Sun exclusion half-angle",
            SensorField::EarthExclusion(_) => "Earth exclusion half-angle",
        }
    }

    /// Its unit, as the file writes it.
    pub fn unit(self) -> &'static str {
        match self {
            SensorField::GyroArw => "arcsec/s^½",
            SensorField::GyroRrw => "arcsec/s^3/2",
            SensorField::Interval(_) => "s",
            SensorField::Noise(_) | SensorField::Misalignment(_) => "arcsec",
            SensorField::SunExclusion(_) | SensorField::EarthExclusion(_) => "deg",
        }
    }

    /// How many numbers it takes: 3 for the misalignment, else 1.
    pub fn count(self) -> usize {
        match self {
            SensorField::Misalignment(_) => 3,
            _ => 1,
        }
    }

    /// Its value in `sensors` (`None`: a tracker that is not there).
    pub fn get(self, sensors: &Sensors) -> Option<Vec<f64>> {
        let g = &sensors.gyro;
        let t = self.tracker().map(|j| sensors.star_trackers.get(j));
        Some(match (self, t) {
            (SensorField::GyroArw, _) => vec![g.arw_arcsec_per_sqrt_s],
            (SensorField::GyroRrw, _) => vec![g.rrw_arcsec_per_s_sqrt_s],
            (_, Some(None) | None) => return None,
            (SensorField::Interval(_), Some(Some(t))) => vec![t.interval_s],
            (SensorField::Noise(_), Some(Some(t))) => vec![t.noise_arcsec],
            (SensorField::Misalignment(_), Some(Some(t))) => t.misalignment_arcsec.to_vec(),
            (SensorField::SunExclusion(_), Some(Some(t))) => vec![t.sun_exclusion_deg],
            (SensorField::EarthExclusion(_), Some(Some(t))) => vec![t.earth_exclusion_deg],
        })
    }

    /// Writes `v` ([`SensorField::count`] numbers) into `sensors`; a tracker that is not there
    /// is left alone.
    pub fn set(self, sensors: &mut Sensors, v: &[f64]) {
        let g = &mut sensors.gyro;
        match self {
            SensorField::GyroArw => g.arw_arcsec_per_sqrt_s = v[0],
            SensorField::GyroRrw => g.rrw_arcsec_per_s_sqrt_s = v[0],
            _ => {
                let Some(t) = self
                    .tracker()
                    .and_then(|j| sensors.star_trackers.get_mut(j))
                else {
                    return;
                };
                match self {
                    SensorField::Interval(_) => t.interval_s = v[0],
                    SensorField::Noise(_) => t.noise_arcsec = v[0],
                    SensorField::Misalignment(_) => {
                        t.misalignment_arcsec = [v[0], v[1], v[2]];
                    }
                    SensorField::SunExclusion(_) => t.sun_exclusion_deg = v[0],
                    SensorField::EarthExclusion(_) => t.earth_exclusion_deg = v[0],
                    SensorField::GyroArw | SensorField::GyroRrw => {}
                }
            }
        }
    }

    /// Its value as the list and the prompt show it (the shortest text that reads back to it),
    /// numbers separated by commas.
    pub fn text(self, sensors: &Sensors) -> String {
        self.get(sensors).map_or_else(
            || "—".to_string(),
            |v| {
                v.iter()
                    .map(|&x| super::format::number_text(x))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::Mission;

    #[test]
    fn every_field_reads_back_what_it_writes_under_the_path_the_check_names() {
        let mut s = Mission::seed2_sensors();
        let list = fields(&s);
        assert_eq!(list.len(), 2 + 2 * 5);
        for (k, f) in list.iter().enumerate() {
            let v: Vec<f64> = (0..f.count()).map(|i| (k * 3 + i) as f64 + 0.5).collect();
            f.set(&mut s, &v);
            assert_eq!(f.get(&s), Some(v), "{}", f.path());
        }
        assert_eq!(
            SensorField::Noise(1).path(),
            "sensors.star_trackers[1].noise_arcsec"
        );
        assert_eq!(
            SensorField::GyroRrw.path(),
            "sensors.gyro.rrw_arcsec_per_s_sqrt_s"
        );
        // A tracker that is not there: nothing to read, nothing written.
        let before = s.clone();
        SensorField::Noise(7).set(&mut s, &[1.0]);
        assert_eq!(s, before);
        assert_eq!(SensorField::Noise(7).get(&s), None);
    }
}
