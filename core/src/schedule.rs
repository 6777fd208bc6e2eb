//! A pointing timeline over several targets (the timeline problem of DESIGN.md): which windows
//! to fly, each whole and one after another, so that the priority-weighted observed time is
//! largest; and the check of a hand-written (Manual) timeline.
//!
//! **Units.** Times in seconds on one time axis common to every window; targets by index. A
//! [`Window`] is an interval in which one target can be pointed at (a ground site's pass, say);
//! a [`Slot`] is one entry of a timeline. The caller gives the value `w_i` of each window
//! (`priority_i · (end_i − start_i)` for the priority-weighted observed time) and the slew time
//! between two windows, which may depend on the pair (the targets, or the geometry at the end of
//! one window and the start of the other).
//!
//! **The problem.** Windows `W = {(target_i, start_i, end_i, priority_i)}`; choose a chain
//!
//! ```text
//! maximise  Σ_chain w_i   subject to   end_j + slew(j → i) ≤ start_i   for consecutive j, i
//! ```
//!
//! **Exact optimum.** Sort the windows by end (ties by start, then by index, for determinism):
//!
//! ```text
//! best(i) = w_i + max(0, max { best(j) : j before i, end_j + slew(j, i) ≤ start_i })
//! ```
//!
//! The answer is the chain that ends at argmax best, followed back through the maximising `j`s
//! (the first in sort order on ties): O(W²) slew evaluations, O(W) memory. It is exact with
//! pair-dependent slews because a chain is increasing in time (`end_j ≤ start_i − slew < end_i`),
//! so it is increasing in the sort order and only its consecutive pairs constrain it: whether
//! `i` may follow a chain ending at `j` depends on `j` and `i` alone, and the best chain ending at
//! `j` does not depend on what follows `j`. So the best chain ending at `i` is `i` alone or `i`
//! after the best chain ending at some compatible `j`, which is the recurrence.
//!
//! **Limits.** Windows are used whole: cutting a window short to reach a later one is not
//! considered. The slew time is a function of the pair only, not of the longer history. Never
//! chosen: a window whose value is not finite and > 0 (a window of value 0 adds nothing), whose
//! times are not finite, or with `end ≤ start`. A NaN slew makes the pair incompatible; a
//! negative slew counts as 0 (chosen windows never overlap). [`check_manual`] compares times to
//! 1e-9 s.

use std::cmp::Ordering;

/// The tolerance of [`check_manual`]'s comparisons of times \[s\].
const TOLERANCE_S: f64 = 1e-9;

/// One interval in which one target can be pointed at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// The target's index.
    pub target: usize,
    /// The window opens \[s\].
    pub start_s: f64,
    /// The window closes \[s\].
    pub end_s: f64,
}

/// One entry of a timeline: a target pointed at over [from_s, to_s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slot {
    /// The target's index.
    pub target: usize,
    /// The pointing starts \[s\].
    pub from_s: f64,
    /// The pointing ends \[s\].
    pub to_s: f64,
}

impl Slot {
    /// The entry that uses window `w` whole.
    pub fn of(w: &Window) -> Slot {
        Slot {
            target: w.target,
            from_s: w.start_s,
            to_s: w.end_s,
        }
    }
}

/// The optimum: indices into `windows` of the chosen windows, in time order, and its value.
///
/// `weight` is a window's value `w_i`; `slew_s(a, b)` the slew time from the end of `a` to the
/// start of `b`. See the module documentation for the recurrence and what is never chosen.
pub fn best_timeline(
    windows: &[Window],
    weight: impl Fn(&Window) -> f64,
    slew_s: impl Fn(&Window, &Window) -> f64,
) -> (Vec<usize>, f64) {
    // The windows that may be chosen, with their values, in the order of the recurrence.
    let mut order: Vec<(usize, f64)> = windows
        .iter()
        .enumerate()
        .filter(|(_, w)| w.start_s.is_finite() && w.end_s.is_finite() && w.start_s < w.end_s)
        .map(|(i, w)| (i, weight(w)))
        .filter(|&(_, v)| v.is_finite() && v > 0.0)
        .collect();
    order.sort_by(|&(a, _), &(b, _)| {
        let (wa, wb) = (&windows[a], &windows[b]);
        wa.end_s
            .total_cmp(&wb.end_s)
            .then(wa.start_s.total_cmp(&wb.start_s))
            .then(a.cmp(&b))
    });
    let fits = |a: &Window, b: &Window| {
        let s = slew_s(a, b);
        !s.is_nan() && a.end_s + s.max(0.0) <= b.start_s
    };
    // best[k] and the position in `order` of the window before it in that chain.
    let mut best: Vec<f64> = Vec::with_capacity(order.len());
    let mut before: Vec<Option<usize>> = Vec::with_capacity(order.len());
    for (k, &(i, v)) in order.iter().enumerate() {
        let (mut base, mut from) = (0.0, None);
        for (m, &(j, _)) in order[..k].iter().enumerate() {
            if best[m] > base && fits(&windows[j], &windows[i]) {
                (base, from) = (best[m], Some(m));
            }
        }
        best.push(base + v);
        before.push(from);
    }
    let (mut value, mut last) = (0.0, None);
    for (k, &b) in best.iter().enumerate() {
        if b > value {
            (value, last) = (b, Some(k));
        }
    }
    let mut chain = Vec::new();
    while let Some(k) = last {
        chain.push(order[k].0);
        last = before[k];
    }
    chain.reverse();
    (chain, value)
}

/// Why an entry of a hand-written (Manual) timeline cannot be flown.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Violation {
    /// The entry is not inside any window of its target (from_s ≥ start and to_s ≤ end of one
    /// window, to 1e-9 s).
    OutsideWindows,
    /// It starts before the previous entry ends (entries must be in time order, from_s < to_s).
    Overlaps {
        /// The index of the previous entry.
        previous: usize,
    },
    /// The gap after the previous entry is shorter than the slew between them.
    SlewDoesNotFit {
        /// The index of the previous entry.
        previous: usize,
        /// The slew time from the previous entry to this one \[s\].
        needed_s: f64,
        /// The gap between them \[s\].
        available_s: f64,
    },
    /// from_s ≥ to_s.
    Empty,
}

/// Every violation of `entries` (in the order given), as (entry index, violation); empty when
/// the timeline can be flown.
///
/// An empty entry (or one with a NaN time) is reported as [`Violation::Empty`] alone and is
/// not the previous entry of the next one. Any other entry may be reported outside the windows
/// and then, against the previous non-empty entry, as overlapping it or too close for the
/// slew (a NaN slew never fits). `slew_s(a, b)` is the slew time from the end of `a` to the
/// start of `b`.
pub fn check_manual(
    entries: &[Slot],
    windows: &[Window],
    slew_s: impl Fn(&Slot, &Slot) -> f64,
) -> Vec<(usize, Violation)> {
    let mut found = Vec::new();
    let mut previous: Option<usize> = None;
    for (k, e) in entries.iter().enumerate() {
        if e.from_s.partial_cmp(&e.to_s) != Some(Ordering::Less) {
            found.push((k, Violation::Empty));
            continue;
        }
        let inside = windows.iter().any(|w| {
            w.target == e.target
                && e.from_s >= w.start_s - TOLERANCE_S
                && e.to_s <= w.end_s + TOLERANCE_S
        });
        if !inside {
            found.push((k, Violation::OutsideWindows));
        }
        if let Some(p) = previous {
            let available_s = e.from_s - entries[p].to_s;
            let needed_s = slew_s(&entries[p], e);
            let fits = available_s + TOLERANCE_S >= needed_s;
            if available_s < -TOLERANCE_S {
                found.push((k, Violation::Overlaps { previous: p }));
            } else if !fits {
                let v = Violation::SlewDoesNotFit {
                    previous: p,
                    needed_s,
                    available_s,
                };
                found.push((k, v));
            }
        }
        previous = Some(k);
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// A random problem: windows, their values and an asymmetric slew matrix over windows or
    /// targets.
    struct Case {
        windows: Vec<Window>,
        value: Vec<f64>,
        slew: Vec<Vec<f64>>,
        by_target: bool,
    }

    impl Case {
        fn random(rng: &mut Rng, by_target: bool) -> Case {
            let targets = 2 + (rng.uniform() * 3.0) as usize;
            let n = 1 + (rng.uniform() * 8.0) as usize;
            let windows: Vec<Window> = (0..n)
                .map(|_| {
                    let start_s = rng.uniform() * 2000.0;
                    let target = (rng.uniform() * targets as f64) as usize;
                    Window {
                        target,
                        start_s,
                        end_s: start_s + 50.0 + rng.uniform() * 550.0,
                    }
                })
                .collect();
            let value = windows
                .iter()
                .map(|w| (0.1 + rng.uniform() * 9.9) * (w.end_s - w.start_s))
                .collect();
            let m = if by_target { targets } else { n };
            let slew = (0..m)
                .map(|_| (0..m).map(|_| rng.uniform() * 300.0).collect())
                .collect();
            Case {
                windows,
                value,
                slew,
                by_target,
            }
        }
        /// The index of `w` (the random starts are distinct).
        fn index(&self, w: &Window) -> usize {
            self.windows.iter().position(|x| x == w).unwrap()
        }
        fn weight(&self, w: &Window) -> f64 {
            self.value[self.index(w)]
        }
        fn slew_s(&self, a: &Window, b: &Window) -> f64 {
            match self.by_target {
                true => self.slew[a.target][b.target],
                false => self.slew[self.index(a)][self.index(b)],
            }
        }
        fn fits(&self, a: usize, b: usize) -> bool {
            let (wa, wb) = (&self.windows[a], &self.windows[b]);
            wa.end_s + self.slew_s(wa, wb) <= wb.start_s
        }
        /// Sorts `set` by start; whether every consecutive pair is compatible.
        fn feasible(&self, set: &mut [usize]) -> bool {
            set.sort_by(|&a, &b| self.windows[a].start_s.total_cmp(&self.windows[b].start_s));
            set.windows(2).all(|p| self.fits(p[0], p[1]))
        }
        fn total(&self, set: &[usize]) -> f64 {
            set.iter().fold(0.0, |s, &i| s + self.value[i])
        }
        fn brute_force(&self) -> f64 {
            let n = self.windows.len();
            (0..1u32 << n)
                .map(|mask| {
                    let mut set: Vec<usize> = (0..n).filter(|i| mask >> i & 1 == 1).collect();
                    if self.feasible(&mut set) {
                        self.total(&set)
                    } else {
                        0.0
                    }
                })
                .fold(0.0, f64::max)
        }
        /// Heaviest first, each kept if the set stays feasible.
        fn greedy(&self) -> f64 {
            let mut by_value: Vec<usize> = (0..self.windows.len()).collect();
            by_value.sort_by(|&a, &b| self.value[b].total_cmp(&self.value[a]));
            let mut chosen: Vec<usize> = Vec::new();
            for i in by_value {
                let mut trial = [chosen.clone(), vec![i]].concat();
                if self.feasible(&mut trial) {
                    chosen = trial;
                }
            }
            self.total(&chosen)
        }
    }

    #[test]
    fn equals_brute_force_on_random_problems() {
        let mut rng = Rng::new(20240611);
        let mut greedy_worse = 0;
        for case in 0..50 {
            let c = Case::random(&mut rng, case % 2 == 0);
            let (chain, value) = best_timeline(&c.windows, |w| c.weight(w), |a, b| c.slew_s(a, b));
            let optimum = c.brute_force();
            assert!(
                (value - optimum).abs() <= 1e-9 * optimum,
                "case {case}: {value} ≠ {optimum}"
            );
            assert!(
                chain.windows(2).all(|p| c.fits(p[0], p[1])),
                "case {case}: {chain:?}"
            );
            assert!(
                (c.total(&chain) - value).abs() <= 1e-9 * value,
                "case {case}"
            );
            if c.greedy() < optimum * (1.0 - 1e-9) {
                greedy_worse += 1;
            }
        }
        // Greedy-by-weight falls short of the optimum in some of these cases (4 of the 50), so
        // it would fail the first assertion: the cases can tell an optimum from a heuristic.
        assert!(greedy_worse > 0);
    }

    fn w(target: usize, start_s: f64, end_s: f64) -> Window {
        Window {
            target,
            start_s,
            end_s,
        }
    }
    fn length(w: &Window) -> f64 {
        w.end_s - w.start_s
    }
    fn no_slew(_: &Window, _: &Window) -> f64 {
        0.0
    }

    #[test]
    fn hand_made_cases() {
        assert_eq!(best_timeline(&[], length, no_slew), (vec![], 0.0));
        // Two overlapping windows: the heavier wins.
        let two = [w(0, 0.0, 100.0), w(1, 50.0, 200.0)];
        assert_eq!(best_timeline(&two, length, no_slew), (vec![1], 150.0));
        // A slew of 50 s between different targets leaves no time to reach the middle one.
        let three = [w(0, 0.0, 100.0), w(1, 110.0, 200.0), w(0, 300.0, 400.0)];
        let across = |a: &Window, b: &Window| if a.target == b.target { 0.0 } else { 50.0 };
        assert_eq!(
            best_timeline(&three, length, no_slew),
            (vec![0, 1, 2], 290.0)
        );
        assert_eq!(best_timeline(&three, length, across), (vec![0, 2], 200.0));
        // NaN slews are incompatible; weights ≤ 0 or NaN are never chosen.
        assert_eq!(
            best_timeline(&three, length, |_, _| f64::NAN),
            (vec![0], 100.0)
        );
        for bad in [0.0, -1.0, f64::NAN] {
            assert_eq!(best_timeline(&three, |_| bad, no_slew), (vec![], 0.0));
        }
        // Equal values: the window that ends first, then the lower index, whatever the order.
        let (a, b) = (w(0, 0.0, 100.0), w(1, 50.0, 150.0));
        assert_eq!(best_timeline(&[a, b], length, no_slew), (vec![0], 100.0));
        assert_eq!(best_timeline(&[b, a], length, no_slew), (vec![1], 100.0));
        assert_eq!(best_timeline(&[b, a, a], length, no_slew), (vec![1], 100.0));
    }

    /// T0 [0, 100], T1 [120, 400], T0 [420, 600]; 50 s to slew between targets.
    fn manual(entries: &[Slot]) -> Vec<(usize, Violation)> {
        let windows = [w(0, 0.0, 100.0), w(1, 120.0, 400.0), w(0, 420.0, 600.0)];
        let across = |a: &Slot, b: &Slot| if a.target == b.target { 0.0 } else { 50.0 };
        check_manual(entries, &windows, across)
    }
    fn s(target: usize, from_s: f64, to_s: f64) -> Slot {
        Slot {
            target,
            from_s,
            to_s,
        }
    }

    #[test]
    fn a_valid_timeline_has_no_violations() {
        assert!(manual(&[s(0, -5e-10, 50.0), s(1, 150.0, 300.0), s(0, 500.0, 600.0)]).is_empty());
        let whole = [Slot::of(&w(1, 120.0, 400.0)), s(1, 400.0, 400.0 + 5e-10)];
        assert!(manual(&whole).is_empty());
    }

    #[test]
    fn outside_windows() {
        assert_eq!(manual(&[s(1, 0.0, 50.0)]), [(0, Violation::OutsideWindows)]);
        assert_eq!(
            manual(&[s(0, 90.0, 150.0)]),
            [(0, Violation::OutsideWindows)]
        );
    }

    #[test]
    fn overlaps() {
        let out_of_order = [s(1, 300.0, 400.0), s(1, 200.0, 250.0)];
        assert_eq!(
            manual(&out_of_order),
            [(1, Violation::Overlaps { previous: 0 })]
        );
    }

    #[test]
    fn slew_does_not_fit() {
        let close = [s(0, 0.0, 100.0), s(1, 120.0, 300.0)];
        let v = Violation::SlewDoesNotFit {
            previous: 0,
            needed_s: 50.0,
            available_s: 20.0,
        };
        assert_eq!(manual(&close), [(1, v)]);
    }

    #[test]
    fn empty() {
        let entries = [s(0, 50.0, 50.0), s(0, 60.0, 40.0), s(0, f64::NAN, 40.0)];
        let all = [
            (0, Violation::Empty),
            (1, Violation::Empty),
            (2, Violation::Empty),
        ];
        assert_eq!(manual(&entries), all);
    }
}
