//! Edits of the original text: [`Ctx`], the state of the walk, with the edits it records;
//! what the walk asks of the original's layout (a line's indentation, a column, whether a
//! group is written one entry a line); removing an entry or a comment with its line, and
//! inserting entries in their group's layout; and [`apply`]ing the edits.
//!
//! **Limits.** An edit is a byte range of the original and its replacement; two that overlap
//! make [`apply`] fail (and the save fall back to the full text). New entries are indented
//! like their siblings, or one level beyond the group's line in a group with none.

use super::render::{INDENT, Out, Rendered};
use super::tree::{Group, Node};

/// A replacement of `start..end` of the original by `text` (an insertion when empty).
#[derive(Clone, Debug)]
pub(super) struct Edit {
    pub(super) start: usize,
    pub(super) end: usize,
    pub(super) text: String,
    /// The order of insertions at the same place.
    pub(super) seq: usize,
    /// Made without knowing whether it is needed (a field inserted where the old value was
    /// not serialised): dropped if the text reads back the same without it.
    pub(super) optional: bool,
    /// The value written, if `text` is one: its fields are dropped one by one where the text
    /// reads back the same without them (fields at their defaults).
    pub(super) value: Option<Rendered>,
}

/// `text` (which starts at byte `base` of the original) with `edits` applied; `None` if two
/// overlap.
pub(super) fn apply(text: &str, base: usize, edits: &[Edit]) -> Option<String> {
    let mut edits: Vec<&Edit> = edits.iter().collect();
    edits.sort_by_key(|e| std::cmp::Reverse((e.start, e.end, e.seq)));
    let mut out = text.to_string();
    let mut limit = base + text.len();
    for e in edits {
        if e.end > limit || e.start < base || e.start > e.end {
            return None;
        }
        out.replace_range(e.start - base..e.end - base, &e.text);
        limit = e.start;
    }
    Some(out)
}

/// An entry to insert: text as it is, or a value to write.
pub(super) enum Piece {
    Text(String),
    Value(Rendered),
}

/// The walk over the old (`a`) and new (`b`) serialisations and the original (`o`).
pub(super) struct Ctx<'t> {
    pub(super) a: &'t str,
    pub(super) b: &'t str,
    pub(super) o: &'t str,
    /// The span of every comment of the original.
    pub(super) comments: &'t [(usize, usize)],
    /// Whether an omitted struct is inserted with only its changed fields.
    pub(super) minimal: bool,
    /// Whether the edits being made are of a value the old serialisation left out (so that
    /// the original's text stands for the old value, and the defaults are unknown).
    pub(super) uncertain: bool,
    /// The edits of the original found so far.
    pub(super) edits: Vec<Edit>,
}

impl Ctx<'_> {
    /// The start of the line holding byte `p` of the original.
    fn line_start(&self, p: usize) -> usize {
        self.o[..p].rfind('\n').map_or(0, |k| k + 1)
    }

    /// The leading whitespace of the line holding byte `p`.
    pub(super) fn line_indent(&self, p: usize) -> String {
        let s = self.line_start(p);
        self.o[s..]
            .chars()
            .take_while(|c| *c == ' ' || *c == '\t')
            .collect()
    }

    /// The column (in characters, from 0) of byte `p`.
    pub(super) fn column(&self, p: usize) -> usize {
        self.o[self.line_start(p)..p].chars().count()
    }

    /// Whether only whitespace is between the start of `p`'s line and `p`.
    fn starts_line(&self, p: usize) -> bool {
        self.o[self.line_start(p)..p]
            .chars()
            .all(|c| c == ' ' || c == '\t')
    }

    /// Where the line of `p` ends (at its `\n`) if only whitespace or a `//` comment follows
    /// `p` on it; else `p`.
    fn end_of_line_after(&self, p: usize) -> usize {
        let rest = &self.o[p..];
        let trimmed = rest.trim_start_matches([' ', '\t', '\r']);
        if trimmed.is_empty() || trimmed.starts_with('\n') || trimmed.starts_with("//") {
            p + rest.find('\n').unwrap_or(rest.len())
        } else {
            p
        }
    }

    /// Whether the group's entries are written one a line (the first one on a line of its
    /// own, or nothing but a line break inside).
    pub(super) fn multiline(&self, g: &Group) -> bool {
        let first = g.entries.first().map_or(g.close, |e| e.start);
        self.o[g.open..first].contains('\n')
    }

    /// The indentation of the group's entries.
    pub(super) fn entry_indent(&self, g: &Group, node: &Node) -> String {
        match g.entries.first() {
            Some(e) if self.multiline(g) => self.line_indent(e.start),
            _ => format!("{}{INDENT}", self.line_indent(node.start)),
        }
    }

    fn push(&mut self, start: usize, end: usize, text: String) {
        self.push_value(start, end, text, None);
    }

    pub(super) fn push_value(
        &mut self,
        start: usize,
        end: usize,
        text: String,
        value: Option<Rendered>,
    ) {
        let seq = self.edits.len();
        self.edits.push(Edit {
            start,
            end,
            text,
            seq,
            optional: self.uncertain,
            value,
        });
    }

    /// Pushes `piece` between `before` and `after` at `at`.
    fn push_piece(&mut self, at: usize, before: &str, piece: Piece, after: &str) {
        match piece {
            Piece::Text(text) => self.push(at, at, format!("{before}{text}{after}")),
            Piece::Value(mut r) => {
                r.before = before.to_string();
                r.after = after.to_string();
                self.push_value(at, at, r.text(), Some(r));
            }
        }
    }

    /// `key: value` for insertion into `g` (the value of `node`), in its layout.
    pub(super) fn field_text(&self, g: &Group, node: &Node, key: &str, value: Out) -> Piece {
        let indent = self.entry_indent(g, node);
        let lead = format!("{key}: ");
        let column = indent.chars().count() + lead.chars().count();
        Piece::Value(Rendered {
            before: String::new(),
            lead,
            out: value,
            after: String::new(),
            indent,
            column,
            multiline: self.multiline(g),
        })
    }

    /// Removes the comment at `start..end`: with its line if it has one of its own, else with
    /// the spaces before it.
    pub(super) fn uncut(&mut self, start: usize, end: usize) {
        let before = self.o[..start].trim_end_matches([' ', '\t']).len();
        let line_end = self.end_of_line_after(end);
        if self.starts_line(start) && self.o[end..line_end].trim().is_empty() {
            let to = (line_end + 1).min(self.o.len());
            self.push(self.line_start(start), to, String::new());
        } else {
            self.push(before, end, String::new());
        }
    }

    /// Removes entry `k` of `g` with its comma (and its line, if it has one of its own).
    pub(super) fn remove(&mut self, g: &Group, k: usize) {
        let e = &g.entries[k];
        let (start, end) = (e.start, e.end());
        if self.multiline(g) && self.starts_line(start) {
            let line_end = self.end_of_line_after(end);
            let rest = &self.o[end..line_end];
            if rest.trim().is_empty() {
                // The whole line(s), and the line break.
                let to = (line_end + 1).min(self.o.len());
                self.push(self.line_start(start), to, String::new());
                return;
            }
            // A trailing comment stays on its line.
            let spaces = self.o[end..].len() - self.o[end..].trim_start_matches([' ', '\t']).len();
            self.push(start, end + spaces, String::new());
            return;
        }
        match (e.comma, k.checked_sub(1)) {
            (Some(_), _) | (None, None) => {
                let spaces =
                    self.o[end..].len() - self.o[end..].trim_start_matches([' ', '\t']).len();
                self.push(start, end + spaces, String::new());
            }
            // The last entry, without a comma: from the end of the one before.
            (None, Some(p)) => self.push(g.entries[p].value.end, end, String::new()),
        }
    }

    /// Inserts entries (`key: value` or an element's text), each after the entry of `g` at
    /// its index (at the start for `None`), in the group's layout.
    pub(super) fn insert(&mut self, g: &Group, node: &Node, inserts: Vec<(Option<usize>, Piece)>) {
        if inserts.is_empty() {
            return;
        }
        let multiline = self.multiline(g);
        let indent = self.entry_indent(g, node);
        let mut first_into_empty = g.entries.is_empty();
        let mut comma_added = false;
        for (after, text) in inserts {
            if multiline {
                let at = match after {
                    Some(k) => {
                        let e = &g.entries[k];
                        if e.comma.is_none() && !std::mem::replace(&mut comma_added, true) {
                            let was = std::mem::replace(&mut self.uncertain, false);
                            self.push(e.value.end, e.value.end, ",".into());
                            self.uncertain = was;
                        }
                        self.end_of_line_after(e.comma.map_or(e.value.end, |c| c + 1))
                    }
                    None => self.end_of_line_after(g.open),
                };
                self.push_piece(at, &format!("\n{indent}"), text, ",");
            } else {
                match after {
                    Some(k) => self.push_piece(g.entries[k].value.end, ", ", text, ""),
                    None if std::mem::take(&mut first_into_empty) => {
                        self.push_piece(g.open, "", text, "")
                    }
                    None if g.entries.is_empty() => self.push_piece(g.open, ", ", text, ""),
                    None => self.push_piece(g.entries[0].start, "", text, ", "),
                }
            }
        }
    }
}
