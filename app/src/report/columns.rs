//! The columns of `timeseries_<satellite>.csv`, in one table: each row's name, unit,
//! description and accessor make the CSV header, its values, the `--batch` help's column list
//! and, for a column a plot shows, that plot's y-axis label.
//!
//! **Frames and units.** Positions \[m\] and velocities [m/s] are the true state in LVLH.
//! `q1..q4` is the true attitude LVLH → body, Shuster scalar last, `q4 ≥ 0` (compare with the
//! planner's `q_cmd`). `wx..wz` is the true body rate relative to inertial space, body axes
//! [rad/s]. `pointing_error_arcsec` is the angle between the true boresight (body +z) and the
//! line of sight from the true position to the target. `position_error_m` is the distance from
//! guidance's desired position at that instant. `fx..fz_cmd_n` is the force demand m·U in LVLH
//! \[N\]; `tx..tz_nm` the applied torque in body axes [N·m]. `est_err_*_arcsec` is the attitude
//! estimation error δθ in body axes (true = δq(δθ) ⊗ estimate), `sigma_*_arcsec` the filter's
//! 1σ per body axis and `bias_err_*_deg_h` the gyro bias error `b − b̂`, all at the filter's
//! last epoch at or before the row's time; they are zero for a mission without sensors.
//! `fbx..fbz_cmd_n` and `tbx..tbz_cmd_nm` are the demand the thrust allocator received, in body
//! axes (the force through the estimated attitude when estimation is on; the torque zero when
//! wheels hold the attitude), `hwx..hwz_nms` the momentum stored in the reaction wheels, body
//! axes [N·m·s] (zero when thrusters hold the attitude), and `thr_0_n … thr_{m−1}_n`
//! ([`THRUSTER_COLUMN`]) the thrust of each of the satellite's `m` thrusters in layout order
//! (with `thrusters_pulse`, each control period's mean), all as held at the row's time.
//!
//! `target_x_m..target_z_m` is the target's LVLH position at the row's time (for a star,
//! `target_dir_x..target_dir_z`, its unit direction), and `target_elevation_deg` the chief's
//! elevation above a ground target's horizon. With a timeline over several targets they are
//! `target_index` (the active target's index in the mission) and `target_x..target_z`, its
//! position \[m\] or, for a star, its unit direction.
//!
//! **Limits.** The fixed columns come first, in the order the issues fixed (the simulation's 22,
//! the estimation's 9, the allocation's 6, the wheels' 3); a reader may rely on that order. Then
//! the target's 3 or 4 ([`target_columns`]: they depend on the target's kind, or the timeline), then the thrust
//! columns, which are not rows of [`COLUMNS`]: their number depends on the satellite.

use boresight_core::scenario::Scenario;
use boresight_core::sim::Sample;
use boresight_core::target::TargetKind;
use boresight_core::units::{ARCSEC_PER_RAD, DEG_H_PER_RAD_S};

/// One fixed column of the time series.
#[derive(Clone, Copy, Debug)]
pub struct Column {
    /// Header name, e.g. `pointing_error_arcsec`.
    pub name: &'static str,
    /// Unit, e.g. `arcsec`; `-` for a dimensionless one.
    pub unit: &'static str,
    /// What the value is, in a few words.
    pub description: &'static str,
    /// The value of a sample in this column's unit.
    pub value: fn(&Sample) -> f64,
    /// The y-axis label of the plot that shows this column, if one does.
    pub axis: Option<&'static str>,
}

const fn col(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    value: fn(&Sample) -> f64,
) -> Column {
    Column {
        name,
        unit,
        description,
        value,
        axis: None,
    }
}

const fn plotted(mut c: Column, axis: &'static str) -> Column {
    c.axis = Some(axis);
    c
}

/// The fixed columns, in file order.
pub const COLUMNS: [Column; 40] = [
    col("t_s", "s", "simulated time from t = 0", |s| s.t_s),
    col("x_m", "m", "true position, LVLH x", |s| s.r_h_m.x),
    col("y_m", "m", "true position, LVLH y", |s| s.r_h_m.y),
    col("z_m", "m", "true position, LVLH z", |s| s.r_h_m.z),
    col("vx_m_s", "m/s", "true velocity, LVLH x", |s| s.v_h_m_s.x),
    col("vy_m_s", "m/s", "true velocity, LVLH y", |s| s.v_h_m_s.y),
    col("vz_m_s", "m/s", "true velocity, LVLH z", |s| s.v_h_m_s.z),
    plotted(
        col(
            "q1",
            "-",
            "true attitude LVLH → body, scalar last, q4 ≥ 0: q1",
            |s| s.q_bh.to_array()[0],
        ),
        "q1 [-]",
    ),
    plotted(
        col("q2", "-", "true attitude: q2", |s| s.q_bh.to_array()[1]),
        "q2 [-]",
    ),
    plotted(
        col("q3", "-", "true attitude: q3", |s| s.q_bh.to_array()[2]),
        "q3 [-]",
    ),
    plotted(
        col("q4", "-", "true attitude: q4 (scalar)", |s| {
            s.q_bh.to_array()[3]
        }),
        "q4 [-]",
    ),
    col(
        "wx_rad_s",
        "rad/s",
        "true body rate relative to inertial, body x",
        |s| s.omega_bn_b.x,
    ),
    col(
        "wy_rad_s",
        "rad/s",
        "true body rate relative to inertial, body y",
        |s| s.omega_bn_b.y,
    ),
    col(
        "wz_rad_s",
        "rad/s",
        "true body rate relative to inertial, body z",
        |s| s.omega_bn_b.z,
    ),
    plotted(
        col(
            "pointing_error_arcsec",
            "arcsec",
            "angle from the true boresight (body +z) to the line of sight to the target",
            |s| s.pointing_error_arcsec,
        ),
        "angle from boresight to line of sight [arcsec]",
    ),
    plotted(
        col(
            "position_error_m",
            "m",
            "distance from guidance's desired position",
            |s| s.position_error_m,
        ),
        "distance from the guidance position |r − r_d| [m]",
    ),
    col("fx_cmd_n", "N", "force demand m·U, LVLH x", |s| {
        s.force_cmd_h_n.x
    }),
    col("fy_cmd_n", "N", "force demand m·U, LVLH y", |s| {
        s.force_cmd_h_n.y
    }),
    col("fz_cmd_n", "N", "force demand m·U, LVLH z", |s| {
        s.force_cmd_h_n.z
    }),
    plotted(
        col("tx_nm", "N·m", "applied torque, body x", |s| {
            s.torque_b_nm.x
        }),
        "τx [N·m]",
    ),
    plotted(
        col("ty_nm", "N·m", "applied torque, body y", |s| {
            s.torque_b_nm.y
        }),
        "τy [N·m]",
    ),
    plotted(
        col("tz_nm", "N·m", "applied torque, body z", |s| {
            s.torque_b_nm.z
        }),
        "τz [N·m]",
    ),
    plotted(
        col(
            "est_err_x_arcsec",
            "arcsec",
            "attitude estimation error δθ (true = δq(δθ) ⊗ estimate), body x; 0 without sensors",
            |s| (s.est_err_b_rad * ARCSEC_PER_RAD).x,
        ),
        "δθx [arcsec]",
    ),
    plotted(
        col(
            "est_err_y_arcsec",
            "arcsec",
            "attitude estimation error, body y",
            |s| (s.est_err_b_rad * ARCSEC_PER_RAD).y,
        ),
        "δθy [arcsec]",
    ),
    plotted(
        col(
            "est_err_z_arcsec",
            "arcsec",
            "attitude estimation error, body z",
            |s| (s.est_err_b_rad * ARCSEC_PER_RAD).z,
        ),
        "δθz [arcsec]",
    ),
    col(
        "sigma_x_arcsec",
        "arcsec",
        "the filter's 1σ, body x; 0 without sensors",
        |s| (s.sigma_b_rad * ARCSEC_PER_RAD).x,
    ),
    col(
        "sigma_y_arcsec",
        "arcsec",
        "the filter's 1σ, body y",
        |s| (s.sigma_b_rad * ARCSEC_PER_RAD).y,
    ),
    col(
        "sigma_z_arcsec",
        "arcsec",
        "the filter's 1σ, body z",
        |s| (s.sigma_b_rad * ARCSEC_PER_RAD).z,
    ),
    col(
        "bias_err_x_deg_h",
        "deg/h",
        "gyro bias error b − b̂, body x; 0 without sensors",
        |s| (s.bias_err_b_rad_s * DEG_H_PER_RAD_S).x,
    ),
    col(
        "bias_err_y_deg_h",
        "deg/h",
        "gyro bias error, body y",
        |s| (s.bias_err_b_rad_s * DEG_H_PER_RAD_S).y,
    ),
    col(
        "bias_err_z_deg_h",
        "deg/h",
        "gyro bias error, body z",
        |s| (s.bias_err_b_rad_s * DEG_H_PER_RAD_S).z,
    ),
    col(
        "fbx_cmd_n",
        "N",
        "force demand the thrust allocator received, body x",
        |s| s.force_cmd_b_n.x,
    ),
    col(
        "fby_cmd_n",
        "N",
        "force demand the thrust allocator received, body y",
        |s| s.force_cmd_b_n.y,
    ),
    col(
        "fbz_cmd_n",
        "N",
        "force demand the thrust allocator received, body z",
        |s| s.force_cmd_b_n.z,
    ),
    col(
        "tbx_cmd_nm",
        "N·m",
        "torque demand the thrust allocator received, body x; with wheels the dump torque during a momentum dump, else 0",
        |s| s.torque_cmd_b_nm.x,
    ),
    col(
        "tby_cmd_nm",
        "N·m",
        "torque demand the thrust allocator received, body y",
        |s| s.torque_cmd_b_nm.y,
    ),
    col(
        "tbz_cmd_nm",
        "N·m",
        "torque demand the thrust allocator received, body z",
        |s| s.torque_cmd_b_nm.z,
    ),
    plotted(
        col(
            "hwx_nms",
            "N·m·s",
            "momentum stored in the reaction wheels, body x; 0 when thrusters hold the attitude",
            |s| s.wheel_momentum_b_nms.x,
        ),
        "hx [N·m·s]",
    ),
    plotted(
        col(
            "hwy_nms",
            "N·m·s",
            "momentum stored in the reaction wheels, body y",
            |s| s.wheel_momentum_b_nms.y,
        ),
        "hy [N·m·s]",
    ),
    plotted(
        col(
            "hwz_nms",
            "N·m·s",
            "momentum stored in the reaction wheels, body z",
            |s| s.wheel_momentum_b_nms.z,
        ),
        "hz [N·m·s]",
    ),
];

/// The target's columns, after the [`COLUMNS`]: its LVLH position at the row's time (a point
/// fixed in LVLH or a ground site), and for a ground site the chief's elevation above its
/// horizon. [`target_columns`] picks them by kind.
pub const TARGET_POINT_COLUMNS: [Column; 4] = [
    col(
        "target_x_m",
        "m",
        "target position at the row's time, LVLH x",
        |s| s.target.vector().x,
    ),
    col("target_y_m", "m", "target position, LVLH y", |s| {
        s.target.vector().y
    }),
    col("target_z_m", "m", "target position, LVLH z", |s| {
        s.target.vector().z
    }),
    col(
        "target_elevation_deg",
        "deg",
        "the chief's elevation above a ground target's horizon (ground targets only)",
        |s| s.target_elevation_rad.unwrap_or(0.0).to_degrees(),
    ),
];

/// A star's columns instead of the position: its unit direction in LVLH at the row's time.
pub const TARGET_DIRECTION_COLUMNS: [Column; 3] = [
    col(
        "target_dir_x",
        "-",
        "a star target's unit direction at the row's time, LVLH x (instead of target_x_m)",
        |s| s.target.vector().x,
    ),
    col(
        "target_dir_y",
        "-",
        "a star's unit direction, LVLH y",
        |s| s.target.vector().y,
    ),
    col(
        "target_dir_z",
        "-",
        "a star's unit direction, LVLH z",
        |s| s.target.vector().z,
    ),
];

/// A timeline's columns instead: the active target's index in the mission and where it is.
pub const TIMELINE_TARGET_COLUMNS: [Column; 4] = [
    col(
        "target_index",
        "-",
        "the index in the mission's targets of the one pointed at (or turned to) at the row's time (a timeline)",
        |s| s.target_index as f64,
    ),
    col(
        "target_x",
        "m or -",
        "the active target's LVLH position [m] at the row's time, or a star's unit direction, x",
        |s| s.target.vector().x,
    ),
    col(
        "target_y",
        "m or -",
        "the active target's position or direction, LVLH y",
        |s| s.target.vector().y,
    ),
    col(
        "target_z",
        "m or -",
        "the active target's position or direction, LVLH z",
        |s| s.target.vector().z,
    ),
];

/// What a run's target columns describe: its one target, of a kind, or a timeline's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Targets {
    /// One target of this kind over the whole run.
    One(TargetKind),
    /// A timeline over several targets.
    Timeline,
}

impl Targets {
    /// The targets of `scenario`'s run.
    pub fn of(scenario: &Scenario) -> Targets {
        match scenario.campaign() {
            Some(_) => Targets::Timeline,
            None => Targets::One(scenario.target().kind()),
        }
    }
}

/// The target's columns of a run whose targets are `targets`.
pub fn target_columns(targets: Targets) -> &'static [Column] {
    match targets {
        Targets::One(TargetKind::Lvlh) => &TARGET_POINT_COLUMNS[..3],
        Targets::One(TargetKind::Ground) => &TARGET_POINT_COLUMNS,
        Targets::One(TargetKind::Celestial) => &TARGET_DIRECTION_COLUMNS,
        Targets::Timeline => &TIMELINE_TARGET_COLUMNS,
    }
}

/// The per-thruster column: its name pattern (`<j>` is the thruster's 0-based index in layout
/// order), unit and description.
pub const THRUSTER_COLUMN: (&str, &str, &str) = (
    "thr_<j>_n",
    "N",
    "thrust of thruster j, one column per thruster in layout order",
);

/// The header of a satellite with `thrusters` thrusters pointing at a target of `kind`: the
/// [`COLUMNS`], the [`target_columns`], then one `thr_<j>_n` per thruster.
pub fn csv_header(thrusters: usize, targets: Targets) -> String {
    let mut h = COLUMNS
        .iter()
        .chain(target_columns(targets))
        .map(|c| c.name)
        .collect::<Vec<_>>()
        .join(",");
    for j in 0..thrusters {
        h.push_str(&format!(",thr_{j}_n"));
    }
    h
}

/// The column with this header name.
pub fn column(name: &str) -> Option<&'static Column> {
    COLUMNS.iter().find(|c| c.name == name)
}

/// The y-axis label of a plot showing column `name`. Panics for a name that is not a plotted
/// column: the plots name their columns by literal, so that is a bug.
pub fn axis_label(name: &str) -> &'static str {
    match column(name).and_then(|c| c.axis) {
        Some(a) => a,
        None => panic!("{name} is not a plotted time-series column"),
    }
}

/// The `--batch` help's column list: one line per column, `name [unit]  description`, each
/// indented by `indent` spaces.
pub fn help(indent: usize) -> String {
    let pad = " ".repeat(indent);
    // Every row a file may have: the fixed columns and each kind's target columns.
    let all = || {
        COLUMNS
            .iter()
            .chain(&TARGET_POINT_COLUMNS)
            .chain(&TARGET_DIRECTION_COLUMNS)
            .chain(&TIMELINE_TARGET_COLUMNS)
    };
    let width = all()
        .map(|c| c.name.len() + c.unit.len())
        .chain([THRUSTER_COLUMN.0.len() + THRUSTER_COLUMN.1.len()])
        .max()
        .unwrap_or(0)
        + 3;
    let rows = all()
        .map(|c| (c.name, c.unit, c.description))
        .chain([THRUSTER_COLUMN]);
    let mut out = String::new();
    for (name, unit, description) in rows {
        let head = format!("{name} [{unit}]");
        out.push_str(&format!(
            "{pad}{head:<width$} {description}\n",
            width = width
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_csv_safe() {
        for (i, c) in COLUMNS.iter().enumerate() {
            assert!(
                c.name
                    .chars()
                    .all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '_'),
                "{}",
                c.name
            );
            assert!(
                COLUMNS[..i].iter().all(|d| d.name != c.name),
                "{} twice",
                c.name
            );
            assert!(
                !c.unit.is_empty() && !c.description.is_empty(),
                "{}",
                c.name
            );
        }
    }

    #[test]
    fn help_lists_every_column() {
        let h = help(4);
        assert_eq!(h.lines().count(), COLUMNS.len() + 4 + 3 + 4 + 1);
        for c in &COLUMNS {
            assert!(
                h.contains(&format!("    {} [{}] ", c.name, c.unit)),
                "{}",
                c.name
            );
        }
        assert!(h.contains("thr_<j>_n [N] "));
    }

    #[test]
    fn plotted_columns_have_axis_labels() {
        assert_eq!(
            axis_label("pointing_error_arcsec"),
            "angle from boresight to line of sight [arcsec]"
        );
        assert_eq!(axis_label("q3"), "q3 [-]");
        assert!(column("no_such_column").is_none());
        assert!(std::panic::catch_unwind(|| axis_label("t_s")).is_err());
    }
}
