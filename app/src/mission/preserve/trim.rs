//! Dropping what the patched text does not need: each edit made without knowing whether it
//! is needed, and then each field of a value written whole, is left out where the text reads
//! back the same without it (a field at its default).
//!
//! **Limits.** Each trial is a parse of the whole mission, so a value written whole costs a
//! parse per field. One is tried at a time: the optional edits the last first, then the
//! fields of each written value the last first (children before their parents), so what is
//! dropped is what is not needed given what was kept before it.

use super::patch::Edit;
use super::render::Out;

/// `text`, which `edits` make, without each edit and each field of a written value that it
/// reads back the same without; `reads_back` is the text some edits make, if it reads back
/// to the mission.
pub(super) fn trim(
    mut edits: Vec<Edit>,
    mut text: String,
    reads_back: impl Fn(&[Edit]) -> Option<String>,
) -> String {
    // Each edit made without knowing whether it is needed is dropped if it is not.
    let mut k = edits.len();
    while k > 0 {
        k -= 1;
        if edits[k].optional {
            let mut without = edits.clone();
            without.remove(k);
            if let Some(shorter) = reads_back(&without) {
                (edits, text) = (without, shorter);
            }
        }
    }
    // And each field of a value written whole that reads back the same without it (it
    // is at its default), the last first.
    for k in 0..edits.len() {
        let Some(value) = edits[k].value.clone() else {
            continue;
        };
        let mut paths = Vec::new();
        value.out.field_paths(&mut Vec::new(), &mut paths);
        for path in paths.iter().rev() {
            let Some(mut trial) = edits[k].value.clone() else {
                break;
            };
            trial.out.remove(path);
            let mut without = edits.clone();
            without[k].text = trial.text();
            without[k].value = Some(trial);
            if let Some(shorter) = reads_back(&without) {
                (edits, text) = (without, shorter);
            }
        }
    }
    text
}

impl Out {
    /// The places of the fields, depth first, parents before children (entry indices from
    /// the top).
    fn field_paths(&self, prefix: &mut Vec<usize>, paths: &mut Vec<Vec<usize>>) {
        if let Out::Group { entries, .. } = self {
            for (k, (key, value)) in entries.iter().enumerate() {
                prefix.push(k);
                if key.is_some() {
                    paths.push(prefix.clone());
                }
                value.field_paths(prefix, paths);
                prefix.pop();
            }
        }
    }

    /// Removes the entry at `path`.
    fn remove(&mut self, path: &[usize]) {
        if let (Out::Group { entries, .. }, Some((&last, up))) = (self, path.split_last()) {
            if up.is_empty() {
                entries.remove(last);
            } else if let Some((_, child)) = entries.get_mut(up[0]) {
                let mut rest = up[1..].to_vec();
                rest.push(last);
                child.remove(&rest);
            }
        }
    }
}
