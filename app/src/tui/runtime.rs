//! The runtime: the terminal's events ([`Input`]), the effects carried out ([`Runtime`]: atomic
//! file writes, loading, the simulation and the export on their own threads, answered with
//! messages), the event loop ([`run_loop`]) and the workbench's start and end ([`run`]).
//!
//! **Units.** Times in seconds (the poll in milliseconds). **Limits.** On Unix, SIGTERM and
//! SIGHUP and a terminal that hangs up end the loop; unsaved edits then go to
//! [`recovery_path`].

use super::app::{App, Level};
use super::keys::key_message;
use super::layout::draw;
use super::msg::{Effect, Msg};
use super::update::update;
use super::worker;
use crate::mission;
use crate::report;
use ratatui::Terminal;
use ratatui::backend::Backend;
use ratatui::crossterm::event::{self, Event};
use std::collections::{HashSet, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::time::Duration;

/// How long the loop waits for a key before it looks at the workers again.
const POLL: Duration = Duration::from_millis(40);

/// A source of terminal events.
pub trait Input {
    /// The next event, or `None` if none came within `timeout`.
    fn next(&mut self, timeout: Duration) -> std::io::Result<Option<Event>>;
    /// Whether no event will ever come again (a script that ran out).
    fn is_closed(&self) -> bool {
        false
    }
}

/// The real terminal's events; closed once SIGTERM or SIGHUP arrives or the terminal hangs
/// up (an SSH session that drops, a terminal window closed).
pub struct TerminalInput {
    /// The signal that arrived (0 for none); set by the signal handlers, and to SIGHUP when
    /// the terminal is found hung up.
    signal: Arc<std::sync::atomic::AtomicUsize>,
}

impl TerminalInput {
    /// Reads the terminal and watches for SIGTERM and SIGHUP (on Unix).
    pub fn new() -> TerminalInput {
        let signal = Arc::new(std::sync::atomic::AtomicUsize::new(0));
        #[cfg(unix)]
        for s in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGHUP] {
            // Without a handler the signal keeps its default action: the process ends, and
            // the terminal is left as it is (the shell's `reset` repairs it).
            let _ = signal_hook::flag::register_usize(s, Arc::clone(&signal), s as usize);
        }
        TerminalInput { signal }
    }

    /// The signal that closed the input, if one did.
    pub fn signal(&self) -> Option<i32> {
        match self.signal.load(Ordering::Relaxed) {
            0 => None,
            s => Some(s as i32),
        }
    }
}

impl Default for TerminalInput {
    fn default() -> Self {
        TerminalInput::new()
    }
}

impl Input for TerminalInput {
    fn next(&mut self, timeout: Duration) -> std::io::Result<Option<Event>> {
        // Wait on stdin here, not in crossterm: its reader loops forever on a hung-up terminal
        // (end-of-file), where this wait reports the hang-up. crossterm then reads without
        // waiting, which also picks up a resize (SIGWINCH interrupts this wait).
        #[cfg(unix)]
        if wait_for_stdin(timeout)? {
            self.signal.store(SIGHUP as usize, Ordering::Relaxed);
            return Ok(None);
        }
        // On Unix the wait is done above.
        let timeout = if cfg!(unix) { Duration::ZERO } else { timeout };
        if event::poll(timeout)? {
            event::read().map(Some)
        } else {
            Ok(None)
        }
    }
    fn is_closed(&self) -> bool {
        self.signal().is_some()
    }
}

/// Waits up to `timeout` for stdin to be readable; returns whether the terminal hung up.
#[cfg(unix)]
fn wait_for_stdin(timeout: Duration) -> std::io::Result<bool> {
    use rustix::event::{PollFd, PollFlags, Timespec};
    use std::os::fd::AsFd;
    let stdin = std::io::stdin();
    let fd = stdin.as_fd();
    let mut fds = [PollFd::new(&fd, PollFlags::IN)];
    let wait = Timespec {
        tv_sec: timeout.as_secs() as _,
        tv_nsec: timeout.subsec_nanos() as _,
    };
    match rustix::event::poll(&mut fds, Some(&wait)) {
        // A signal (a resize, SIGTERM) ends the wait early; the caller looks again.
        Ok(_) | Err(rustix::io::Errno::INTR) => {}
        Err(e) => return Err(e.into()),
    }
    Ok(fds[0]
        .revents()
        .intersects(PollFlags::HUP | PollFlags::ERR | PollFlags::NVAL))
}

/// The hang-up signal's number, which a hung-up terminal is reported as.
const SIGHUP: i32 = 1;

/// Whether the terminal has hung up (always false off Unix).
fn hung_up() -> bool {
    #[cfg(unix)]
    return wait_for_stdin(Duration::ZERO).unwrap_or(false);
    #[cfg(not(unix))]
    false
}

/// Where unsaved edits go when a signal ends the workbench: `NAME.recovered.ron` beside the
/// opened file, or `boresight-recovered.ron` for the built-in example.
pub fn recovery_path(path: Option<&Path>) -> PathBuf {
    match path {
        Some(p) => p.with_extension("recovered.ron"),
        None => PathBuf::from("boresight-recovered.ron"),
    }
}

/// Events given in advance (for tests); closed once they are used up.
pub struct Scripted(pub VecDeque<Event>);

impl Input for Scripted {
    fn next(&mut self, _timeout: Duration) -> std::io::Result<Option<Event>> {
        Ok(self.0.pop_front())
    }
    fn is_closed(&self) -> bool {
        self.0.is_empty()
    }
}

/// Carries out effects and collects the workers' messages.
pub struct Runtime {
    tx: Sender<Msg>,
    rx: Receiver<Msg>,
    cancel: Option<Arc<AtomicBool>>,
    /// Files whose previous content this session already kept as `.bak`.
    backed_up: HashSet<PathBuf>,
}

impl Default for Runtime {
    fn default() -> Self {
        let (tx, rx) = mpsc::channel();
        Runtime {
            tx,
            rx,
            cancel: None,
            backed_up: HashSet::new(),
        }
    }
}

impl Runtime {
    /// Applies `msg` and every message its effects answer with at once.
    pub fn dispatch(&mut self, app: &mut App, msg: Msg) {
        let mut queue = VecDeque::from([msg]);
        while let Some(msg) = queue.pop_front() {
            if let Some(effect) = update(app, msg) {
                queue.extend(self.execute(app, effect));
            }
        }
    }

    /// Applies every message the workers have sent; returns whether there was one.
    pub fn drain(&mut self, app: &mut App) -> bool {
        let mut any = false;
        while let Ok(msg) = self.rx.try_recv() {
            self.dispatch(app, msg);
            any = true;
        }
        any
    }

    /// Waits up to `timeout` for a worker's message and applies it (for tests and scripts).
    pub fn wait(&mut self, app: &mut App, timeout: Duration) -> bool {
        match self.rx.recv_timeout(timeout) {
            Ok(msg) => {
                self.dispatch(app, msg);
                self.drain(app);
                true
            }
            Err(_) => false,
        }
    }

    /// Carries out `effect`; the messages it answers with at once (a worker answers later).
    fn execute(&mut self, app: &App, effect: Effect) -> Vec<Msg> {
        // A mission opened with unsaved edits kept from an earlier session: offer them.
        let recovery = match &effect {
            Effect::Open(path) => Some(recovery_path(Some(path))),
            _ => None,
        };
        let mut answers: Vec<Msg> = self.execute_one(app, effect).into_iter().collect();
        if let (Some(r), Some(Msg::Opened(Ok(_)))) = (recovery, answers.first())
            && r.is_file()
        {
            answers.push(Msg::RecoveryFound(r));
        }
        answers
    }

    fn execute_one(&mut self, app: &App, effect: Effect) -> Option<Msg> {
        match effect {
            Effect::Run { mission, label } => {
                let cancel = Arc::new(AtomicBool::new(false));
                self.cancel = Some(Arc::clone(&cancel));
                worker::spawn_run(*mission, label, self.tx.clone(), cancel);
                None
            }
            Effect::CancelRun => {
                if let Some(c) = &self.cancel {
                    c.store(true, Ordering::Relaxed);
                }
                None
            }
            Effect::Save {
                path,
                mission,
                origin,
                replace,
            } => {
                if !replace && path.exists() {
                    return Some(Msg::AskOverwrite(path));
                }
                let text = saved_text(&path, origin.as_deref(), &mission);
                Some(Msg::Saved(self.save(&path, &text, &mission)))
            }
            Effect::Open(path) => Some(Msg::Opened(
                mission::load(&path)
                    .map(|m| (Box::new(m), path))
                    .map_err(|e| format!("not opened: {e}")),
            )),
            Effect::Export { dir, anyway } => match &app.results.last {
                Some(results) => {
                    if !anyway
                        && let Some(other) = report::folder::other_mission(&dir, &results.label)
                    {
                        let fresh = report::folder::fresh(&dir);
                        return Some(Msg::ExportOccupied { dir, other, fresh });
                    }
                    worker::spawn_export(dir, results, self.tx.clone());
                    None
                }
                None => Some(Msg::Exported(Err("no results to export".into()))),
            },
            Effect::ReadRecovery(path) => Some(Msg::Recovered(
                mission::load(&path)
                    .map(|m| (Box::new(m), path))
                    .map_err(|e| e.to_string()),
            )),
            Effect::DeleteRecovery(path) => Some(Msg::RecoveryDeleted(
                std::fs::remove_file(&path)
                    .map(|()| path.clone())
                    .map_err(|e| format!("cannot delete {}: {e}", path.display())),
            )),
        }
    }

    /// Writes `text` to `path` atomically after checking that it reads back to `mission`. The
    /// first save over an existing file with other content keeps that content as `FILE.bak`.
    fn save(
        &mut self,
        path: &Path,
        text: &str,
        mission: &mission::Mission,
    ) -> Result<PathBuf, String> {
        match mission::parse(text, &path.display().to_string()) {
            Ok(m) if m == *mission => {}
            Ok(_) => return Err("the mission text does not read back to the same mission (please report it); nothing was written".into()),
            Err(e) => return Err(format!("the mission is not valid, nothing was written: {e}")),
        }
        if !self.backed_up.contains(path) {
            if let Ok(old) = std::fs::read(path)
                && old != text.as_bytes()
            {
                let mut bak = path.as_os_str().to_owned();
                bak.push(".bak");
                report::write_atomic(Path::new(&bak), &old).map_err(|e| {
                    format!(
                        "cannot keep the previous version as {}: {e}; nothing was written",
                        Path::new(&bak).display()
                    )
                })?;
            }
            self.backed_up.insert(path.to_path_buf());
        }
        report::write_atomic(path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(path.to_path_buf())
    }
}

/// The text a save writes: the mission as RON, keeping the text of the mission file at `path`
/// (a save over it), else of `origin` (a save under a new name; the built-in mission's text
/// without one) wherever nothing changed ([`mission::to_ron_preserving`]).
fn saved_text(path: &Path, origin: Option<&Path>, mission: &mission::Mission) -> String {
    let read = |p: &Path| std::fs::read_to_string(p).ok();
    let original = read(path)
        .filter(|text| mission::parse(text, "").is_ok())
        .or_else(|| origin.and_then(read))
        .unwrap_or_else(|| mission::builtin::TEXT.to_string());
    mission::to_ron_preserving(&original, mission)
}

/// The event loop: draw, wait for a key or a worker, update; until the app quits or `input`
/// closes. A frame is drawn only after something happened (a key, a resize, a worker's
/// message), so an idle workbench costs nothing.
pub fn run_loop<B: Backend, I: Input>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    input: &mut I,
    runtime: &mut Runtime,
) -> Result<(), String> {
    let mut dirty = true;
    loop {
        if dirty {
            terminal
                .draw(|frame| draw(app, frame))
                .map_err(|e| format!("cannot draw: {e}"))?;
        }
        if app.quit || input.is_closed() {
            return Ok(());
        }
        let event = input
            .next(POLL)
            .map_err(|e| format!("cannot read the terminal: {e}"))?;
        dirty = event.is_some();
        if let Some(Event::Key(key)) = event
            && let Some(msg) = key_message(app, key)
        {
            runtime.dispatch(app, msg);
        }
        dirty |= runtime.drain(app);
        // The selected satellite's budget, computed off the key path, when it arrives.
        dirty |= app.budget.poll();
    }
}

/// Opens the workbench on `path` (`None`: the built-in patent example) in this terminal.
pub fn run(path: Option<&Path>) -> Result<(), crate::failure::Failure> {
    use crate::failure::Failure;
    use std::io::IsTerminal;
    let mission = match path {
        Some(p) => mission::load(p).map_err(|e| Failure::input(format!("error: {e}")))?,
        None => mission::parse(mission::builtin::TEXT, mission::builtin::LABEL)
            .map_err(|e| Failure::other(format!("error: the built-in mission: {e}")))?,
    };
    if !std::io::stdin().is_terminal() || !std::io::stdout().is_terminal() {
        return Err(Failure::input(
            "error: the interactive workbench needs a terminal on stdin and stdout; for a headless run use\n  boresight --batch [MISSION] --out DIR\nor\n  boresight plan MISSION".to_string(),
        ));
    }
    let mut app = App::new(mission, path.map(Path::to_path_buf));
    let recovery = recovery_path(path);
    if recovery.is_file() {
        update(&mut app, Msg::RecoveryFound(recovery));
    }
    // The process's own hook (main's report of an internal error) is kept; ratatui's, which
    // restores the terminal and then reports with eprintln! (a second panic, so an abort, on a
    // terminal that is gone), is replaced by one that restores quietly, only for a panic of
    // this, the UI thread, while the terminal is ours. A worker's panic is caught by the worker
    // and shown as an error instead.
    static TERMINAL_ACTIVE: AtomicBool = AtomicBool::new(false);
    let report: Arc<dyn Fn(&std::panic::PanicHookInfo) + Send + Sync> =
        Arc::from(std::panic::take_hook());
    let terminal = ratatui::try_init().map_err(|e| {
        let _ = ratatui::try_restore();
        Failure::other(format!("error: cannot start the terminal interface: {e}"))
    });
    drop(std::panic::take_hook());
    let ui_thread = std::thread::current().id();
    std::panic::set_hook(Box::new(move |info| {
        let active = TERMINAL_ACTIVE.load(Ordering::SeqCst);
        if std::thread::current().id() == ui_thread {
            if active {
                let _ = ratatui::try_restore();
            }
            report(info);
        } else if !active {
            report(info);
        }
    }));
    let mut terminal = terminal?;
    TERMINAL_ACTIVE.store(true, Ordering::SeqCst);
    let mut input = TerminalInput::new();
    let mut runtime = Runtime::default();
    let result = run_loop(&mut terminal, &mut app, &mut input, &mut runtime);
    // An export being written is finished before the process ends, so no report is left half
    // old, half new.
    if result.is_ok() && app.exporting {
        app.message = Some((Level::Info, "finishing the export …".into()));
        let _ = terminal.draw(|frame| draw(&app, frame));
        let deadline = std::time::Instant::now() + Duration::from_secs(600);
        while app.exporting && std::time::Instant::now() < deadline {
            runtime.wait(&mut app, Duration::from_millis(100));
        }
    }
    // A terminal that is gone cannot be restored, and there is no one to tell. The Terminal is
    // not dropped: its Drop reports a cursor it cannot show with eprintln!, which panics when
    // stderr is that terminal.
    let _ = terminal.show_cursor();
    std::mem::forget(terminal);
    let _ = ratatui::try_restore();
    TERMINAL_ACTIVE.store(false, Ordering::SeqCst);
    // Ended from outside (kill, a dropped SSH session) or by a terminal that failed: keep the
    // unsaved edits.
    // A write error of a terminal that hung up is the hang-up.
    let ended_by = input.signal().or_else(|| hung_up().then_some(SIGHUP));
    let kept = if (result.is_err() || ended_by.is_some()) && app.is_modified() {
        let p = recovery_path(app.path.as_deref());
        match report::write_atomic(&p, mission::to_ron(&app.mission).as_bytes()) {
            Ok(()) => format!("; the unsaved changes are in {}", p.display()),
            Err(e) => format!(
                "; the unsaved changes could not be kept in {}: {e}",
                p.display()
            ),
        }
    } else {
        String::new()
    };
    match (result, ended_by) {
        // A signal explains a terminal error that came with it (a hang-up).
        (_, Some(signal)) => Err(Failure {
            code: (128 + signal).clamp(0, 255) as u8,
            message: format!("boresight: ended by signal {signal}{kept}"),
        }),
        (Err(e), None) => Err(Failure::other(format!("error: {e}{kept}"))),
        (Ok(()), None) => Ok(()),
    }
}
