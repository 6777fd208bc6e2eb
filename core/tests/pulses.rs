//! Pulsed thrusters (DESIGN.md §9) against the proportional run they approximate.
//!
//! Truth: each period's pulse of `round(f T / F_max / t_min) t_min` at full thrust carries the
//! proportional impulse `f T` to within `F_max t_min / 2`, so as `min_on_s` → 0 the pulsed run
//! tends to the proportional one, until what is left is that a pulse fires from the start of
//! its period rather than spread over it.

use boresight_core::scenario::{Mission, Scenario, ThrusterPulse};
use boresight_core::sim::{SimRecord, Simulation};

fn run(min_on_s: Option<f64>) -> SimRecord {
    let mut m = Mission::patent_example();
    m.sim.duration_s = 1500.0;
    m.thrusters_pulse = min_on_s.map(|min_on_s| ThrusterPulse { min_on_s });
    Simulation::new(&Scenario::new(m).unwrap()).run().unwrap()
}

/// The largest position \[m\] and pointing \[arcsec\] differences between two runs.
fn difference(a: &SimRecord, b: &SimRecord) -> (f64, f64) {
    let (mut dr, mut dp) = (0.0f64, 0.0f64);
    for (sa, sb) in a.series.iter().zip(&b.series) {
        for (x, y) in sa.iter().zip(sb) {
            dr = dr.max((x.r_h_m - y.r_h_m).norm());
            dp = dp.max((x.pointing_error_arcsec - y.pointing_error_arcsec).abs());
        }
    }
    (dr, dp)
}

#[test]
fn pulses_tend_to_proportional_thrust_as_the_minimum_on_time_shrinks() {
    let proportional = run(None);
    let coarse = difference(&run(Some(0.02)), &proportional);
    let fine = difference(&run(Some(0.001)), &proportional);
    let finest = difference(&run(Some(0.0002)), &proportional);
    // Measured (release and debug alike): 0.19 m and 1.2e3 arcsec at 20 ms, 8e-3 m and
    // 1.0e2 arcsec at 1 ms, 4.7e-3 m and 19 arcsec at 0.2 ms.
    assert!(fine.0 < coarse.0 / 10.0, "{coarse:?} → {fine:?}");
    assert!(fine.1 < coarse.1 / 5.0, "{coarse:?} → {fine:?}");
    assert!(finest.1 < fine.1 / 3.0, "{fine:?} → {finest:?}");
    assert!(finest.0 <= fine.0, "{fine:?} → {finest:?}");
    assert!(finest.0 < 1e-2, "{finest:?}");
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
