//! The classical fourth-order Runge–Kutta step (DESIGN.md §3) over a fixed-size state, shared
//! by the chief and every satellite's truth so that the chief a satellite integrates beside its
//! own state is, operation for operation, the chief the scheduler integrates.
//!
//! `y = x + (h/6)(k1 + 2k2 + 2k3 + k4)`, `k1 = f(0, x)`, `k2 = f(1, x + k1 h/2)`,
//! `k3 = f(1, x + k2 h/2)`, `k4 = f(2, x + k3 h)`: the derivative is told its stage time as
//! `i·h/2` into the step. Units are the caller's. **Limits.** Fixed step, no error estimate.

use nalgebra::SVector;

/// One classical RK4 step of `h` from `x`; `f(i, x)` is the derivative at the stage time
/// `i·h/2` into the step (`i` = 0, 1, 2).
#[inline]
pub(crate) fn step<const N: usize>(
    x: &SVector<f64, N>,
    h: f64,
    f: impl Fn(usize, &SVector<f64, N>) -> SVector<f64, N>,
) -> SVector<f64, N> {
    let k1 = f(0, x);
    let k2 = f(1, &(x + k1 * (0.5 * h)));
    let k3 = f(1, &(x + k2 * (0.5 * h)));
    let k4 = f(2, &(x + k3 * h));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}
