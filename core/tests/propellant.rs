//! The propellant budget (DESIGN.md §9): a satellite that spends its propellant stops thrusting
//! at the instant its tank is dry, and its mass never falls below the dry mass.
//!
//! Truth: the Tsiolkovsky bookkeeping — the propellant burned is the impulse over the exhaust
//! speed, so once `propellant_kg` is spent the recorded propellant stays at it exactly and the
//! Δv stops growing; a satellite with enough propellant is untouched by the budget.

use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sim::{SimRecord, Simulation};

fn run(propellant_kg: Option<f64>) -> SimRecord {
    let mut m = Mission::patent_example();
    m.sim.duration_s = 1200.0;
    m.sim.output_interval_s = 0.5;
    // B carries a few grams: the manoeuvre spends more than that.
    m.satellites[1].propellant_kg = propellant_kg;
    Simulation::new(&Scenario::new(m).unwrap()).run().unwrap()
}

#[test]
fn a_dry_tank_stops_the_thrusters_where_it_runs_out() {
    let capacity = 0.01;
    let rec = run(Some(capacity));
    let full = run(None);
    let b = &rec.summaries[1];
    let dry_at = b.propellant_exhausted_s.expect("B runs dry");
    assert!(dry_at > 0.0 && dry_at < 1200.0, "{dry_at}");
    // Exactly the tank, to rounding, and never more.
    assert!(
        (b.propellant_kg - capacity).abs() < 1e-15,
        "{}",
        b.propellant_kg
    );
    let series = &rec.series[1];
    for s in series {
        assert!(s.propellant_kg <= capacity * (1.0 + 1e-12), "t = {}", s.t_s);
    }
    // From the period after it ran dry on, no thrust and no Δv.
    let after: Vec<_> = series.iter().filter(|s| s.t_s >= dry_at + 0.5).collect();
    assert!(!after.is_empty());
    let dv = after[0].delta_v_m_s;
    for (k, s) in series.iter().enumerate() {
        if s.t_s >= dry_at + 0.5 {
            assert_eq!(s.delta_v_m_s, dv, "t = {}", s.t_s);
            assert!(
                rec.thrusts[1].sample(k).iter().all(|&f| f == 0.0),
                "t = {}",
                s.t_s
            );
        }
    }
    // Before it ran dry B flew as with a full tank; the others never noticed.
    let before = series
        .iter()
        .zip(&full.series[1])
        .take_while(|(s, _)| s.t_s + 0.5 <= dry_at);
    for (s, f) in before {
        assert_eq!(s.r_h_m, f.r_h_m, "t = {}", s.t_s);
    }
    assert_eq!(rec.series[0], full.series[0]);
    assert!(full.summaries[1].propellant_exhausted_s.is_none());
    // The default tank (20 % of 100 kg) is far from empty.
    assert!(full.summaries[1].propellant_kg < 1.0);
}
