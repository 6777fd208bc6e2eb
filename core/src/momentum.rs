//! Momentum management (DESIGN.md §10 "Unloading"): when the reaction wheels fill, the
//! thrusters are asked for a torque that takes the momentum out.
//!
//! **Frames and units.** Body axes; wheel momentum `h_w` relative to the body \[N·m·s\]
//! (`ḣ_w = −τ_w`, τ_w the wheels' torque on the body), torques [N·m].
//!
//! **The dump.** With `h_max` the wheels' per-axis limit, a dump starts at a control instant
//! when some axis holds `|h_w,i| > start · h_max`, and ends at the first control instant at
//! which every axis holds `|h_w,i| < stop · h_max` (hysteresis: between the two, a dump under
//! way goes on and none starts). During a dump the thrusters are asked for
//!
//! ```text
//! τ_dump,i = clamp(−k h_w,i, −τ_d, τ_d),   k = τ_d / (stop · h_max)
//! ```
//!
//! with `τ_d` = `wheels.unload.torque_nm`: the full dump torque on the fullest axis until it is
//! down to the stop fraction, each other axis driven toward zero in proportion. The wheels go on
//! delivering the attitude law's torque (torque-first allocation), so the body feels
//! `τ_dump + (τ_cmd − τ_dump) = τ_cmd` and the wheels lose momentum at the rate `τ_dump`.
//!
//! **Limits.** One decision per control instant; the dump torque is a demand the allocator
//! weighs against the force demand (it is met exactly whenever the thrusters can deliver both),
//! not a constraint.

use nalgebra::Vector3;

/// The dump's figures in SI (from the mission's `wheels.unload`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnloadConfig {
    /// A dump starts above this momentum on any axis [N·m·s].
    pub start_nms: f64,
    /// A dump ends once every axis is below this momentum [N·m·s].
    pub stop_nms: f64,
    /// The largest dump torque on each axis [N·m].
    pub torque_nm: f64,
}

impl UnloadConfig {
    /// The dump of wheels with limit `max_momentum_nms` that starts at `start_fraction` of it,
    /// stops below `stop_fraction` and asks for at most `torque_nm` per axis.
    pub fn new(
        start_fraction: f64,
        stop_fraction: f64,
        torque_nm: f64,
        max_momentum_nms: f64,
    ) -> UnloadConfig {
        UnloadConfig {
            start_nms: start_fraction * max_momentum_nms,
            stop_nms: stop_fraction * max_momentum_nms,
            torque_nm,
        }
    }

    /// The gain `k` [1/s] of the dump torque `−k h_w`.
    pub fn gain_per_s(&self) -> f64 {
        self.torque_nm / self.stop_nms
    }
}

/// One satellite's dump state: whether a dump is under way, and how many have started.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Unloader {
    dumping: bool,
    episodes: u64,
}

impl Unloader {
    /// The dump torque for the control period that starts with wheel momentum `h_w` [N·m·s]
    /// (body axes), after updating the hysteresis; `None` when no dump is under way.
    pub fn update(&mut self, c: &UnloadConfig, h_w: &Vector3<f64>) -> Option<Vector3<f64>> {
        let fullest = h_w.amax();
        if self.dumping && fullest < c.stop_nms {
            self.dumping = false;
        } else if !self.dumping && fullest > c.start_nms {
            self.dumping = true;
            self.episodes += 1;
        }
        let k = c.gain_per_s();
        self.dumping
            .then(|| h_w.map(|h| (-k * h).clamp(-c.torque_nm, c.torque_nm)))
    }

    /// Ends a dump under way, and starts none until [`Unloader::update`] is called again (for
    /// a satellite whose thrusters can no longer deliver one).
    pub fn cancel(&mut self) {
        self.dumping = false;
    }

    /// Whether a dump is under way.
    pub fn dumping(&self) -> bool {
        self.dumping
    }

    /// Dumps started so far.
    pub fn episodes(&self) -> u64 {
        self.episodes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dump_starts_above_the_start_fraction_and_ends_below_the_stop_fraction() {
        let c = UnloadConfig::new(0.5, 0.1, 0.02, 4.0);
        let mut u = Unloader::default();
        // Between the fractions with no dump under way: none starts.
        assert_eq!(u.update(&c, &Vector3::new(1.9, -1.0, 0.0)), None);
        // Past 2 N·m·s on y: a dump, the full torque on y against its sign, x in proportion
        // (k = 0.02 / 0.4 = 0.05 /s).
        let t = u.update(&c, &Vector3::new(0.2, -2.1, 0.0)).unwrap();
        assert!((t - Vector3::new(-0.01, 0.02, 0.0)).amax() < 1e-15, "{t:?}");
        assert_eq!(u.episodes(), 1);
        // Between the fractions with a dump under way: it goes on.
        assert!(u.update(&c, &Vector3::new(0.0, -1.0, 0.0)).is_some());
        // One axis still at the stop fraction: it goes on; all below: it ends.
        assert!(u.update(&c, &Vector3::new(0.0, 0.0, 0.4)).is_some());
        assert_eq!(u.update(&c, &Vector3::new(0.39, -0.39, 0.0)), None);
        assert!(!u.dumping());
        // A second episode.
        assert!(u.update(&c, &Vector3::new(0.0, 0.0, 2.5)).is_some());
        assert_eq!(u.episodes(), 2);
    }
}
