//! The real `boresight` binary driven in a pseudo-terminal, its screen read back through a
//! vt100 parser: open the patent mission, see satellite A's commanded quaternion (truth:
//! DESIGN.md's worked example), nudge A and see the preview change, save to a temporary file
//! and check its content, quit, and check that the terminal is restored (raw mode off, the
//! alternate screen left).
#![cfg(unix)]

mod common;

use boresight::mission::Mission;
use portable_pty::{CommandBuilder, PtySize, native_pty_system};
use std::io::{Read, Write};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What the app has written so far, and the screen it draws.
struct Screen {
    bytes: Arc<Mutex<Vec<u8>>>,
}

impl Screen {
    fn text(&self) -> String {
        let mut parser = vt100::Parser::new(40, 120, 0);
        parser.process(&self.bytes.lock().unwrap());
        parser.screen().contents()
    }

    fn alternate(&self) -> bool {
        let mut parser = vt100::Parser::new(40, 120, 0);
        parser.process(&self.bytes.lock().unwrap());
        parser.screen().alternate_screen()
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

#[test]
fn the_workbench_in_a_pseudo_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let mission = dir.path().join("patent.ron");
    std::fs::copy(common::root().join("missions/kr0865904.ron"), &mission).unwrap();
    let saved = dir.path().join("saved.ron");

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
    cmd.arg(&mission);
    cmd.cwd(common::root());
    cmd.env("TERM", "xterm-256color");
    let mut child = pair.slave.spawn_command(cmd).unwrap();
    drop(pair.slave);
    let mut reader = pair.master.try_clone_reader().unwrap();
    let mut writer = pair.master.take_writer().unwrap();
    let bytes = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&bytes);
    std::thread::spawn(move || {
        let mut buf = [0u8; 8192];
        while let Ok(n) = reader.read(&mut buf) {
            if n == 0 {
                break;
            }
            sink.lock().unwrap().extend_from_slice(&buf[..n]);
        }
    });
    let screen = Screen { bytes };
    let mut send = |keys: &str| {
        writer.write_all(keys.as_bytes()).unwrap();
        writer.flush().unwrap();
    };

    // Satellite A's commanded quaternion, DESIGN.md's q_d,A to nine digits.
    let q_a = "0.162528792 -0.281508125  0.888073834  0.325057584";
    screen.wait_for("q_d of A", |s| s.contains(q_a));
    assert!(
        screen.alternate(),
        "the workbench draws on the alternate screen"
    );
    assert_eq!(local_flags(fd) & libc::ICANON, 0, "raw mode while running");

    // Nudge A by +1 m in x: the position and the command change at once.
    send("x");
    let text = screen.wait_for("the nudged preview", |s| {
        s.contains("87.602540") && !s.contains(q_a)
    });
    assert!(text.contains("[modified]"), "{text}");

    // Save as a new file: the prompt starts with the opened path.
    send("S");
    screen.wait_for("the save prompt", |s| s.contains("Save mission as"));
    send(&"\x7f".repeat(mission.display().to_string().chars().count() + 5));
    send(&saved.display().to_string());
    send("\r");
    screen.wait_for("the saved message", |s| s.contains("saved "));
    let m = Mission::load(&saved).expect("the saved file loads");
    let original = Mission::load(&mission).unwrap();
    assert_eq!(
        m.satellites[0].position_m.0,
        [87.60254037844386, 0.0, -50.0]
    );
    assert_eq!(m.satellites[1..], original.satellites[1..]);
    assert_eq!(m.target, original.target);
    assert_eq!(
        std::fs::read_to_string(&mission).unwrap(),
        std::fs::read_to_string(common::root().join("missions/kr0865904.ron")).unwrap(),
        "the opened file is untouched by a save-as"
    );

    // Nothing unsaved: q quits at once, with exit code 0.
    send("q");
    let deadline = Instant::now() + Duration::from_secs(30);
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(Instant::now() < deadline, "the app did not quit");
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "{status:?}");
    // The terminal is restored: canonical mode and echo back, the alternate screen left.
    assert_eq!(local_flags(fd), cooked, "the line discipline is restored");
    std::thread::sleep(Duration::from_millis(200));
    assert!(!screen.alternate(), "the alternate screen was left");
    let raw = screen.bytes.lock().unwrap().clone();
    let text = String::from_utf8_lossy(&raw);
    assert!(
        text.contains("\x1b[?1049l"),
        "leave-alternate-screen sequence"
    );
}
