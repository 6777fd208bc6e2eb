//! The mission built into the binary: the worked example of patent KR 10-0865904 flown on
//! estimated attitude (seed 2's gyro and two star trackers on every satellite, the MEKF, and
//! the attitude law on the estimate), the text of `missions/kr0865904_estimated.ron`, opened by
//! the workbench and flown by `--batch` when no mission is given.

/// The text of the built-in mission.
pub const TEXT: &str = include_str!("../../../missions/kr0865904_estimated.ron");

/// How the built-in mission is named in messages and reports.
pub const LABEL: &str = "(built-in) missions/kr0865904_estimated.ron";

#[cfg(test)]
mod tests {
    use super::*;
    use boresight_core::scenario::{Mission, Sensing};

    #[test]
    fn the_built_in_mission_is_the_patent_formation_on_seed_2_s_sensors_and_the_estimate() {
        let m = crate::mission::parse(TEXT, LABEL).expect("the built-in mission parses");
        let patent = Mission::patent_example();
        assert_eq!(m.satellites, patent.satellites);
        assert_eq!(m.target(), patent.target());
        assert_eq!(m.orbit, patent.orbit);
        assert_eq!(m.sensors, Some(Mission::seed2_sensors()));
        assert_eq!(m.sensing, Some(Sensing::Estimated));
        assert_eq!(m.estimator.clone().unwrap_or_default(), Default::default());
        m.check().expect("the built-in mission is valid");
    }
}
