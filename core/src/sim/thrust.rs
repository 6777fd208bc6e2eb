//! One control period's thrust and the wheels' torque under it (DESIGN.md §9, §10): the pieces
//! of the period between which the thrust is constant, the pulses of on–off thrusters, and the
//! wheels' torque in each piece.
//!
//! **Frames and units.** Body axes; times from the period's start \[s\], forces \[N\], torques
//! [N·m].
//!
//! **Pulses** (`thrusters_pulse`). Thruster `j` with allocated thrust `f_j` and limit `F_j`
//! fires for `t_j = clamp(round((f_j T / F_j + r_j) / t_min) · t_min, 0, T)` at full thrust,
//! and carries the remainder `r_j ← r_j + f_j T / F_j − t_j` into the next period (error
//! feedback, as Basilisk's `thrFiringRemainder`): no impulse is lost on average, and
//! `|r_j| ≤ t_min/2` always. Each pulse is centred in the period, over `[(T − t_j)/2,
//! (T + t_j)/2]`: its impulse then has the same first moment about the period's start as the
//! proportional thrust `f_j` held over the period, so the state at the period's end differs
//! from the proportional one only at second order in the impulse's spread, and two thrusters
//! of equal on-time (the allocator's opposing pairs) fire together, their torques cancelling at
//! every instant.
//!
//! **The wheels under the pulses.** The wheels deliver the attitude law's command less the
//! thrusters' torque *as fired*: in piece `p`, `w_p = clamp(τ_w − τ_p + c, τ_min, τ_max)` per
//! axis, where the offset `c` is the one that makes the period's wheel impulse
//! `Σ d_p w_p` equal to `T · clamp(τ_w − τ̄, τ_min, τ_max)` (τ̄ the thrusters' mean torque):
//! what a pulse's torque exceeds the wheel's limit by is made up in the rest of the period.
//! Among the wheel torques with that impulse within the limits it is the one closest (least
//! squares over the period) to cancelling each pulse where it fires. With proportional thrust
//! there is one piece and `w = clamp(τ_w − τ̄, τ_min, τ_max)`.
//!
//! **Limits.** Pieces are at most `2m + 1` for `m` thrusters; the thrust of a piece is
//! constant (no rise or tail-off of a pulse).

#[cfg(doc)]
use crate::allocation::Allocator;
use crate::allocation::Thruster;
use nalgebra::Vector3;

/// One piece of a control period's thrust: from the previous piece's end (or the period's
/// start) until `until_s` into the period, these thrusters' force and torque and their total
/// thrust, and the wheels' torque meanwhile.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Burn {
    pub(super) until_s: f64,
    pub(super) force_b_n: Vector3<f64>,
    pub(super) torque_b_nm: Vector3<f64>,
    pub(super) thrust_n: f64,
    pub(super) wheel_b_nm: Vector3<f64>,
}

impl Burn {
    /// Adds a thruster firing at `thrust_n`; `col` is its force and torque per newton, its
    /// column of `[B_F; B_τ]` ([`Allocator::wrench_columns`]).
    pub(super) fn fire(&mut self, col: &[f64; 6], thrust_n: f64) {
        self.force_b_n += Vector3::new(col[0], col[1], col[2]) * thrust_n;
        self.torque_b_nm += Vector3::new(col[3], col[4], col[5]) * thrust_n;
        self.thrust_n += thrust_n;
    }
}

impl Burn {
    /// Its propellant flow \[kg/s\], `Σ thrust / (I_sp g0)`.
    pub(super) fn flow_kg_s(&self, exhaust_speed_m_s: f64) -> f64 {
        self.thrust_n / exhaust_speed_m_s
    }
}

/// The on-time of a thruster of limit `max_thrust_n` allocated `thrust_n` over a period of
/// `period_s`, in whole `t_min` with the remainder `remainder_s` carried in, and the
/// remainder it carries out \[s\].
pub(super) fn on_time(
    thrust_n: f64,
    max_thrust_n: f64,
    period_s: f64,
    t_min: f64,
    remainder_s: f64,
) -> (f64, f64) {
    if max_thrust_n <= 0.0 {
        return (0.0, 0.0);
    }
    let want = thrust_n * period_s / max_thrust_n + remainder_s;
    let on = ((want / t_min).round() * t_min).clamp(0.0, period_s);
    (on, want - on)
}

/// The pieces of a period of `period_s` in which the thrusters `on` (on-time, index into
/// `thrusters`) fire centred pulses, into `burns` (emptied first): the first from the
/// period's start, the last without end. `on` is sorted, longest first.
pub(super) fn centred_pulses(
    on: &mut [(f64, usize)],
    (thrusters, cols): (&[Thruster], &[[f64; 6]]),
    period_s: f64,
    burns: &mut Vec<Burn>,
) {
    burns.clear();
    on.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mid = 0.5 * period_s;
    let piece = |active: &[(f64, usize)], until_s: f64| {
        let mut b = Burn {
            until_s,
            ..Burn::default()
        };
        for &(_, j) in active {
            let t = &thrusters[j];
            b.fire(&cols[j], t.max_thrust_n);
        }
        b
    };
    let mut from = 0.0;
    // Rising: thruster i starts at mid − t_i/2, after every longer one.
    for i in 0..on.len() {
        let start = mid - 0.5 * on[i].0;
        if start > from {
            burns.push(piece(&on[..i], start));
            from = start;
        }
    }
    // Falling: the shortest ends first.
    for i in (0..on.len()).rev() {
        let end = mid + 0.5 * on[i].0;
        if end > from {
            burns.push(piece(&on[..=i], end));
            from = end;
        }
    }
    burns.push(Burn {
        until_s: f64::INFINITY,
        ..Burn::default()
    });
}

/// Sets each burn's wheel torque for a period held `hold_s`: the wheels' `command` less the
/// burn's torque, each axis offset by the one constant that gives the period the wheel impulse
/// `hold_s · clamp(command − mean, min, max)` (`mean` the thrusters' mean torque), within
/// `[min, max]` (module docs). Returns the wheels' mean torque. `scratch` keeps the breakpoints.
pub(super) fn spread_wheel_torque(
    burns: &mut [Burn],
    command: &Vector3<f64>,
    mean: &Vector3<f64>,
    (min, max): (&Vector3<f64>, &Vector3<f64>),
    hold_s: f64,
    scratch: &mut Vec<f64>,
) -> Vector3<f64> {
    let clamp = |w: Vector3<f64>| w.zip_zip_map(min, max, |w, lo, hi| w.max(lo).min(hi));
    let target = clamp(command - mean);
    // One piece over the period (proportional thrust, or no pulse): its torque is the mean.
    if pieces_within(burns, hold_s) <= 1 {
        for b in burns.iter_mut() {
            b.wheel_b_nm = clamp(command - b.torque_b_nm);
        }
        return target;
    }
    for i in 0..3 {
        let (lo, hi) = (min[i], max[i]);
        let durations = || {
            let mut from = 0.0;
            burns.iter().map(move |b| {
                let end = b.until_s.min(hold_s);
                let d = (end - from).max(0.0);
                from = from.max(end);
                (d, command[i] - b.torque_b_nm[i])
            })
        };
        let total = |c: f64| -> f64 { durations().map(|(d, w)| d * (w + c).max(lo).min(hi)).sum() };
        // g(c) = Σ d_p clamp(w_p + c) is non-decreasing and linear between the breakpoints
        // lo − w_p, hi − w_p: find the segment holding the target impulse and solve on it.
        let want = target[i] * hold_s;
        scratch.clear();
        for (d, w) in durations() {
            if d > 0.0 {
                scratch.push(lo - w);
                scratch.push(hi - w);
            }
        }
        scratch.sort_by(f64::total_cmp);
        let c = match scratch.iter().position(|&c| total(c) >= want) {
            None => scratch.last().copied().unwrap_or(0.0),
            Some(0) => scratch[0],
            Some(k) => {
                let (c0, c1) = (scratch[k - 1], scratch[k]);
                let (g0, g1) = (total(c0), total(c1));
                if g1 > g0 {
                    c0 + (want - g0) / (g1 - g0) * (c1 - c0)
                } else {
                    c1
                }
            }
        };
        for b in burns.iter_mut() {
            b.wheel_b_nm[i] = (command[i] - b.torque_b_nm[i] + c).max(lo).min(hi);
        }
    }
    target
}

/// How many burns have some of their time within the period's first `hold_s`.
fn pieces_within(burns: &[Burn], hold_s: f64) -> usize {
    let mut from = 0.0;
    let mut n = 0;
    for b in burns {
        if from >= hold_s {
            break;
        }
        if b.until_s.min(hold_s) > from {
            n += 1;
        }
        from = b.until_s;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::{AllocationWeights, Allocator, default_layout};

    /// The layout's columns of `[B_F; B_τ]`, as the run's allocator holds them.
    fn columns(t: &[Thruster]) -> Vec<[f64; 6]> {
        Allocator::new(t, &AllocationWeights::default())
            .expect("the default layout")
            .wrench_columns()
            .to_vec()
    }

    #[test]
    fn remainders_keep_the_impulse_of_a_small_steady_demand() {
        // 3 mN of a 1 N thruster over 0.5 s periods is 1.5 ms a period: 0 or 20 ms each, one
        // pulse in 13.3 periods on average; over 400 periods the on-time is the demanded 0.6 s
        // to within one quantum, and the remainder never exceeds half of one.
        let (mut r, mut on) = (0.0, 0.0);
        for _ in 0..400 {
            let (t, next) = on_time(0.003, 1.0, 0.5, 0.02, r);
            assert!(t == 0.0 || (t - 0.02).abs() < 1e-15);
            assert!(next.abs() <= 0.01 + 1e-15);
            (on, r) = (on + t, next);
        }
        assert!((on - 0.6).abs() <= 0.02, "{on}");
        // Failed thrusters fire nothing and carry nothing.
        assert_eq!(on_time(0.5, 0.0, 0.5, 0.02, 0.004), (0.0, 0.0));
    }

    #[test]
    fn centred_pulses_nest_about_the_middle_of_the_period() {
        let t = default_layout();
        let mut burns = Vec::new();
        let mut on = vec![(0.1, 0), (0.3, 1), (0.1, 2)];
        centred_pulses(&mut on, (&t, &columns(&t)), 0.5, &mut burns);
        let ends: Vec<f64> = burns.iter().map(|b| b.until_s).collect();
        assert_eq!(ends, vec![0.1, 0.2, 0.3, 0.4, f64::INFINITY]);
        let thrust: Vec<f64> = burns.iter().map(|b| b.thrust_n).collect();
        assert_eq!(thrust, vec![0.0, 1.0, 3.0, 1.0, 0.0]);
        // The impulse is the on-times' and its first moment is at the period's middle.
        let (mut from, mut impulse, mut moment) = (0.0, 0.0, 0.0);
        for b in &burns {
            let end = b.until_s.min(0.5);
            impulse += b.thrust_n * (end - from);
            moment += b.thrust_n * (end * end - from * from) / 2.0;
            from = end;
        }
        assert!((impulse - 0.5).abs() < 1e-15);
        assert!((moment / impulse - 0.25).abs() < 1e-15);
    }

    #[test]
    fn the_wheels_cancel_each_pulse_within_their_limit_and_keep_the_period_impulse() {
        let t = default_layout();
        let mut burns = Vec::new();
        // One thruster alone for 0.1 s: its torque is beyond the wheels' 0.1 N·m.
        let mut on = vec![(0.1, 0)];
        centred_pulses(&mut on, (&t, &columns(&t)), 0.5, &mut burns);
        let tau = burns[1].torque_b_nm;
        assert!(tau.amax() > 0.1, "{tau:?}");
        let command = Vector3::new(0.01, -0.02, 0.0);
        let mean = tau * (0.1 / 0.5);
        let (lo, hi) = (Vector3::repeat(-0.1), Vector3::repeat(0.1));
        let mut scratch = Vec::new();
        let w = spread_wheel_torque(&mut burns, &command, &mean, (&lo, &hi), 0.5, &mut scratch);
        let expected = (command - mean).map(|x| x.clamp(-0.1, 0.1));
        assert!((w - expected).amax() < 1e-15);
        let mut from = 0.0;
        let mut impulse = Vector3::zeros();
        for b in &burns {
            let end = b.until_s.min(0.5);
            impulse += b.wheel_b_nm * (end - from);
            assert!(b.wheel_b_nm.amax() <= 0.1 + 1e-15);
            from = end;
        }
        assert!((impulse - expected * 0.5).amax() < 1e-15, "{impulse:?}");
        // Where the wheel is not at its limit the body feels the command plus one offset: the
        // same in the pieces before and after the pulse.
        let before = burns[0].wheel_b_nm + burns[0].torque_b_nm;
        let after = burns[2].wheel_b_nm + burns[2].torque_b_nm;
        assert!((before - after).amax() < 1e-15);
    }
}
