//! An independent truth for relative-orbit tests: the chief and a satellite integrated
//! separately in the Earth-centred inertial frame N (point mass, optional J2 about N's z axis,
//! optional exponential-atmosphere drag) with an adaptive Dormand–Prince 8(5,3) (DOP853), then
//! differenced in the chief's LVLH frame H.
//!
//! Nothing here uses the engine's code: the forces, the integrator and the frame are written
//! from their textbook definitions so that the engine's relative dynamics can be checked
//! against them.
//!
//! Frame H: ŷ = r̂ (radial out), ẑ = ĥ = (r × v)/|r × v| (orbit normal), x̂ = ŷ × ẑ (against
//! the velocity). Its rate relative to N, in H components, is ω = [0, (r/h)(a_p·ĥ), h/r²] with
//! h = |r × v| and a_p the chief's perturbing acceleration.

#![allow(dead_code, clippy::excessive_precision)]

use nalgebra::{Matrix3, Vector3};

/// Earth's gravitational parameter, m³/s².
pub const MU: f64 = 3.986004418e14;
/// Earth's second zonal harmonic.
pub const J2: f64 = 1.08262668e-3;
/// Earth's equatorial radius, m.
pub const R_E: f64 = 6378137.0;
/// Earth's rotation rate, rad/s (the default for [`Drag::earth_rate_rad_s`]).
pub const OMEGA_E: f64 = 7.292115e-5;

/// Exponential-atmosphere drag: ρ(h) = ρ₀ exp(−(h − h₀)/H), h = |r| − R_E, with the air
/// turning with the Earth at `earth_rate_rad_s` about N's z axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drag {
    pub rho0_kg_m3: f64,
    pub h0_m: f64,
    pub scale_height_m: f64,
    pub earth_rate_rad_s: f64,
    pub cd_area_over_mass_m2_kg: f64,
}

/// Which perturbations act besides the point mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Forces {
    pub j2: bool,
    pub drag: Option<Drag>,
}

impl Forces {
    /// Point mass only.
    pub const TWO_BODY: Forces = Forces {
        j2: false,
        drag: None,
    };
}

/// Acceleration in N: point mass + optional J2 about N's z axis + optional drag.
pub fn acceleration(r: &Vector3<f64>, v: &Vector3<f64>, f: &Forces) -> Vector3<f64> {
    let rn = r.norm();
    -MU / (rn * rn * rn) * r + perturbation(r, v, f)
}

/// The perturbing part only (J2 + drag).
pub fn perturbation(r: &Vector3<f64>, v: &Vector3<f64>, f: &Forces) -> Vector3<f64> {
    let mut a = Vector3::zeros();
    let rn = r.norm();
    if f.j2 {
        let r2 = rn * rn;
        let k = -1.5 * J2 * MU * R_E * R_E / (r2 * r2 * rn);
        let s = 5.0 * r.z * r.z / r2;
        a += k * Vector3::new(r.x * (1.0 - s), r.y * (1.0 - s), r.z * (3.0 - s));
    }
    if let Some(d) = &f.drag {
        let v_rel = v - Vector3::new(0.0, 0.0, d.earth_rate_rad_s).cross(r);
        let h = rn - R_E;
        let rho = d.rho0_kg_m3 * (-(h - d.h0_m) / d.scale_height_m).exp();
        a += -0.5 * rho * d.cd_area_over_mass_m2_kg * v_rel.norm() * v_rel;
    }
    a
}

// ---------------------------------------------------------------------------------------------
// DOP853 (Hairer, Nørsett & Wanner, "Solving ODEs I", 2nd ed., §II.10): 12 stages, 8th-order
// solution, error estimate blending the embedded 5th- and 3rd-order solutions.

// Tolerances. rtol 1e-13 with atol 1e-6 m lets each step err by ~1e-6 m (rtol·|r| ≈ 7e-7 m
// alone) and left 4e-6 m against Kepler after 6000 s; 3e-15 (just above the 10·uround that
// Hairer's code accepts) with these atols leaves ~1e-7 m, where velocity rounding sets the floor.
const RTOL: f64 = 3e-15;
/// Absolute tolerance on position components, m.
const ATOL_POS: f64 = 1e-9;
/// Absolute tolerance on velocity components, m/s (position's over a ~1000 s time scale).
const ATOL_VEL: f64 = 1e-12;

const C: [f64; 12] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510e+00,
    0.281649658092772603273242802490e+00,
    0.333333333333333333333333333333e+00,
    0.25e+00,
    0.307692307692307692307692307692e+00,
    0.651282051282051282051282051282e+00,
    0.6e+00,
    0.857142857142857142857142857142e+00,
    1.0,
];

/// The Runge–Kutta matrix, row i holding a_{i+1, j+1} (zero beyond the diagonal).
const A: [[f64; 12]; 12] = {
    let mut a = [[0.0; 12]; 12];
    a[1][0] = 5.26001519587677318785587544488e-2;
    a[2][0] = 1.97250569845378994544595329183e-2;
    a[2][1] = 5.91751709536136983633785987549e-2;
    a[3][0] = 2.95875854768068491816892993775e-2;
    a[3][2] = 8.87627564304205475450678981324e-2;
    a[4][0] = 2.41365134159266685502369798665e-1;
    a[4][2] = -8.84549479328286085344864962717e-1;
    a[4][3] = 9.24834003261792003115737966543e-1;
    a[5][0] = 3.7037037037037037037037037037e-2;
    a[5][3] = 1.70828608729473871279604482173e-1;
    a[5][4] = 1.25467687566822425016691814123e-1;
    a[6][0] = 3.7109375e-2;
    a[6][3] = 1.70252211019544039314978060272e-1;
    a[6][4] = 6.02165389804559606850219397283e-2;
    a[6][5] = -1.7578125e-2;
    a[7][0] = 3.70920001185047927108779319836e-2;
    a[7][3] = 1.70383925712239993810214054705e-1;
    a[7][4] = 1.07262030446373284651809199168e-1;
    a[7][5] = -1.53194377486244017527936158236e-2;
    a[7][6] = 8.27378916381402288758473766002e-3;
    a[8][0] = 6.24110958716075717114429577812e-1;
    a[8][3] = -3.36089262944694129406857109825e0;
    a[8][4] = -8.68219346841726006818189891453e-1;
    a[8][5] = 2.75920996994467083049415600797e1;
    a[8][6] = 2.01540675504778934086186788979e1;
    a[8][7] = -4.34898841810699588477366255144e1;
    a[9][0] = 4.77662536438264365890433908527e-1;
    a[9][3] = -2.48811461997166764192642586468e0;
    a[9][4] = -5.90290826836842996371446475743e-1;
    a[9][5] = 2.12300514481811942347288949897e1;
    a[9][6] = 1.52792336328824235832596922938e1;
    a[9][7] = -3.32882109689848629194453265587e1;
    a[9][8] = -2.03312017085086261358222928593e-2;
    a[10][0] = -9.3714243008598732571704021658e-1;
    a[10][3] = 5.18637242884406370830023853209e0;
    a[10][4] = 1.09143734899672957818500254654e0;
    a[10][5] = -8.14978701074692612513997267357e0;
    a[10][6] = -1.85200656599969598641566180701e1;
    a[10][7] = 2.27394870993505042818970056734e1;
    a[10][8] = 2.49360555267965238987089396762e0;
    a[10][9] = -3.0467644718982195003823669022e0;
    a[11][0] = 2.27331014751653820792359768449e0;
    a[11][3] = -1.05344954667372501984066689879e1;
    a[11][4] = -2.00087205822486249909675718444e0;
    a[11][5] = -1.79589318631187989172765950534e1;
    a[11][6] = 2.79488845294199600508499808837e1;
    a[11][7] = -2.85899827713502369474065508674e0;
    a[11][8] = -8.87285693353062954433549289258e0;
    a[11][9] = 1.23605671757943030647266201528e1;
    a[11][10] = 6.43392746015763530355970484046e-1;
    a
};

/// The 8th-order weights.
const B: [f64; 12] = [
    5.42937341165687622380535766363e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.45031289275240888144113950566e0,
    1.89151789931450038304281599044e0,
    -5.8012039600105847814672114227e0,
    3.1116436695781989440891606237e-1,
    -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1,
    4.47106157277725905176885569043e-2,
];

/// The 3rd-order embedded weights (stages 1, 9 and 12).
const BHH: [f64; 3] = [
    0.244094488188976377952755905512e+00,
    0.733846688281611857341361741547e+00,
    0.220588235294117647058823529412e-01,
];

/// B minus the 5th-order embedded weights.
const ER: [f64; 12] = [
    0.1312004499419488073250102996e-01,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e+01,
    -0.4957589496572501915214079952e+00,
    0.1664377182454986536961530415e+01,
    -0.3503288487499736816886487290e+00,
    0.3341791187130174790297318841e+00,
    0.8192320648511571246570742613e-01,
    -0.2235530786388629525884427845e-01,
];

type State = [f64; 6];

fn state_derivative(y: &State, f: &Forces) -> State {
    let r = Vector3::new(y[0], y[1], y[2]);
    let v = Vector3::new(y[3], y[4], y[5]);
    let a = acceleration(&r, &v, f);
    [v.x, v.y, v.z, a.x, a.y, a.z]
}

/// One DOP853 step of size h from y: the increment and the scaled error norm (≤ 1 to accept).
fn dop853_step(y: &State, h: f64, f: &Forces) -> (State, f64) {
    let mut k = [[0.0; 6]; 12];
    k[0] = state_derivative(y, f);
    for s in 1..12 {
        let mut ys = *y;
        for (i, yi) in ys.iter_mut().enumerate() {
            let mut acc = 0.0;
            for j in 0..s {
                acc += A[s][j] * k[j][i];
            }
            *yi += h * acc;
        }
        k[s] = state_derivative(&ys, f);
    }
    let mut dy = [0.0; 6];
    let (mut err3, mut err5) = (0.0, 0.0);
    for i in 0..6 {
        let mut inc = 0.0;
        let mut e5 = 0.0;
        for s in 0..12 {
            inc += B[s] * k[s][i];
            e5 += ER[s] * k[s][i];
        }
        let e3 = inc - BHH[0] * k[0][i] - BHH[1] * k[8][i] - BHH[2] * k[11][i];
        dy[i] = h * inc;
        let y_new = y[i] + dy[i];
        let atol = if i < 3 { ATOL_POS } else { ATOL_VEL };
        let sk = atol + RTOL * y[i].abs().max(y_new.abs());
        err3 += (e3 / sk) * (e3 / sk);
        err5 += (e5 / sk) * (e5 / sk);
    }
    let deno = if err5 + 0.01 * err3 > 0.0 {
        err5 + 0.01 * err3
    } else {
        1.0
    };
    let err = h.abs() * err5 / (6.0 * deno).sqrt();
    (dy, err)
}

/// Propagates (r0, v0) from t = 0 and returns the state at each of `times` (sorted, ≥ 0, s),
/// integrating with DOP853 (rtol 3e-15, atol 1e-9 m / 1e-12 m/s) and landing exactly on each
/// requested time.
pub fn propagate(
    r0: Vector3<f64>,
    v0: Vector3<f64>,
    times: &[f64],
    f: &Forces,
) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    assert!(
        times.iter().all(|t| t.is_finite() && *t >= 0.0),
        "times must be finite and ≥ 0"
    );
    assert!(
        times.windows(2).all(|w| w[0] <= w[1]),
        "times must be sorted"
    );
    let mut y: State = [r0.x, r0.y, r0.z, v0.x, v0.y, v0.z];
    let mut comp = [0.0_f64; 6];
    let mut t = 0.0_f64;
    // First guess: a hundredth of the time to sweep a radian; the controller adapts at once.
    let mut h_try = 0.01 * r0.norm() / v0.norm().max(1e-3);
    let mut out = Vec::with_capacity(times.len());
    for &t_target in times {
        while t < t_target {
            let remaining = t_target - t;
            // Shorten the step to land exactly on the target.
            let clipped = h_try >= remaining * (1.0 - 1e-12);
            let h = if clipped { remaining } else { h_try };
            let (dy, err) = dop853_step(&y, h, f);
            if !err.is_finite() {
                h_try = h * 0.1;
                continue;
            }
            let fac = (0.9 * err.powf(-1.0 / 8.0)).clamp(0.333, 6.0);
            if err <= 1.0 {
                // Compensated (Kahan) sum: a metre-sized increment to a 7e6 m coordinate
                // rounds by ~1e-9 m, which would otherwise pile up step after step.
                for i in 0..6 {
                    let d = dy[i] + comp[i];
                    let sum = y[i] + d;
                    comp[i] = d - (sum - y[i]);
                    y[i] = sum;
                }
                t = if clipped { t_target } else { t + h };
                let h_new = h * fac;
                h_try = if clipped { h_try.max(h_new) } else { h_new };
            } else {
                h_try = h * fac.min(1.0);
                assert!(h_try > 1e-9, "step size underflow at t = {t} s");
            }
        }
        out.push((
            Vector3::new(y[0], y[1], y[2]),
            Vector3::new(y[3], y[4], y[5]),
        ));
    }
    out
}

// ---------------------------------------------------------------------------------------------
// The chief's LVLH frame.

/// dcm_nh = [x̂ ŷ ẑ] (columns, N components) and the rate ω of H relative to N in H components.
fn lvlh_frame(
    chief: &(Vector3<f64>, Vector3<f64>),
    f_chief: &Forces,
) -> (Matrix3<f64>, Vector3<f64>) {
    let (r, v) = chief;
    let hv = r.cross(v);
    let h = hv.norm();
    let rn = r.norm();
    let y = r / rn;
    let z = hv / h;
    let x = y.cross(&z);
    let dcm_nh = Matrix3::from_columns(&[x, y, z]);
    let a_p = perturbation(r, v, f_chief);
    let omega = Vector3::new(0.0, rn / h * a_p.dot(&z), h / (rn * rn));
    (dcm_nh, omega)
}

/// The satellite relative to the chief in the chief's LVLH frame: (r_h, v_h), v_h the
/// derivative of r_h seen in the rotating frame.
pub fn lvlh_relative(
    chief: &(Vector3<f64>, Vector3<f64>),
    sat: &(Vector3<f64>, Vector3<f64>),
    f_chief: &Forces,
) -> (Vector3<f64>, Vector3<f64>) {
    let (dcm_nh, omega) = lvlh_frame(chief, f_chief);
    let r_h = dcm_nh.transpose() * (sat.0 - chief.0);
    let v_h = dcm_nh.transpose() * (sat.1 - chief.1) - omega.cross(&r_h);
    (r_h, v_h)
}

/// The inverse of [`lvlh_relative`]: the satellite's inertial state from the chief's and the
/// LVLH relative state.
pub fn from_lvlh(
    chief: &(Vector3<f64>, Vector3<f64>),
    r_h: &Vector3<f64>,
    v_h: &Vector3<f64>,
    f_chief: &Forces,
) -> (Vector3<f64>, Vector3<f64>) {
    let (dcm_nh, omega) = lvlh_frame(chief, f_chief);
    let r = chief.0 + dcm_nh * r_h;
    let v = chief.1 + dcm_nh * (v_h + omega.cross(r_h));
    (r, v)
}

/// The initial state of a circular orbit of radius a, inclination i, RAAN Ω and argument of
/// latitude u (radians): r = a r̂(u), v = sqrt(μ/a) (ĥ × r̂).
pub fn circular_chief(a: f64, inc: f64, raan: f64, u: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (so, co) = raan.sin_cos();
    let (su, cu) = u.sin_cos();
    let (si, ci) = inc.sin_cos();
    let y = Vector3::new(co * cu - so * su * ci, so * cu + co * su * ci, su * si);
    let z = Vector3::new(so * si, -co * si, ci);
    (a * y, (MU / a).sqrt() * z.cross(&y))
}
