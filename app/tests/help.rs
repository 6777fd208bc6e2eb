//! The binary's help describes every command and flag. (Being an integration test of this
//! package, this file also makes `cargo test` build the `boresight` binary that the end-to-end
//! tests in `tests/` run.)

use std::process::Command;

fn run(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_boresight"))
        .args(args)
        .output()
        .expect("the boresight binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn top_level_help_lists_the_plan_command_and_conventions() {
    let (code, text) = run(&["--help"]);
    assert_eq!(code, 0);
    for needle in [
        "plan",
        "LVLH",
        "scalar-last",
        "Exit codes",
        "missions/README.md",
    ] {
        assert!(text.contains(needle), "--help lacks {needle:?}:\n{text}");
    }
}

#[test]
fn plan_help_lists_json_fields_and_exit_codes() {
    let (code, text) = run(&["plan", "--help"]);
    assert_eq!(code, 0);
    for needle in [
        "--json",
        "MISSION",
        "q_cmd",
        "slew_axis_body",
        "exit code 2",
    ] {
        assert!(
            text.contains(needle),
            "plan --help lacks {needle:?}:\n{text}"
        );
    }
}
