//! Whose report a folder already holds, and a fresh folder beside it: so that an export never
//! mixes two missions' files in one folder without asking.
//!
//! A report folder is recognised by its `summary.json`, whose `mission_file` says which
//! mission file wrote it (the built-in mission has its own label). A folder without one, or
//! with an unreadable one, holds no report as far as this module knows.

use std::path::{Path, PathBuf};

/// What the workbench adds to a mission file's label for a run of it with unsaved edits
/// (`missions/a.ron (unsaved changes)`): still that file's mission.
pub const UNSAVED_SUFFIX: &str = " (unsaved changes)";

/// The report another mission left in `dir`: that mission's name and file, when `dir`'s
/// `summary.json` was written from a mission file other than `mission_file` (a run with
/// unsaved edits, [`UNSAVED_SUFFIX`], is of the same file).
pub fn other_mission(dir: &Path, mission_file: &str) -> Option<(String, String)> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let value: serde_json::Value = serde_json::from_str(&text).ok()?;
    let file = value.get("mission_file")?.as_str()?;
    let base = |label: &str| {
        label
            .strip_suffix(UNSAVED_SUFFIX)
            .unwrap_or(label)
            .to_string()
    };
    (base(file) != base(mission_file)).then(|| {
        let name = value.get("mission").and_then(|v| v.as_str()).unwrap_or("");
        (name.to_string(), file.to_string())
    })
}

/// `dir` itself when it does not exist, else the first of `dir-2`, `dir-3`, … that does not.
pub fn fresh(dir: &Path) -> PathBuf {
    if !dir.exists() {
        return dir.to_path_buf();
    }
    let base = dir
        .as_os_str()
        .to_string_lossy()
        .trim_end_matches('/')
        .to_string();
    (2..)
        .map(|k| PathBuf::from(format!("{base}-{k}")))
        .find(|p| !p.exists())
        .expect("some numbered folder is free")
}

/// The folder a mission's report goes to by default: `boresight-report` for the built-in
/// mission, `boresight-report-STEM` for the file `STEM.ron`, so two missions do not meet in
/// one folder by default.
pub fn default_for(mission_path: Option<&Path>) -> PathBuf {
    let stem = mission_path
        .and_then(|p| p.file_stem())
        .map(|s| s.to_string_lossy().to_string());
    match stem {
        Some(stem) => PathBuf::from(format!("{}-{stem}", super::DEFAULT_OUT)),
        None => PathBuf::from(super::DEFAULT_OUT),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_with_another_missions_summary_is_recognised() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(other_mission(dir.path(), "a.ron"), None);
        std::fs::write(
            dir.path().join("summary.json"),
            r#"{"mission": "Ground pass", "mission_file": "missions/ground_pass.ron"}"#,
        )
        .unwrap();
        assert_eq!(other_mission(dir.path(), "missions/ground_pass.ron"), None);
        // The same file run with unsaved edits is the same mission.
        let edited = format!("missions/ground_pass.ron{UNSAVED_SUFFIX}");
        assert_eq!(other_mission(dir.path(), &edited), None);
        assert_eq!(
            other_mission(dir.path(), "(built-in)"),
            Some((
                "Ground pass".to_string(),
                "missions/ground_pass.ron".to_string()
            ))
        );
        std::fs::write(dir.path().join("summary.json"), "not json").unwrap();
        assert_eq!(other_mission(dir.path(), "(built-in)"), None);
    }

    #[test]
    fn a_fresh_folder_is_numbered_past_the_taken_ones() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("report");
        assert_eq!(fresh(&out), out);
        std::fs::create_dir(&out).unwrap();
        std::fs::create_dir(dir.path().join("report-2")).unwrap();
        assert_eq!(fresh(&out), dir.path().join("report-3"));
    }

    #[test]
    fn each_mission_file_has_its_own_default_folder() {
        assert_eq!(default_for(None), PathBuf::from("boresight-report"));
        assert_eq!(
            default_for(Some(Path::new("missions/ground_pass.ron"))),
            PathBuf::from("boresight-report-ground_pass")
        );
    }
}
