//! What the CCSDS ephemeris and attitude messages carry, as numbers (DESIGN.md §10): a
//! satellite's state and attitude in GCRF from the run's LVLH ones, the text a KVN value may
//! hold, and the Lagrange degree an output interval supports. The messages' text is written
//! by the app.
//!
//! **Frames.** `REF_FRAME = GCRF` is the simulation's inertial frame N (GCRS axes, DESIGN.md
//! §8). LVLH `H` is the chief's frame (`ŷ = r̂`, `ẑ = ĥ`, `x̂ = ŷ × ẑ`, [`crate::chief`]). A
//! satellite at `r_h` with velocity `v_h` seen in H is, in N,
//!
//! ```text
//! r_n = r_c + dcm_nh r_h,    v_n = v_c + dcm_nh (v_h + ω_hn_h × r_h)
//! ```
//!
//! and its attitude `q_bn = q_bh ⊗ q_hn`, so that `A(q_bn) = A(q_bh) dcm_hn` maps GCRF
//! components to body components (`REF_FRAME_A = GCRF`, `REF_FRAME_B = SC_BODY_1`; scalar
//! last, `q4 ≥ 0`).
//!
//! **Units.** Metres, seconds and radians here; the messages' kilometres are the writer's.
//!
//! **Limits.** The interpolation degree bounds the error of interpolating a circular orbit
//! of the chief's radius and mean motion ([`lagrange_degree`]); thrust and perturbations
//! bend the real path by far less than its curvature over an output interval.

use crate::attitude::Quat;
use crate::chief::Lvlh;
use nalgebra::Vector3;

/// The longest line a KVN message may hold (CCSDS 502.0-B-2 §7.4).
pub const KVN_LINE_MAX: usize = 254;

/// The keyword part `OBJECT_NAME = ` of the longest-keyed line a name is written on.
const LONGEST_KEY: usize = "OBJECT_NAME = ".len();

/// The interpolation error [`lagrange_degree`] keeps below \[m\]: a tenth of the 1 mm the
/// messages are meant to carry.
pub const INTERPOLATION_ERROR_M: f64 = 1e-4;

/// The highest Lagrange degree written (readers such as GMAT take no more).
pub const MAX_LAGRANGE_DEGREE: usize = 9;

/// A satellite's state in N: position \[m\] and velocity [m/s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GcrfState {
    /// Position, N \[m\].
    pub r_m: Vector3<f64>,
    /// Velocity, N [m/s].
    pub v_m_s: Vector3<f64>,
}

/// The state in N of a point at `r_h_m`, moving at `v_h_m_s` seen in H, with `lvlh` the frame
/// at that instant.
pub fn gcrf_state(lvlh: &Lvlh, r_h_m: &Vector3<f64>, v_h_m_s: &Vector3<f64>) -> GcrfState {
    let [dr, dv] = lvlh.to_inertial(r_h_m, v_h_m_s);
    GcrfState {
        r_m: lvlh.chief.r_n_m + dr,
        v_m_s: lvlh.chief.v_n_m_s + dv,
    }
}

/// The chief's own state in N.
pub fn chief_state(lvlh: &Lvlh) -> GcrfState {
    GcrfState {
        r_m: lvlh.chief.r_n_m,
        v_m_s: lvlh.chief.v_n_m_s,
    }
}

/// The attitude GCRF → body of a body at `q_bh` (LVLH → body), `q4 ≥ 0`.
pub fn q_bn(lvlh: &Lvlh, q_bh: &Quat) -> Quat {
    q_bh.compose(&lvlh.q_hn())
        .normalized()
        .with_positive_scalar()
}

/// Why `text` cannot be a KVN value (an `OBJECT_NAME` or `OBJECT_ID`), or `None` if it can:
/// KVN values are printable ASCII (space to `~`), not empty, without leading or trailing
/// blanks (a reader strips them), and short enough for the line to stay within
/// [`KVN_LINE_MAX`] characters.
pub fn kvn_value_problem(text: &str) -> Option<String> {
    if text.is_empty() {
        return Some("it is empty".into());
    }
    if let Some((i, c)) = text
        .chars()
        .enumerate()
        .find(|(_, c)| !(' '..='~').contains(c))
    {
        return Some(format!(
            "{c:?} (U+{:04X}) at character {} is not printable ASCII, the only characters KVN allows",
            c as u32,
            i + 1
        ));
    }
    if text.starts_with(' ') || text.ends_with(' ') {
        return Some("it starts or ends with a blank, which KVN readers strip".into());
    }
    let max = KVN_LINE_MAX - LONGEST_KEY;
    if text.len() > max {
        return Some(format!(
            "it has {} characters, more than the {max} a KVN line of at most {KVN_LINE_MAX} leaves for it",
            text.len()
        ));
    }
    None
}

/// `text` as a KVN value can carry it: each character KVN forbids (not printable ASCII)
/// replaced by `_`, leading and trailing blanks dropped, cut to the line's room; `_` for
/// nothing left.
pub fn kvn_text(text: &str) -> String {
    let ascii: String = text
        .chars()
        .map(|c| if (' '..='~').contains(&c) { c } else { '_' })
        .collect();
    let mut t: String = ascii
        .trim()
        .chars()
        .take(KVN_LINE_MAX - LONGEST_KEY)
        .collect();
    if t.is_empty() {
        t.push('_');
    }
    t
}

/// The lowest odd Lagrange degree (1 to [`MAX_LAGRANGE_DEGREE`], and below `samples`) at which
/// interpolating a circular orbit of radius `radius_m` and mean motion `n_rad_s`, sampled every
/// `interval_s`, errs by less than [`INTERPOLATION_ERROR_M`]; the highest allowed if none does.
///
/// The bound is the interpolation remainder `|f⁽ᵈ⁺¹⁾| / (d + 1)! · max |Π (t − t_k)|` with
/// `|f⁽ᵈ⁺¹⁾| ≤ r nᵈ⁺¹`, the `d + 1` nodes spaced `interval_s` around the interval interpolated
/// (the centred stencil readers use away from the ends).
pub fn lagrange_degree(interval_s: f64, radius_m: f64, n_rad_s: f64, samples: usize) -> usize {
    let highest = MAX_LAGRANGE_DEGREE.min(samples.saturating_sub(1)).max(1);
    let x = n_rad_s * interval_s;
    let mut degree = 1;
    while degree < highest {
        if radius_m * x.powi(degree as i32 + 1) * node_product(degree) <= INTERPOLATION_ERROR_M {
            break;
        }
        degree += 2;
    }
    degree.min(highest)
}

/// `max |Π (s − s_k)| / (d + 1)!` over `s` in the middle interval `[0, 1]` of the `d + 1` unit-
/// spaced nodes `s_k = k − (d − 1)/2` (odd `d`), sampled finely enough for its maximum.
fn node_product(degree: usize) -> f64 {
    let nodes: Vec<f64> = (0..=degree)
        .map(|k| k as f64 - (degree as f64 - 1.0) / 2.0)
        .collect();
    let factorial: f64 = (1..=degree + 1).map(|k| k as f64).product();
    (0..=200)
        .map(|i| {
            let s = i as f64 / 200.0;
            nodes.iter().map(|sk| (s - sk).abs()).product::<f64>()
        })
        .fold(0.0, f64::max)
        / factorial
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kvn_values_are_printable_ascii() {
        assert_eq!(kvn_value_problem("2027-001A"), None);
        assert_eq!(kvn_value_problem("MARS GLOBAL SURVEYOR"), None);
        let e = kvn_value_problem("Sat é").unwrap();
        assert!(e.contains("U+00E9") && e.contains("character 5"), "{e}");
        assert!(kvn_value_problem("a\tb").unwrap().contains("U+0009"));
        assert!(kvn_value_problem("").is_some());
        assert!(kvn_value_problem(" A").unwrap().contains("blank"));
        assert!(kvn_value_problem(&"x".repeat(241)).unwrap().contains("240"));
        assert_eq!(kvn_value_problem(&"x".repeat(240)), None);
        for t in [
            "Sat é",
            " Ωmega \"3\" ☄ ",
            "",
            "\t",
            &"y".repeat(300),
            "2027-001A",
        ] {
            let k = kvn_text(t);
            assert_eq!(kvn_value_problem(&k), None, "{t:?} → {k:?}");
        }
        assert_eq!(kvn_text("Sat é"), "Sat _");
        assert_eq!(kvn_text("2027-001A"), "2027-001A");
    }

    /// The remainder bound against interpolating the sine itself: the degree chosen meets the
    /// error, the degree below does not (so it is the lowest).
    #[test]
    fn lagrange_degree_meets_its_error_and_no_lower_one_does() {
        let (r, n) = (6_878_137.0, 1.1e-3);
        // The worst of the phases (the derivative of order d + 1 largest in the interval).
        let error = |d: usize, h: f64| {
            [0.0, std::f64::consts::FRAC_PI_2]
                .map(|phase| error_at(d, h, phase))
                .into_iter()
                .fold(0.0, f64::max)
        };
        fn error_at(d: usize, h: f64, phase: f64) -> f64 {
            let (r, n) = (6_878_137.0, 1.1e-3);
            let half = (d as f64 - 1.0) / 2.0;
            let t: Vec<f64> = (0..=d).map(|k| (k as f64 - half) * h).collect();
            (0..=100)
                .map(|i| {
                    let x = i as f64 / 100.0 * h;
                    let p: f64 = (0..=d)
                        .map(|j| {
                            let l: f64 = (0..=d)
                                .filter(|&m| m != j)
                                .map(|m| (x - t[m]) / (t[j] - t[m]))
                                .product();
                            l * r * (n * t[j] + phase).sin()
                        })
                        .sum();
                    (p - r * (n * x + phase).sin()).abs()
                })
                .fold(0.0, f64::max)
        }
        for h in [0.5, 1.0, 10.0, 60.0] {
            let d = lagrange_degree(h, r, n, 1000);
            assert!(error(d, h) <= INTERPOLATION_ERROR_M, "h {h}: degree {d}");
            if d > 1 {
                assert!(error(d - 2, h) > INTERPOLATION_ERROR_M, "h {h}: degree {d}");
            }
        }
        assert_eq!(lagrange_degree(1.0, r, n, 1000), 3);
        // Few samples cap the degree; a huge interval takes the highest.
        assert_eq!(lagrange_degree(60.0, r, n, 4), 3);
        assert_eq!(lagrange_degree(3600.0, r, n, 1000), MAX_LAGRANGE_DEGREE);
        assert_eq!(lagrange_degree(1.0, r, n, 1), 1);
    }
}
