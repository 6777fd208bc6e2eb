//! The real `boresight` binary driven in a pseudo-terminal, its screen read back through a
//! vt100 parser: open the patent mission, see satellite A's commanded quaternion (truth:
//! DESIGN.md's worked example), nudge A and see the preview change, save to a temporary file
//! and check its content, quit, and check that the terminal is restored (raw mode off, the
//! alternate screen left). Then the ways out from outside: SIGTERM, and a terminal that hangs
//! up; both keep the unsaved edits.
#![cfg(unix)]

mod common;

use boresight::mission;
use portable_pty::{CommandBuilder, PtySize, native_pty_system};
use std::cell::RefCell;
use std::io::Write;
use std::time::{Duration, Instant};

/// What the app has written so far, read from the pty's master without blocking (no reader
/// thread holds a copy of the master, so dropping it hangs the terminal up), and the screen it
/// draws.
struct Screen {
    fd: i32,
    bytes: RefCell<Vec<u8>>,
}

impl Screen {
    fn new(fd: i32) -> Screen {
        // SAFETY: `fd` is the open master of the pty; F_SETFL only changes its status flags.
        unsafe {
            let flags = libc::fcntl(fd, libc::F_GETFL);
            assert!(flags >= 0 && libc::fcntl(fd, libc::F_SETFL, flags | libc::O_NONBLOCK) == 0);
        }
        Screen {
            fd,
            bytes: RefCell::new(Vec::new()),
        }
    }

    /// Takes in everything the app has written.
    fn pump(&self) {
        let mut buf = [0u8; 8192];
        loop {
            // SAFETY: reading into a buffer of the given length from the open master.
            let n = unsafe { libc::read(self.fd, buf.as_mut_ptr().cast(), buf.len()) };
            if n <= 0 {
                break;
            }
            self.bytes
                .borrow_mut()
                .extend_from_slice(&buf[..n as usize]);
        }
    }

    fn parsed(&self) -> vt100::Parser {
        self.pump();
        let mut parser = vt100::Parser::new(40, 120, 0);
        parser.process(&self.bytes.borrow());
        parser
    }

    fn text(&self) -> String {
        self.parsed().screen().contents()
    }

    fn alternate(&self) -> bool {
        self.parsed().screen().alternate_screen()
    }

    /// Waits (at most 30 s) until the screen satisfies `ok`; returns it.
    fn wait_for(&self, what: &str, ok: impl Fn(&str) -> bool) -> String {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            let text = self.text();
            if ok(&text) {
                return text;
            }
            assert!(
                Instant::now() < deadline,
                "timed out waiting for {what}; the screen:\n{text}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

/// The line discipline's local flags (ICANON, ECHO, …) of the pty.
fn local_flags(fd: i32) -> libc::tcflag_t {
    // SAFETY: `fd` is the open master of the pty; `t` is written by tcgetattr before use.
    unsafe {
        let mut t: libc::termios = std::mem::zeroed();
        assert_eq!(libc::tcgetattr(fd, &mut t), 0, "tcgetattr");
        t.c_lflag
    }
}

/// The binary running on `mission` in a fresh 120 × 40 pseudo-terminal.
struct Session {
    screen: Screen,
    writer: Option<Box<dyn Write + Send>>,
    child: Box<dyn portable_pty::Child + Send + Sync>,
    /// The master's descriptor, for the line discipline's flags.
    fd: i32,
    /// The flags before the app started.
    cooked: libc::tcflag_t,
    master: Option<Box<dyn portable_pty::MasterPty + Send>>,
}

impl Session {
    fn start(mission: &std::path::Path) -> Session {
        Session::start_with(&[mission.as_os_str()])
    }

    /// `boresight ARGS...` in a new pseudo-terminal.
    fn start_with(args: &[&std::ffi::OsStr]) -> Session {
        let pair = native_pty_system()
            .openpty(PtySize {
                rows: 40,
                cols: 120,
                pixel_width: 0,
                pixel_height: 0,
            })
            .unwrap();
        let fd = pair.master.as_raw_fd().expect("the master's descriptor");
        let cooked = local_flags(fd);
        assert_ne!(
            cooked & libc::ICANON,
            0,
            "a new pty starts in canonical mode"
        );
        let mut cmd = CommandBuilder::new(common::binary());
        cmd.args(args);
        cmd.cwd(common::root());
        cmd.env("TERM", "xterm-256color");
        let child = pair.slave.spawn_command(cmd).unwrap();
        drop(pair.slave);
        let writer = pair.master.take_writer().unwrap();
        Session {
            screen: Screen::new(fd),
            writer: Some(writer),
            child,
            fd,
            cooked,
            master: Some(pair.master),
        }
    }

    fn send(&mut self, keys: &str) {
        let w = self.writer.as_mut().expect("the terminal is open");
        w.write_all(keys.as_bytes()).unwrap();
        w.flush().unwrap();
    }

    /// Closes the terminal under the app, as a dropped SSH session does.
    fn hang_up(&mut self) {
        self.writer = None;
        self.master = None;
    }

    /// Waits (at most 30 s) for the app to exit; returns its exit code.
    fn exit_code(&mut self) -> u32 {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                return s.exit_code();
            }
            assert!(Instant::now() < deadline, "the app did not exit");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// The terminal is as it was: canonical mode and echo back, the alternate screen left.
    fn assert_restored(&self) {
        assert_eq!(
            local_flags(self.fd),
            self.cooked,
            "the line discipline is restored"
        );
        std::thread::sleep(Duration::from_millis(200));
        assert!(!self.screen.alternate(), "the alternate screen was left");
        let raw = self.screen.bytes.borrow().clone();
        let text = String::from_utf8_lossy(&raw);
        assert!(
            text.contains("\x1b[?1049l"),
            "leave-alternate-screen sequence"
        );
    }
}

/// Satellite A's commanded quaternion, DESIGN.md's q_d,A to nine digits.
const Q_A: &str = "0.162528792 -0.281508125  0.888073834  0.325057584";

/// The app on a temporary copy of the patent mission, once it shows A's q_d: the directory,
/// the copy and the session.
fn on_patent_copy() -> (tempfile::TempDir, std::path::PathBuf, Session) {
    let dir = tempfile::tempdir().unwrap();
    let mission = dir.path().join("patent.ron");
    std::fs::copy(common::root().join("missions/kr0865904.ron"), &mission).unwrap();
    let s = Session::start(&mission);
    s.screen.wait_for("q_d of A", |t| t.contains(Q_A));
    (dir, mission, s)
}

#[test]
fn the_workbench_in_a_pseudo_terminal() {
    let (dir, mission, mut s) = on_patent_copy();
    let saved = dir.path().join("saved.ron");
    assert!(
        s.screen.alternate(),
        "the workbench draws on the alternate screen"
    );
    assert_eq!(
        local_flags(s.fd) & libc::ICANON,
        0,
        "raw mode while running"
    );

    // Nudge A by +1 m in x: the position and the command change at once.
    s.send("x");
    let text = s.screen.wait_for("the nudged preview", |t| {
        t.contains("87.602540") && !t.contains(Q_A)
    });
    assert!(text.contains("[modified]"), "{text}");

    // Save as a new file: the prompt starts with the opened path.
    s.send("S");
    s.screen
        .wait_for("the save prompt", |t| t.contains("Save mission as"));
    s.send(&"\x7f".repeat(mission.display().to_string().chars().count() + 5));
    s.send(&saved.display().to_string());
    s.send("\r");
    s.screen
        .wait_for("the saved message", |t| t.contains("saved "));
    let m = mission::load(&saved).expect("the saved file loads");
    let original = mission::load(&mission).unwrap();
    assert_eq!(m.satellites[0].position_m, [87.60254037844386, 0.0, -50.0]);
    assert_eq!(m.satellites[1..], original.satellites[1..]);
    assert_eq!(m.target(), original.target());
    assert_eq!(
        std::fs::read_to_string(&mission).unwrap(),
        std::fs::read_to_string(common::root().join("missions/kr0865904.ron")).unwrap(),
        "the opened file is untouched by a save-as"
    );

    // Nothing unsaved: q quits at once, with exit code 0, and the terminal is restored.
    s.send("q");
    assert_eq!(s.exit_code(), 0);
    s.assert_restored();
}

#[test]
fn sigterm_restores_the_terminal_and_keeps_unsaved_edits() {
    let (dir, mission, mut s) = on_patent_copy();
    s.send("z");
    s.screen
        .wait_for("the nudged preview", |t| t.contains("-49.000000"));
    let pid = s.child.process_id().expect("pid") as libc::pid_t;
    // SAFETY: signalling our own child process.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    assert_eq!(s.exit_code(), 128 + libc::SIGTERM as u32);
    s.assert_restored();
    let kept = mission::load(&dir.path().join("patent.recovered.ron")).expect("recovery file");
    assert_eq!(
        kept.satellites[0].position_m,
        [86.60254037844386, 0.0, -49.0]
    );
    assert_eq!(
        std::fs::read_to_string(&mission).unwrap(),
        std::fs::read_to_string(common::root().join("missions/kr0865904.ron")).unwrap(),
        "the opened file is not overwritten"
    );
}

#[test]
fn a_terminal_that_hangs_up_ends_the_workbench_and_keeps_unsaved_edits() {
    let (dir, _mission, mut s) = on_patent_copy();
    s.send("jY");
    s.screen
        .wait_for("the nudged preview", |t| t.contains("-1.000000"));
    s.hang_up();
    // It ends by itself (no busy loop on the dead terminal), as for SIGHUP.
    assert_eq!(s.exit_code(), 128 + libc::SIGHUP as u32);
    let kept = mission::load(&dir.path().join("patent.recovered.ron")).expect("recovery file");
    assert_eq!(
        kept.satellites[1].position_m,
        [-86.60254037844386, -1.0, -50.0]
    );
}

/// `boresight --batch missions/kr0865904.ron --duration DURATION --out OUT` in a new
/// pseudo-terminal.
fn batch_session(duration: &str, out: &std::path::Path) -> Session {
    let args = [
        "--batch",
        "missions/kr0865904.ron",
        "--duration",
        duration,
        "--out",
    ]
    .map(std::ffi::OsStr::new);
    let mut all: Vec<&std::ffi::OsStr> = args.to_vec();
    all.push(out.as_os_str());
    Session::start_with(&all)
}

#[test]
fn a_batch_run_that_writes_more_than_a_gigabyte_says_so_first() {
    // 5e6 s of the patent mission, a row every 10 s for each of its 3 satellites: 1.4 GB
    // of CSV. On a terminal the run says so before it starts; Ctrl-C then stops it (exit 130).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut s = batch_session("5000000", &out);
    s.screen.wait_for("the size note, then the run", |t| {
        t.contains("note: this run will write about 1.5 GB into") && t.contains("t = ")
    });
    s.send("\x03");
    assert_eq!(s.exit_code(), 130);
    assert!(out.join("summary.json").is_file());
}

#[test]
fn the_batch_runs_closing_table_fits_the_workbenchs_width() {
    // The table after a run on a terminal: no line of it wider than 100 columns (the
    // workbench's minimum width), so it never wraps where the workbench runs.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut s = batch_session("20", &out);
    assert_eq!(s.exit_code(), 0);
    let text = s.screen.wait_for("the closing table", |t| {
        t.contains("warnings:") || t.contains("warning:")
    });
    let table: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("satellite "))
        .take_while(|l| !l.trim().is_empty())
        .collect();
    assert_eq!(table.len(), 4, "a header and three satellites:\n{text}");
    for line in table {
        assert!(
            line.chars().count() <= 100,
            "{} columns: {line:?}",
            line.chars().count()
        );
    }
}
