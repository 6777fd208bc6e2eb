//! Pulsed thrusters (DESIGN.md §9) against the proportional run they approximate.
//!
//! Truth: each period's pulse of `round((f T / F_max + r) / t_min) t_min` at full thrust, with
//! the remainder `r` carried, carries the proportional impulse `f T` to within
//! `F_max t_min / 2` and loses none on average; centred in its period it has the proportional
//! impulse's mean time too. So as `min_on_s` → 0 the pulsed run tends to the proportional one,
//! in position and in pointing.

use boresight_core::scenario::{Mission, Scenario, ThrusterPulse};
use boresight_core::sim::{SimRecord, Simulation};

fn run(min_on_s: Option<f64>) -> SimRecord {
    let mut m = Mission::patent_example();
    m.sim.duration_s = 1500.0;
    m.thrusters_pulse = min_on_s.map(|min_on_s| ThrusterPulse { min_on_s });
    Simulation::new(&Scenario::new(m).unwrap()).run().unwrap()
}

/// The largest position \[m\] and pointing \[arcsec\] differences between two runs, the
/// pointing from `from_s` on.
fn difference(a: &SimRecord, b: &SimRecord, from_s: f64) -> (f64, f64) {
    let (mut dr, mut dp) = (0.0f64, 0.0f64);
    for (sa, sb) in a.series.iter().zip(&b.series) {
        for (x, y) in sa.iter().zip(sb) {
            dr = dr.max((x.r_h_m - y.r_h_m).norm());
            if x.t_s >= from_s {
                dp = dp.max((x.pointing_error_arcsec - y.pointing_error_arcsec).abs());
            }
        }
    }
    (dr, dp)
}

#[test]
fn pulses_tend_to_proportional_thrust_as_the_minimum_on_time_shrinks() {
    let proportional = run(None);
    // Pointing from 300 s on: the first minutes turn each satellite from its initial attitude
    // at the torque limit, where any difference is amplified (and shrinks with t_min too).
    let table: Vec<(f64, (f64, f64))> = [0.02, 0.005, 0.001, 0.0002]
        .iter()
        .map(|&t| (t, difference(&run(Some(t)), &proportional, 300.0)))
        .collect();
    eprintln!("min_on_s | max position difference [m] | max pointing difference [arcsec]");
    for (t, (dr, dp)) in &table {
        eprintln!("{t} | {dr:.3e} | {dp:.3e}");
    }
    // Each finer quantum brings both closer, and the finest is close in both.
    for w in table.windows(2) {
        let ((_, a), (_, b)) = (w[0], w[1]);
        assert!(b.0 < a.0 && b.1 < a.1, "{table:?}");
    }
    let (_, finest) = table[3];
    assert!(finest.0 < 1e-4 && finest.1 < 1.0, "{table:?}");
}

#[test]
fn each_pulse_is_a_whole_number_of_minimum_on_times_and_counted() {
    let t_min = 0.02;
    let rec = run(Some(t_min));
    let period = Mission::patent_example().sim.control_dt_s;
    for (s, thrusts) in rec.summaries.iter().zip(&rec.thrusts) {
        // The recorded thrusts are each period's mean, F_max t_on / T with t_on = k t_min.
        for f in &thrusts.values_n {
            let quanta = f * period / t_min;
            assert!((quanta - quanta.round()).abs() < 1e-9, "{f}");
        }
        assert_eq!(s.pulses.len(), 12);
        let fired: u64 = s.pulses.iter().map(|p| p.pulses).sum();
        assert!(fired > 0, "{:?}", s.pulses);
        for p in &s.pulses {
            let quanta = p.on_time_s / t_min;
            assert!(
                (quanta - quanta.round()).abs() < 1e-6 * quanta.max(1.0),
                "{p:?}"
            );
            assert!(
                p.on_time_s >= p.pulses as f64 * t_min * (1.0 - 1e-12),
                "{p:?}"
            );
        }
        // Propellant is the impulse over the exhaust speed: Σ on-time × 1 N / (I_sp g0).
        let on: f64 = s.pulses.iter().map(|p| p.on_time_s).sum();
        let expected = on * 1.0 / (220.0 * boresight_core::allocation::G0_M_S2);
        assert!(
            (s.propellant_kg - expected).abs() < 1e-9 * expected,
            "{} {expected}",
            s.propellant_kg
        );
    }
}
