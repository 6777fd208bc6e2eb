//! Progress and interruption of a batch run.
//!
//! * [`Progress`]: a bar on stderr (indicatif) showing the simulated time and an estimate of
//!   the time left, only when stderr is a terminal and `--quiet` is not given; otherwise it
//!   draws nothing. It is `Sync`, so Monte Carlo workers advance it from every thread.
//! * [`Interrupt`]: Ctrl-C (SIGINT) sets a flag that the simulation loops poll between steps,
//!   so a run stops cleanly at a step boundary and the files are written from what was
//!   simulated, marked incomplete. A second Ctrl-C exits at once with code 130.

use crate::run::Watch;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

/// A progress bar over `runs × ticks` simulation ticks, or nothing.
pub struct Progress {
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar when `show` and stderr is a terminal, over `runs` runs of `steps` simulation
    /// steps each (the ticks 0 to N of an N-step run of `dt_s` seconds: N + 1 steps).
    pub fn new(show: bool, runs: u64, steps: u64, dt_s: f64) -> Progress {
        if !show || !std::io::stderr().is_terminal() {
            return Progress { bar: None };
        }
        let total = runs.saturating_mul(steps).max(1);
        let ticks = steps.saturating_sub(1);
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        let per_run = steps.max(1);
        let style = ProgressStyle::with_template(
            "{spinner} {bar:30.cyan/blue} {percent:>3}%  {simulated}  {elapsed} elapsed, ~{eta} left",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .with_key(
            "simulated",
            move |s: &ProgressState, w: &mut dyn std::fmt::Write| {
                let pos = s.pos();
                let _ = if runs > 1 {
                    // Runs go in parallel: the runs' simulated time together.
                    write!(
                        w,
                        "{}/{runs} runs done, {:.0} of {:.0} s",
                        (pos / per_run).min(runs),
                        (pos - pos / per_run).min(runs * ticks) as f64 * dt_s,
                        (runs * ticks) as f64 * dt_s
                    )
                } else {
                    write!(
                        w,
                        "t = {:.0} s of {:.0} s",
                        pos.min(ticks) as f64 * dt_s,
                        ticks as f64 * dt_s
                    )
                };
            },
        )
        .progress_chars("█▉▊▋▌▍▎▏ ");
        bar.set_style(style);
        Progress { bar: Some(bar) }
    }

    /// Whether a bar is drawn.
    pub fn is_shown(&self) -> bool {
        self.bar.is_some()
    }

    /// Adds `ticks` simulated ticks.
    pub fn advance(&self, ticks: u64) {
        if let Some(b) = &self.bar {
            b.inc(ticks);
        }
    }

    /// Ends the bar's simulation phase: a spinner with `text` (e.g. "writing the report")
    /// turns until [`Progress::finish`].
    pub fn phase(&self, text: &str) {
        if let Some(b) = &self.bar {
            b.set_style(
                ProgressStyle::with_template("{spinner} {msg}  elapsed {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            b.set_message(text.to_string());
            b.enable_steady_tick(std::time::Duration::from_millis(120));
        }
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// The Ctrl-C flag.
#[derive(Clone, Copy)]
pub struct Interrupt {
    flag: &'static AtomicBool,
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

impl Interrupt {
    /// Installs the SIGINT handler (once per process; later calls share it).
    pub fn install() -> Interrupt {
        static INSTALLED: std::sync::Once = std::sync::Once::new();
        INSTALLED.call_once(|| {
            // If a handler cannot be installed, Ctrl-C keeps its default (immediate exit); the
            // run itself is unaffected.
            let _ = ctrlc::set_handler(|| {
                if INTERRUPTED.swap(true, Ordering::SeqCst) {
                    std::process::exit(130);
                }
            });
        });
        Interrupt { flag: &INTERRUPTED }
    }

    /// Whether Ctrl-C was pressed.
    pub fn is_set(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }
}

/// What a batch run reports to and asks of the terminal: the bar, and the Ctrl-C flag.
#[derive(Clone, Copy)]
pub struct BatchWatch<'a> {
    /// The bar.
    pub progress: &'a Progress,
    /// The Ctrl-C flag.
    pub interrupt: Interrupt,
}

impl Watch for BatchWatch<'_> {
    fn advance(&self, ticks: u64) {
        self.progress.advance(ticks);
    }

    fn should_stop(&self) -> bool {
        self.interrupt.is_set()
    }
}
