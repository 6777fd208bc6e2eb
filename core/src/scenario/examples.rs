//! Two canned missions, built from the schema's defaults: the worked example of patent
//! KR 10-0865904 and the simulation of seed 2. The files `missions/kr0865904.ron` and
//! `missions/seed2_attitude_determination.ron` hold the same missions as text.

use super::schema::{
    ControlSettings, Gyro, Mission, Orbit, Satellite, Sensing, Sensors, SimSettings, StarTracker,
    Target,
};
use crate::allocation::AllocationWeights;
use crate::orbit::CircularOrbit;

impl Mission {
    /// The worked example of patent KR 10-0865904 (¶109): a 7200 km circular orbit, satellites
    /// A = 50(√3, 0, −1), B = 50(−√3, 0, −1), C = (0, 0, 100) m starting at rest with the LVLH
    /// attitude, target T = 100(1, −1, 1) m, and every other setting at its default.
    pub fn patent_example() -> Mission {
        let r3 = 3f64.sqrt();
        Mission {
            name: "KR 10-0865904 worked example".into(),
            description: String::new(),
            orbit: Orbit {
                radius_m: 7.2e6,
                inclination_deg: 0.0,
                raan_deg: 0.0,
                arg_latitude_deg: 0.0,
                epoch_utc: crate::earth::DEFAULT_EPOCH_UTC.into(),
                ut1_minus_utc_s: 0.0,
                drag_area_m2: None,
                drag_coefficient: super::schema::DEFAULT_DRAG_COEFFICIENT,
                mass_kg: None,
            },
            target: Some(Target::lvlh(
                super::schema::DEFAULT_TARGET_NAME,
                [100.0, -100.0, 100.0],
            )),
            targets: Vec::new(),
            timeline: None,
            timeline_idle: Default::default(),
            satellites: vec![
                Satellite::at("A", [50.0 * r3, 0.0, -50.0]),
                Satellite::at("B", [-50.0 * r3, 0.0, -50.0]),
                Satellite::at("C", [0.0, 0.0, 100.0]),
            ],
            maneuver_s: super::schema::DEFAULT_MANEUVER_S,
            guidance: Default::default(),
            sim: SimSettings::default(),
            control: ControlSettings::default(),
            sensing: None,
            sensors: None,
            estimator: None,
            allocation: AllocationWeights::default(),
            report: Default::default(),
            perturbations: Default::default(),
            wheels: Default::default(),
            thrusters_pulse: None,
            budget: Default::default(),
        }
    }

    /// The sensors of seed 2 (§7 of the paper): the default gyro, and two star trackers on
    /// (1, 0, 0) and (0, 1, 1)/√2 with the default noise and interval.
    pub fn seed2_sensors() -> Sensors {
        Sensors {
            gyro: Gyro::default(),
            star_trackers: vec![
                StarTracker::seed2([1.0, 0.0, 0.0]),
                StarTracker::seed2([0.0, 1.0, 1.0]),
            ],
        }
    }

    /// A ring of `n` satellites named `S000`, `S001`, …, evenly spaced on a circle of radius
    /// 100 m about the chief in the LVLH x–z plane (the first on +x), pointing at the patent's
    /// target with [`Mission::seed2_sensors`] and the attitude law on the estimate; every other
    /// setting at its default (9000 s). The formation of the scaling benchmarks.
    pub fn ring_example(n: usize) -> Mission {
        let mut m = Mission::patent_example();
        m.name = format!("Ring of {n}, estimated attitude");
        m.satellites = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                Satellite::at(&format!("S{i:03}"), [100.0 * a.cos(), 0.0, 100.0 * a.sin()])
            })
            .collect();
        m.sensing = Some(Sensing::Estimated);
        m.sensors = Some(Mission::seed2_sensors());
        m
    }

    /// The simulation of seed 2 (§7 of the paper): one satellite at the chief turning at
    /// ω = (0, 0, 0.00106) rad/s relative to inertial space, torque-free (both control loops
    /// off, no manoeuvre), 9000 s, with [`Mission::seed2_sensors`] and estimated sensing. Its
    /// boresight (+z) looks along the orbit normal at a target 1 km away.
    pub fn seed2_example() -> Mission {
        let mut m = Mission::patent_example();
        let n = CircularOrbit::new(m.orbit.radius_m, 0.0, 0.0, 0.0)
            .map(|o| o.mean_motion_rad_s())
            .unwrap_or_default();
        m.name = "Seed 2: gyro and two star trackers, MEKF".into();
        m.target_mut().position_m = Some([0.0, 0.0, 1000.0]);
        let mut sc = Satellite::at("SC", [0.0; 3]);
        sc.angular_velocity_rad_s = [0.0, 0.0, 0.00106 - n];
        m.satellites = vec![sc];
        m.maneuver_s = 0.0;
        m.control.position = false;
        m.control.attitude = false;
        m.sensing = Some(Sensing::Estimated);
        m.sensors = Some(Mission::seed2_sensors());
        m
    }
}
