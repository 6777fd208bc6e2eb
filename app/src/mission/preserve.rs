//! Saving an edited mission into the text it was loaded from: comments, layout and the fields
//! left to their defaults are kept wherever nothing changed.
//!
//! **What.** [`to_ron_preserving`] returns `original` byte for byte when the mission is the one
//! `original` describes, and otherwise `original` with only the changed values rewritten. The
//! result always reads back (with [`super::parse`]) to exactly the mission given; whenever that
//! cannot be ensured it is [`super::to_ron`]'s full text instead.
//!
//! **How.** `original` is read into the old mission; the old and the new mission are both
//! serialised compactly (the same serde data, so equal values give equal text), and the three
//! texts — old, new, original — are parsed into span trees of RON values (structs, tuples,
//! lists, named values such as enum variants, and atoms: numbers, strings, identifiers; the
//! scan skips strings, raw strings, characters and comments). The old and new trees are walked
//! together, and the original's tree alongside:
//!
//! * a value that differs and is written in the original has exactly its span replaced by the
//!   new value's text (one line if it fits in 100 columns, else one entry a line, indented to
//!   where it stands); a tuple such as a position is compared element by element, so one
//!   changed coordinate rewrites one number;
//! * a field that differs but is not written in the original (it was at its default) is
//!   inserted as `name: value,` into the struct that encloses it, after its nearest written
//!   predecessor, one line with its siblings' indentation (or inline in a struct written on
//!   one line); an omitted struct is inserted with only its fields that changed
//!   (`control: (k1: 0.2)`), and if that does not read back, with all of them;
//! * a field the serialiser now leaves out (an option set to none, such as the target's
//!   `position_m` when it becomes a ground site) is removed with its line; a field written
//!   in the original whose new value is its default but still serialised is kept, with the
//!   new value;
//! * a list whose length changed is matched element by element (the longest common
//!   subsequence of equal elements): removed elements are deleted with their lines, changed
//!   ones patched in place, and an added element is written as a copy of its neighbour's text
//!   patched to the new value, its comments left out (so it has the same layout and leaves
//!   the same fields to their defaults), or in full if the list was empty;
//! * an enum whose variant changed, or any value whose shape differs, is replaced whole.
//!
//! The patched text is then parsed again and compared with the mission; if it differs, or
//! anything on the way could not be matched, the full [`super::to_ron`] text is returned.
//! A value written whole (a new section, a replaced value) and a field inserted where the old
//! value was not serialised (so its default is unknown here) are then trimmed: each field that
//! the text reads back the same without is dropped, one at a time, so that a new `sensors`
//! section reads `sensors: (star_trackers: [(reference_direction: (0.0, 0.0, 1.0))])` rather
//! than every default of the gyro and the tracker. Each trial is a parse of the mission.
//!
//! **Limits.** Comments inside a value that is replaced whole (a changed enum variant, a
//! reshaped value, a list that was empty) are lost with it. New lines are indented with four
//! spaces a level beyond their siblings'. The fallback to [`super::to_ron`] writes every field
//! and no comment; it is taken for an original that does not parse (or reads to a mission with
//! a NaN, which never compares equal), and was not needed for any of the edits the tests
//! make to the mission files shipped. Maps (`{ … }`) are treated as single values. A new
//! element copies its neighbour's text, so it also copies that neighbour's explicitly written
//! defaults. Trimming costs a parse of the whole mission per field of a value written whole.

use super::{Mission, ron_options, to_ron};

/// One level of indentation in new lines.
const INDENT: &str = "    ";
/// New values longer than this (with what precedes them on their line) are split, one entry
/// a line.
const WIDTH: usize = 100;

/// The mission as RON, keeping `original`'s text (comments, layout, fields left to defaults)
/// wherever nothing changed; falls back to [`to_ron`] when `original` does not parse or the
/// patched text would not read back to `mission`.
pub fn to_ron_preserving(original: &str, mission: &Mission) -> String {
    preserve(original, mission).unwrap_or_else(|| to_ron(mission))
}

/// The patched text, or `None` when it cannot be made (or would not read back to `mission`).
fn preserve(original: &str, mission: &Mission) -> Option<String> {
    let old = read(original)?;
    if old == *mission {
        return Some(original.to_string());
    }
    let (a_src, b_src) = (compact(&old)?, compact(mission)?);
    let (a, b) = (Parser::document(&a_src)?, Parser::document(&b_src)?);
    let o = Parser::document(original)?;
    // First with omitted structs inserted with only their changed fields, then in full.
    for minimal in [true, false] {
        let mut ctx = Ctx {
            a: &a_src,
            b: &b_src,
            o: original,
            comments: &o.comments,
            minimal,
            uncertain: false,
            edits: Vec::new(),
        };
        if ctx.diff(&a.root, &b.root, &o.root).is_none() {
            continue;
        }
        let mut edits = ctx.edits;
        let reads_back = |edits: &[Edit]| {
            apply(original, 0, edits).filter(|text| read(text).as_ref() == Some(mission))
        };
        let Some(mut text) = reads_back(&edits) else {
            continue;
        };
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
        return Some(text);
    }
    None
}

/// The mission `text` describes, checked or not (an invalid mission being edited is saved as
/// faithfully as a valid one).
fn read(text: &str) -> Option<Mission> {
    ron_options().from_str(text).ok()
}

/// The mission as RON without whitespace or struct names: equal values, equal text.
fn compact(mission: &Mission) -> Option<String> {
    ron_options().to_string(mission).ok()
}

/// A RON value in some text: its byte span and, for `( … )` and `[ … ]`, its entries.
#[derive(Debug)]
struct Node {
    /// The first byte of the value (of its name, for a named value).
    start: usize,
    /// One past its last byte.
    end: usize,
    /// The bracketed part, if any; `None` for an atom.
    group: Option<Group>,
}

/// A struct, tuple, list or named value (`Some(…)`, an enum variant).
#[derive(Debug)]
struct Group {
    /// The identifier before the bracket, if any.
    name: Option<String>,
    /// `[ … ]` rather than `( … )`.
    list: bool,
    /// The byte after the opening bracket.
    open: usize,
    /// The byte of the closing bracket.
    close: usize,
    /// The fields or elements, in order.
    entries: Vec<Entry>,
}

/// One field (`key: value`) or element of a [`Group`].
#[derive(Debug)]
struct Entry {
    /// The field's name; `None` for a tuple or list element.
    key: Option<String>,
    /// The first byte of the entry (of the key, for a field).
    start: usize,
    /// The value.
    value: Node,
    /// The byte of the comma after it, if any.
    comma: Option<usize>,
}

impl Entry {
    /// One past the entry and its comma.
    fn end(&self) -> usize {
        self.comma.map_or(self.value.end, |c| c + 1)
    }
}

impl Group {
    /// Whether the entries are fields (an empty `()` counts as a struct too).
    fn is_struct(&self) -> bool {
        !self.list && self.entries.iter().all(|e| e.key.is_some())
    }

    /// The entry named `key`.
    fn field(&self, key: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.key.as_deref() == Some(key))
    }

    /// The index of the entry named `key`.
    fn field_index(&self, key: &str) -> Option<usize> {
        self.entries
            .iter()
            .position(|e| e.key.as_deref() == Some(key))
    }
}

/// A parsed RON document: its value and its comments.
struct Document {
    /// The top-level value.
    root: Node,
    /// The span of every comment, in order.
    comments: Vec<(usize, usize)>,
}

/// A recursive-descent reader of RON's value syntax, keeping spans.
struct Parser<'a> {
    /// The text.
    s: &'a [u8],
    /// The current byte.
    i: usize,
    /// The span of every comment seen.
    comments: Vec<(usize, usize)>,
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

impl<'a> Parser<'a> {
    /// The whole of `text`: attributes (`#![enable(…)]`), one value, nothing after it.
    fn document(text: &'a str) -> Option<Document> {
        let mut p = Parser {
            s: text.as_bytes(),
            i: 0,
            comments: Vec::new(),
        };
        loop {
            p.trivia()?;
            if p.s[p.i..].starts_with(b"#![") {
                p.i += 2;
                p.balanced()?;
            } else {
                break;
            }
        }
        let root = p.value()?;
        p.trivia()?;
        (p.i == p.s.len()).then_some(Document {
            root,
            comments: p.comments,
        })
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.i).copied()
    }

    fn peek_at(&self, k: usize) -> Option<u8> {
        self.s.get(self.i + k).copied()
    }

    /// Skips whitespace and comments (block comments nest); `None` if one is unterminated.
    fn trivia(&mut self) -> Option<()> {
        loop {
            while self.peek().is_some_and(|c| c.is_ascii_whitespace()) {
                self.i += 1;
            }
            match (self.peek(), self.peek_at(1)) {
                (Some(b'/'), Some(b'/')) => {
                    let start = self.i;
                    while self.peek().is_some_and(|c| c != b'\n') {
                        self.i += 1;
                    }
                    self.comments.push((start, self.i));
                }
                (Some(b'/'), Some(b'*')) => {
                    let start = self.i;
                    let mut depth = 0usize;
                    loop {
                        match (self.peek()?, self.peek_at(1)) {
                            (b'/', Some(b'*')) => {
                                depth += 1;
                                self.i += 2;
                            }
                            (b'*', Some(b'/')) => {
                                depth -= 1;
                                self.i += 2;
                                if depth == 0 {
                                    self.comments.push((start, self.i));
                                    break;
                                }
                            }
                            _ => self.i += 1,
                        }
                    }
                }
                _ => return Some(()),
            }
        }
    }

    /// Skips a bracketed run (`[ … ]`, `( … )`, `{ … }`) starting at the current byte.
    fn balanced(&mut self) -> Option<()> {
        let mut depth = 0usize;
        loop {
            self.trivia()?;
            match self.peek()? {
                b'(' | b'[' | b'{' => {
                    depth += 1;
                    self.i += 1;
                }
                b')' | b']' | b'}' => {
                    depth = depth.checked_sub(1)?;
                    self.i += 1;
                    if depth == 0 {
                        return Some(());
                    }
                }
                b'"' | b'\'' => self.quoted()?,
                b'r' if self.raw_string_ahead() => self.raw_string()?,
                _ => self.i += 1,
            }
        }
    }

    /// Skips a `"…"` string or `'…'` character.
    fn quoted(&mut self) -> Option<()> {
        let q = self.peek()?;
        self.i += 1;
        loop {
            match self.peek()? {
                b'\\' => self.i += 2,
                c if c == q => {
                    self.i += 1;
                    return Some(());
                }
                _ => self.i += 1,
            }
        }
    }

    /// Whether `r"…"` or `r#…"…"#…` starts here.
    fn raw_string_ahead(&self) -> bool {
        self.raw_string_ahead_at(0)
    }

    /// Whether a raw string starts `k` bytes ahead.
    fn raw_string_ahead_at(&self, k: usize) -> bool {
        let mut k = k + 1;
        while self.peek_at(k) == Some(b'#') {
            k += 1;
        }
        self.peek_at(k) == Some(b'"')
    }

    /// Skips a raw string.
    fn raw_string(&mut self) -> Option<()> {
        self.i += 1;
        let mut hashes = 0;
        while self.peek() == Some(b'#') {
            hashes += 1;
            self.i += 1;
        }
        self.i += 1;
        loop {
            if self.peek()? == b'"' && (1..=hashes).all(|h| self.peek_at(h) == Some(b'#')) {
                self.i += 1 + hashes;
                return Some(());
            }
            self.i += 1;
        }
    }

    /// Reads an identifier at the current byte.
    fn ident(&mut self) -> String {
        let start = self.i;
        while self.peek().is_some_and(is_ident) {
            self.i += 1;
        }
        String::from_utf8_lossy(&self.s[start..self.i]).into_owned()
    }

    /// One value, after any trivia.
    fn value(&mut self) -> Option<Node> {
        self.trivia()?;
        let start = self.i;
        let atom = |p: &Self| {
            Some(Node {
                start,
                end: p.i,
                group: None,
            })
        };
        match self.peek()? {
            b'(' | b'[' => {
                let group = self.group(None)?;
                Some(Node {
                    start,
                    end: self.i,
                    group: Some(group),
                })
            }
            b'{' => {
                self.balanced()?;
                atom(self)
            }
            b'"' | b'\'' => {
                self.quoted()?;
                atom(self)
            }
            b'r' if self.raw_string_ahead() => {
                self.raw_string()?;
                atom(self)
            }
            b'b' if matches!(self.peek_at(1), Some(b'"') | Some(b'\'')) => {
                self.i += 1;
                self.quoted()?;
                atom(self)
            }
            b'b' if self.peek_at(1) == Some(b'r') && self.raw_string_ahead_at(1) => {
                self.i += 1;
                self.raw_string()?;
                atom(self)
            }
            c if is_ident_start(c) => {
                let name = self.ident();
                let end = self.i;
                self.trivia()?;
                if self.peek() == Some(b'(') {
                    let group = self.group(Some(name))?;
                    Some(Node {
                        start,
                        end: self.i,
                        group: Some(group),
                    })
                } else {
                    Some(Node {
                        start,
                        end,
                        group: None,
                    })
                }
            }
            _ => {
                while self
                    .peek()
                    .is_some_and(|c| !c.is_ascii_whitespace() && !b",)]}(['\"/".contains(&c))
                {
                    self.i += 1;
                }
                (self.i > start).then_some(())?;
                atom(self)
            }
        }
    }

    /// A `( … )` or `[ … ]` at the current byte, its name already read.
    fn group(&mut self, name: Option<String>) -> Option<Group> {
        let list = self.peek()? == b'[';
        let close_ch = if list { b']' } else { b')' };
        self.i += 1;
        let open = self.i;
        let mut entries = Vec::new();
        loop {
            self.trivia()?;
            if self.peek()? == close_ch {
                let close = self.i;
                self.i += 1;
                return Some(Group {
                    name,
                    list,
                    open,
                    close,
                    entries,
                });
            }
            let start = self.i;
            let mut key = None;
            if !list && is_ident_start(self.peek()?) {
                let id = self.ident();
                self.trivia()?;
                if self.peek() == Some(b':') && self.peek_at(1) != Some(b':') {
                    self.i += 1;
                    key = Some(id);
                } else {
                    self.i = start;
                }
            }
            let value = self.value()?;
            self.trivia()?;
            let comma = (self.peek() == Some(b',')).then_some(self.i);
            if comma.is_some() {
                self.i += 1;
            } else if self.peek()? != close_ch {
                return None;
            }
            entries.push(Entry {
                key,
                start,
                value,
                comma,
            });
        }
    }
}

/// A replacement of `start..end` of the original by `text` (an insertion when empty).
#[derive(Clone, Debug)]
struct Edit {
    start: usize,
    end: usize,
    text: String,
    /// The order of insertions at the same place.
    seq: usize,
    /// Made without knowing whether it is needed (a field inserted where the old value was
    /// not serialised): dropped if the text reads back the same without it.
    optional: bool,
    /// The value written, if `text` is one: its fields are dropped one by one where the text
    /// reads back the same without them (fields at their defaults).
    value: Option<Rendered>,
}

/// A written value: `before`, `lead`, the value, `after`.
#[derive(Clone, Debug)]
struct Rendered {
    before: String,
    lead: String,
    out: Out,
    after: String,
    /// The indentation of the value's line, and its column.
    indent: String,
    column: usize,
    /// Whether the value may be split over lines.
    multiline: bool,
}

impl Rendered {
    fn text(&self) -> String {
        let value = if self.multiline {
            self.out.render(&self.indent, self.column)
        } else {
            self.out.flat()
        };
        format!("{}{}{value}{}", self.before, self.lead, self.after)
    }
}

/// `text` (which starts at byte `base` of the original) with `edits` applied; `None` if two
/// overlap.
fn apply(text: &str, base: usize, edits: &[Edit]) -> Option<String> {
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

/// A value to write: an atom's text, or a bracketed group of entries.
#[derive(Clone, Debug)]
enum Out {
    Atom(String),
    Group {
        name: Option<String>,
        list: bool,
        entries: Vec<(Option<String>, Out)>,
    },
}

impl Out {
    /// The value in `src` as it is.
    fn of(src: &str, node: &Node) -> Out {
        match &node.group {
            None => Out::Atom(src[node.start..node.end].to_string()),
            Some(g) => Out::Group {
                name: g.name.clone(),
                list: g.list,
                entries: g
                    .entries
                    .iter()
                    .map(|e| (e.key.clone(), Out::of(src, &e.value)))
                    .collect(),
            },
        }
    }

    /// `b` (in `b_src`) for a place where `a` (in `a_src`) was left to its default: a struct
    /// with only the fields that differ, recursively; anything else whole.
    fn changed(a_src: &str, a: &Node, b_src: &str, b: &Node) -> Out {
        match (&a.group, &b.group) {
            (Some(ga), Some(gb)) if ga.name == gb.name && ga.is_struct() && gb.is_struct() => {
                let entries = gb
                    .entries
                    .iter()
                    .filter_map(|eb| {
                        let key = eb.key.as_deref()?;
                        match ga.field(key) {
                            Some(ea) if text(a_src, &ea.value) == text(b_src, &eb.value) => None,
                            Some(ea) => Some((
                                eb.key.clone(),
                                Out::changed(a_src, &ea.value, b_src, &eb.value),
                            )),
                            None => Some((eb.key.clone(), Out::of(b_src, &eb.value))),
                        }
                    })
                    .collect();
                Out::Group {
                    name: gb.name.clone(),
                    list: false,
                    entries,
                }
            }
            _ => Out::of(b_src, b),
        }
    }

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

    /// On one line, with a space after every `:` and `,`.
    fn flat(&self) -> String {
        match self {
            Out::Atom(s) => s.clone(),
            Out::Group {
                name,
                list,
                entries,
            } => {
                let (open, close) = if *list { ('[', ']') } else { ('(', ')') };
                let inner: Vec<String> = entries
                    .iter()
                    .map(|(k, v)| match k {
                        Some(k) => format!("{k}: {}", v.flat()),
                        None => v.flat(),
                    })
                    .collect();
                format!(
                    "{}{open}{}{close}",
                    name.as_deref().unwrap_or(""),
                    inner.join(", ")
                )
            }
        }
    }

    /// On one line if it fits from `column` within [`WIDTH`], else one entry a line, the
    /// entries one level beyond `indent`.
    fn render(&self, indent: &str, column: usize) -> String {
        let flat = self.flat();
        let Out::Group {
            name,
            list,
            entries,
        } = self
        else {
            return flat;
        };
        if column + flat.chars().count() <= WIDTH || entries.is_empty() {
            return flat;
        }
        let (open, close) = if *list { ('[', ']') } else { ('(', ')') };
        let inner = format!("{indent}{INDENT}");
        let mut s = format!("{}{open}", name.as_deref().unwrap_or(""));
        for (k, v) in entries {
            s.push('\n');
            s.push_str(&inner);
            let lead = match k {
                Some(k) => format!("{k}: "),
                None => String::new(),
            };
            s.push_str(&lead);
            s.push_str(&v.render(&inner, inner.chars().count() + lead.chars().count()));
            s.push(',');
        }
        s.push('\n');
        s.push_str(indent);
        s.push(close);
        s
    }
}

fn text<'s>(src: &'s str, node: &Node) -> &'s str {
    &src[node.start..node.end]
}

/// An entry to insert: text as it is, or a value to write.
enum Piece {
    Text(String),
    Value(Rendered),
}

/// The walk over the old (`a`) and new (`b`) serialisations and the original (`o`).
struct Ctx<'t> {
    a: &'t str,
    b: &'t str,
    o: &'t str,
    /// The span of every comment of the original.
    comments: &'t [(usize, usize)],
    /// Whether an omitted struct is inserted with only its changed fields.
    minimal: bool,
    /// Whether the edits being made are of a value the old serialisation left out (so that
    /// the original's text stands for the old value, and the defaults are unknown).
    uncertain: bool,
    /// The edits of the original found so far.
    edits: Vec<Edit>,
}

impl Ctx<'_> {
    /// The start of the line holding byte `p` of the original.
    fn line_start(&self, p: usize) -> usize {
        self.o[..p].rfind('\n').map_or(0, |k| k + 1)
    }

    /// The leading whitespace of the line holding byte `p`.
    fn line_indent(&self, p: usize) -> String {
        let s = self.line_start(p);
        self.o[s..]
            .chars()
            .take_while(|c| *c == ' ' || *c == '\t')
            .collect()
    }

    /// The column (in characters, from 0) of byte `p`.
    fn column(&self, p: usize) -> usize {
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
    fn multiline(&self, g: &Group) -> bool {
        let first = g.entries.first().map_or(g.close, |e| e.start);
        self.o[g.open..first].contains('\n')
    }

    /// The indentation of the group's entries.
    fn entry_indent(&self, g: &Group, node: &Node) -> String {
        match g.entries.first() {
            Some(e) if self.multiline(g) => self.line_indent(e.start),
            _ => format!("{}{INDENT}", self.line_indent(node.start)),
        }
    }

    fn push(&mut self, start: usize, end: usize, text: String) {
        self.push_value(start, end, text, None);
    }

    fn push_value(&mut self, start: usize, end: usize, text: String, value: Option<Rendered>) {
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

    /// Replaces the original's value `o` by `b` whole.
    fn replace(&mut self, b: &Node, o: &Node) -> Option<()> {
        let r = Rendered {
            before: String::new(),
            lead: String::new(),
            out: Out::of(self.b, b),
            after: String::new(),
            indent: self.line_indent(o.start),
            column: self.column(o.start),
            multiline: true,
        };
        self.push_value(o.start, o.end, r.text(), Some(r));
        Some(())
    }

    /// Records the edits that turn the original's value `o` (which reads as `a`) into `b`.
    fn diff(&mut self, a: &Node, b: &Node, o: &Node) -> Option<()> {
        if text(self.a, a) == text(self.b, b) {
            return Some(());
        }
        // An option written `Some(…)` in the original stands for its content.
        let a_is_some = a
            .group
            .as_ref()
            .is_some_and(|g| g.name.as_deref() == Some("Some"));
        let o = match &o.group {
            Some(g) if g.name.as_deref() == Some("Some") && g.entries.len() == 1 && !a_is_some => {
                &g.entries[0].value
            }
            _ => o,
        };
        let (Some(ga), Some(gb), Some(go)) = (&a.group, &b.group, &o.group) else {
            return self.replace(b, o);
        };
        if ga.name != gb.name || ga.list != gb.list {
            return self.replace(b, o);
        }
        if ga.is_struct() && gb.is_struct() {
            if !go.is_struct() {
                return self.replace(b, o);
            }
            return self.diff_struct(ga, gb, go, o);
        }
        if go.entries.iter().any(|e| e.key.is_some()) || go.entries.len() != ga.entries.len() {
            return self.replace(b, o);
        }
        if ga.entries.len() == gb.entries.len() {
            for ((ea, eb), eo) in ga.entries.iter().zip(&gb.entries).zip(&go.entries) {
                self.diff(&ea.value, &eb.value, &eo.value)?;
            }
            return Some(());
        }
        if !ga.list {
            return self.replace(b, o);
        }
        self.diff_list(ga, gb, go, o)
    }

    /// Turns the original's value `o` into `b` without the old serialisation to compare with:
    /// a struct field by field (a field the original does not write inserted, one it writes
    /// and `b` does not removed, both optionally), anything else replaced unless it reads the
    /// same.
    fn rewrite(&mut self, b: &Node, o: &Node) -> Option<()> {
        let same = Out::of(self.o, o).flat() == Out::of(self.b, b).flat();
        match (&b.group, &o.group) {
            _ if same => Some(()),
            (Some(gb), Some(go)) if gb.is_struct() && go.is_struct() && gb.name == go.name => {
                for (k, eo) in go.entries.iter().enumerate() {
                    if gb.field(eo.key.as_deref()?).is_none() {
                        self.remove(go, k);
                    }
                }
                let mut inserts = Vec::new();
                for (j, eb) in gb.entries.iter().enumerate() {
                    let key = eb.key.as_deref()?;
                    match go.field(key) {
                        Some(eo) => self.rewrite(&eb.value, &eo.value)?,
                        None => {
                            let after = gb.entries[..j]
                                .iter()
                                .rev()
                                .find_map(|p| go.field_index(p.key.as_deref()?));
                            let entry = self.field_text(go, o, key, Out::of(self.b, &eb.value));
                            inserts.push((after, entry));
                        }
                    }
                }
                self.insert(go, o, inserts);
                Some(())
            }
            _ => self.replace(b, o),
        }
    }

    /// `key: value` for insertion into `g` (the value of `node`), in its layout.
    fn field_text(&self, g: &Group, node: &Node, key: &str, value: Out) -> Piece {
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

    /// The fields of a struct.
    fn diff_struct(&mut self, ga: &Group, gb: &Group, go: &Group, o: &Node) -> Option<()> {
        // Fields the new value no longer writes (an option now none): removed, if written.
        for (k, eo) in go.entries.iter().enumerate() {
            let key = eo.key.as_deref()?;
            if gb.field(key).is_none() && ga.field(key).is_some() {
                self.remove(go, k);
            }
        }
        let mut inserts: Vec<(Option<usize>, Piece)> = Vec::new();
        for (j, eb) in gb.entries.iter().enumerate() {
            let key = eb.key.as_deref()?;
            match (ga.field(key), go.field(key)) {
                (Some(ea), Some(eo)) => self.diff(&ea.value, &eb.value, &eo.value)?,
                // Written in the original although the old value was not serialised.
                (None, Some(eo)) => {
                    let was = std::mem::replace(&mut self.uncertain, true);
                    self.rewrite(&eb.value, &eo.value)?;
                    self.uncertain = was;
                }
                (Some(ea), None) if text(self.a, &ea.value) == text(self.b, &eb.value) => {}
                (ea, None) => {
                    let value = match ea {
                        Some(ea) if self.minimal => {
                            Out::changed(self.a, &ea.value, self.b, &eb.value)
                        }
                        _ => Out::of(self.b, &eb.value),
                    };
                    // After the nearest field before it (in the serialiser's order) written
                    // in the original.
                    let after = gb.entries[..j]
                        .iter()
                        .rev()
                        .find_map(|p| go.field_index(p.key.as_deref()?));
                    inserts.push((after, self.field_text(go, o, key, value)));
                }
            }
        }
        self.insert(go, o, inserts);
        Some(())
    }

    /// The elements of a list whose length changed.
    fn diff_list(&mut self, ga: &Group, gb: &Group, go: &Group, o: &Node) -> Option<()> {
        let (n, m) = (ga.entries.len(), gb.entries.len());
        let same = |i: usize, j: usize| {
            text(self.a, &ga.entries[i].value) == text(self.b, &gb.entries[j].value)
        };
        // The longest common subsequence of equal elements.
        let mut lcs = vec![vec![0usize; m + 1]; n + 1];
        for i in (0..n).rev() {
            for j in (0..m).rev() {
                lcs[i][j] = if same(i, j) {
                    lcs[i + 1][j + 1] + 1
                } else {
                    lcs[i + 1][j].max(lcs[i][j + 1])
                };
            }
        }
        let mut anchors = Vec::new();
        let (mut i, mut j) = (0, 0);
        while i < n && j < m {
            if same(i, j) && lcs[i][j] == lcs[i + 1][j + 1] + 1 {
                anchors.push((i, j));
                i += 1;
                j += 1;
            } else if lcs[i + 1][j] >= lcs[i][j + 1] {
                i += 1;
            } else {
                j += 1;
            }
        }
        anchors.push((n, m));
        let mut inserts: Vec<(Option<usize>, Piece)> = Vec::new();
        let (mut i0, mut j0) = (0, 0);
        for (i1, j1) in anchors {
            let paired = (i1 - i0).min(j1 - j0);
            for t in 0..paired {
                self.diff(
                    &ga.entries[i0 + t].value,
                    &gb.entries[j0 + t].value,
                    &go.entries[i0 + t].value,
                )?;
            }
            for k in i0 + paired..i1 {
                self.remove(go, k);
            }
            let after = (i0 + paired).checked_sub(1);
            for eb in &gb.entries[j0 + paired..j1] {
                let text = self.new_element(ga, go, after, &eb.value)?;
                inserts.push((after, Piece::Text(text)));
            }
            (i0, j0) = (i1 + 1, j1 + 1);
        }
        self.insert(go, o, inserts);
        Some(())
    }

    /// The text of a new list element `b`: the element at `after` (or the first) patched to
    /// it, its comments left out; else (no element, or the comments cannot be taken out) `b`
    /// in full.
    fn new_element(
        &mut self,
        ga: &Group,
        go: &Group,
        after: Option<usize>,
        b: &Node,
    ) -> Option<String> {
        let k = after.unwrap_or(0);
        if let (Some(ea), Some(eo)) = (ga.entries.get(k), go.entries.get(k)) {
            let outer = std::mem::take(&mut self.edits);
            let found = self.diff(&ea.value, b, &eo.value);
            for &(start, end) in self.comments {
                if start >= eo.value.start && end <= eo.value.end {
                    self.uncut(start, end);
                }
            }
            let edits = std::mem::replace(&mut self.edits, outer);
            found?;
            if let Some(text) = apply(text(self.o, &eo.value), eo.value.start, &edits) {
                return Some(text);
            }
        }
        let indent = self.entry_indent(
            go,
            &Node {
                start: go.open,
                end: go.open,
                group: None,
            },
        );
        let value = Out::of(self.b, b);
        Some(if self.multiline(go) {
            value.render(&indent, indent.chars().count())
        } else {
            value.flat()
        })
    }

    /// Removes the comment at `start..end`: with its line if it has one of its own, else with
    /// the spaces before it.
    fn uncut(&mut self, start: usize, end: usize) {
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
    fn remove(&mut self, g: &Group, k: usize) {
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
    fn insert(&mut self, g: &Group, node: &Node, inserts: Vec<(Option<usize>, Piece)>) {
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

#[cfg(test)]
mod tests {
    use super::super::{GroundSite, Satellite, parse};
    use super::*;
    use boresight_core::scenario::schema::Celestial;

    fn missions_dir() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions")
    }

    fn file(name: &str) -> String {
        std::fs::read_to_string(missions_dir().join(name)).unwrap()
    }

    /// Saves `mission` into `original`, checks that it reads back to `mission`, and returns
    /// the text.
    fn saved(original: &str, mission: &Mission) -> String {
        let text = to_ron_preserving(original, mission);
        assert_eq!(&parse(&text, "saved").unwrap(), mission, "{text}");
        text
    }

    /// The lines of `after` not in `before`, by a line diff (longest common subsequence).
    fn changed_lines<'t>(before: &str, after: &'t str) -> Vec<&'t str> {
        let (b, a): (Vec<_>, Vec<_>) = (before.lines().collect(), after.lines().collect());
        let mut lcs = vec![vec![0usize; a.len() + 1]; b.len() + 1];
        for i in (0..b.len()).rev() {
            for j in (0..a.len()).rev() {
                lcs[i][j] = if b[i] == a[j] {
                    lcs[i + 1][j + 1] + 1
                } else {
                    lcs[i + 1][j].max(lcs[i][j + 1])
                };
            }
        }
        let (mut i, mut j, mut added) = (0, 0, Vec::new());
        while j < a.len() {
            if i < b.len() && b[i] == a[j] {
                i += 1;
                j += 1;
            } else if i < b.len() && lcs[i + 1][j] >= lcs[i][j + 1] {
                i += 1;
            } else {
                added.push(a[j]);
                j += 1;
            }
        }
        added
    }

    /// The lines of `before` not in `after`.
    fn removed_lines<'t>(before: &'t str, after: &str) -> Vec<&'t str> {
        changed_lines(after, before)
    }

    fn comments(text: &str) -> Vec<&str> {
        text.lines()
            .filter(|l| l.trim_start().starts_with("//"))
            .collect()
    }

    #[test]
    fn every_mission_file_is_kept_byte_for_byte_when_unchanged() {
        let mut names: Vec<_> = std::fs::read_dir(missions_dir())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .collect();
        names.sort();
        assert!(names.len() > 10);
        for path in names {
            let text = std::fs::read_to_string(&path).unwrap();
            let m = parse(&text, "m").unwrap();
            assert_eq!(saved(&text, &m), text, "{}", path.display());
        }
    }

    #[test]
    fn a_moved_satellite_changes_its_line_only() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        m.satellites[1].position_m = [-80.0, 0.25, -55.5];
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        (name: \"B\", position_m: (-80.0, 0.25, -55.5)),"]
        );
        assert_eq!(
            removed_lines(&text, &out),
            ["        (name: \"B\", position_m: (-86.60254037844386, 0.0, -50.0)),"]
        );
        assert_eq!(comments(&out).len(), 26);
        assert_eq!(comments(&out), comments(&text));
        // One coordinate: one number.
        m.satellites[1].position_m = [-86.60254037844386, 0.0, 1e-17];
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        (name: \"B\", position_m: (-86.60254037844386, 0.0, 1e-17)),"]
        );
    }

    #[test]
    fn a_field_left_to_its_default_is_inserted_beside_its_siblings() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        // In a struct written one field a line.
        m.orbit.ut1_minus_utc_s = -0.25;
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        ut1_minus_utc_s: -0.25,"]
        );
        assert!(removed_lines(&text, &out).is_empty());
        assert!(out.contains("epoch_utc: \"2027-03-21T01:30:00Z\",\n        ut1_minus_utc_s"));
        // A whole section left out: only its changed field.
        let mut m = parse(&text, "m").unwrap();
        m.control.k1 = 0.3;
        let out = saved(&text, &m);
        assert_eq!(changed_lines(&text, &out), ["    control: (k1: 0.3),"]);
        assert!(removed_lines(&text, &out).is_empty());
        // In a struct written on one line: the line, nothing else.
        let mut m = parse(&text, "m").unwrap();
        m.sim.seed = 7;
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["    sim: (duration_s: 3000.0, output_interval_s: 2.0, seed: 7),"]
        );
        assert_eq!(comments(&out), comments(&text));
        // Set back to its default, a field written stays written.
        let mut m = parse(&text, "m").unwrap();
        m.sim.output_interval_s = 10.0;
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["    sim: (duration_s: 3000.0, output_interval_s: 10.0),"]
        );
    }

    #[test]
    fn satellites_added_and_removed_keep_the_others_and_the_comments() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        m.satellites.push(Satellite::at("D", [0.0, 10.0, 0.0]));
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        (name: \"D\", position_m: (0.0, 10.0, 0.0)),"]
        );
        assert!(removed_lines(&text, &out).is_empty());
        assert_eq!(comments(&out), comments(&text));
        // The first one removed.
        let mut m = parse(&text, "m").unwrap();
        m.satellites.remove(0);
        let out = saved(&text, &m);
        assert!(changed_lines(&text, &out).is_empty());
        assert_eq!(
            removed_lines(&text, &out),
            ["        (name: \"A\", position_m: (86.60254037844386, 0.0, -50.0)),"]
        );
        // One removed and one added with fields its neighbour leaves out, in a file that
        // writes a satellite over several lines with comments.
        let text = file("all_fields.ron");
        let mut m = parse(&text, "m").unwrap();
        let mut extra = m.satellites[0].clone();
        extra.name = "echo".into();
        extra.mass_kg = 99.0;
        m.satellites.remove(1);
        m.satellites.push(extra);
        let out = saved(&text, &m);
        let kept: Vec<_> = comments(&text)
            .into_iter()
            .filter(|c| !c.contains("90 degrees about body +x"))
            .collect();
        for c in kept {
            assert!(out.contains(c), "{c} lost:\n{out}");
        }
    }

    #[test]
    fn the_target_changes_kind() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        // A ground site becomes a point fixed in LVLH.
        m.target.ground = None;
        m.target.elevation_mask_deg = None;
        m.target.position_m = Some([100.0, -100.0, 100.0]);
        let out = saved(&text, &m);
        assert!(
            !out.contains("ground:") && !out.contains("elevation_mask_deg"),
            "{out}"
        );
        assert_eq!(
            changed_lines(&text, &out),
            ["        position_m: (100.0, -100.0, 100.0),"]
        );
        assert_eq!(
            removed_lines(&text, &out),
            [
                "        ground: (latitude_deg: 36.37, longitude_deg: 127.36, altitude_m: 80.0),",
                "        elevation_mask_deg: 10.0,"
            ]
        );
        assert_eq!(comments(&out), comments(&text));
        // And a star.
        let mut m = parse(&text, "m").unwrap();
        m.target.ground = None;
        m.target.elevation_mask_deg = None;
        m.target.celestial = Some(Celestial {
            ra_deg: 279.23473,
            dec_deg: 38.78369,
        });
        let out = saved(&text, &m);
        assert!(out.contains("        celestial: (ra_deg: 279.23473, dec_deg: 38.78369),\n"));
        assert_eq!(comments(&out), comments(&text));
        // A star becomes a ground site, in a target written on one line.
        let text = file("star_pointing.ron");
        let mut m = parse(&text, "m").unwrap();
        m.target.celestial = None;
        m.target.ground = Some(GroundSite {
            latitude_deg: 36.37,
            longitude_deg: 127.36,
            altitude_m: 0.0,
        });
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["    target: (name: \"Vega\", ground: (latitude_deg: 36.37, longitude_deg: 127.36)),"]
        );
    }

    #[test]
    fn a_name_with_quotes_and_unicode_is_escaped_in_place() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        m.satellites[2].name = "Ωmega \"the third\" \\ ☄".into();
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        (name: \"Ωmega \\\"the third\\\" \\\\ ☄\", position_m: (0.0, 0.0, 100.0)),"]
        );
        assert_eq!(comments(&out), comments(&text));
    }

    #[test]
    fn a_new_section_is_written_without_its_defaults() {
        use boresight_core::scenario::schema::{Sensors, StarTracker};
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        let gyro = boresight_core::scenario::schema::Gyro {
            dt_s: 1.0,
            ..Default::default()
        };
        m.sensors = Some(Sensors {
            gyro,
            star_trackers: vec![StarTracker::seed2([0.0, 0.0, 1.0])],
        });
        m.wheels.unload = None;
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            [
                "    sensors: (gyro: (dt_s: 1.0), star_trackers: [(reference_direction: (0.0, 0.0, 1.0))]),",
                "    wheels: (unload: None),",
            ]
        );
        assert!(removed_lines(&text, &out).is_empty());
    }

    #[test]
    fn an_enum_variant_change_replaces_the_value() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        m.guidance.structure = boresight_core::guidance::Structure::FixedAt { t_s: 1699.8 };
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["    guidance: (structure: FixedAt(t_s: 1699.8)),"]
        );
    }

    #[test]
    fn edits_to_every_mission_file_keep_its_comments() {
        for entry in std::fs::read_dir(missions_dir()).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|x| x != "ron") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let mut m = parse(&text, "m").unwrap();
            m.name.push_str(" (edited)");
            m.sim.seed += 1;
            m.control.kq[1] *= 1.5;
            m.satellites[0].mass_kg += 1.0;
            let mut extra = m.satellites.last().unwrap().clone();
            extra.name = "extra".into();
            extra.position_m[2] += 7.0;
            m.satellites.push(extra);
            let out = saved(&text, &m);
            assert_eq!(
                comments(&out),
                comments(&text),
                "{}:\n{out}",
                path.display()
            );
            // The new satellite is a copy of the last one's text (its comments left out).
            let added = changed_lines(&text, &out);
            assert!(
                added.iter().any(|l| l.contains("\"extra\"")),
                "{}:\n{out}",
                path.display()
            );
            assert!(added.len() <= 30, "{}:\n{out}", path.display());
        }
    }

    #[test]
    fn edits_of_every_section_are_patched_not_rewritten() {
        use boresight_core::scenario::schema::{
            Drag, Estimator, Magnetic, PerSatellite, Sensors, StarTracker, ThrusterPulse,
        };
        type Edit = (&'static str, fn(&mut Mission));
        let edits: Vec<Edit> = vec![
            ("j2 and drag", |m| {
                m.perturbations.j2 = !m.perturbations.j2;
                m.perturbations.drag = Some(Drag::default());
            }),
            ("no drag, a dipole", |m| {
                m.perturbations.drag = None;
                m.perturbations.magnetic = Some(Magnetic {
                    dipole_am2: [0.1, 0.0, -0.2],
                });
            }),
            ("sensors off", |m| {
                m.sensors = None;
                m.estimator = None;
                m.sensing = None;
            }),
            ("a tracker more", |m| {
                let s = m.sensors.get_or_insert(Sensors {
                    gyro: Default::default(),
                    star_trackers: Vec::new(),
                });
                s.star_trackers.push(StarTracker::seed2([0.0, 0.0, 1.0]));
                s.gyro.dt_s = 1.0;
            }),
            ("estimator", |m| {
                m.estimator.get_or_insert_with(Estimator::default).gate_chi2 = 30.0;
            }),
            ("no unloading", |m| m.wheels.unload = None),
            ("report", |m| {
                m.report.per_satellite = PerSatellite::Worst(2)
            }),
            ("pulses", |m| {
                m.thrusters_pulse = match m.thrusters_pulse {
                    Some(_) => None,
                    None => Some(ThrusterPulse::default()),
                }
            }),
            ("integral", |m| m.control.attitude_integral.ki = 0.0),
            ("description", |m| m.description = String::new()),
            ("outage", |m| {
                if let Some(t) = m.sensors.as_mut().and_then(|s| s.star_trackers.first_mut()) {
                    t.outages_s.push((100.0, 200.0));
                }
            }),
            ("thrusters", |m| {
                let s = &mut m.satellites[0];
                s.thrusters = Some(vec![
                    boresight_core::scenario::schema::Thruster {
                        direction_body: [1.0, 0.0, 0.0],
                        position_body_m: [0.0, 0.5, 0.0],
                        max_thrust_n: 1.0,
                    };
                    2
                ]);
                s.propellant_kg = Some(3.0);
            }),
            ("all but the last satellite removed", |m| {
                m.satellites.drain(..m.satellites.len() - 1);
            }),
        ];
        for entry in std::fs::read_dir(missions_dir()).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|x| x != "ron") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for (what, edit) in &edits {
                let mut m = parse(&text, "m").unwrap();
                edit(&mut m);
                let out = to_ron_preserving(&text, &m);
                assert_eq!(read(&out).as_ref(), Some(&m), "{} {what}", path.display());
                // `to_ron` names every struct; the mission files name none.
                assert!(
                    !out.contains("Orbit("),
                    "{} {what}: fell back\n{out}",
                    path.display()
                );
            }
        }
    }

    #[test]
    fn a_malformed_original_falls_back_to_the_full_text() {
        let m = parse(&file("ground_pass.ron"), "m").unwrap();
        for bad in [
            "",
            "Mission(",
            "Mission(name: \"x\" /* open",
            "not ron at all",
        ] {
            assert_eq!(to_ron_preserving(bad, &m), to_ron(&m));
        }
        assert_eq!(saved("Mission(", &m), to_ron(&m));
    }

    #[test]
    fn the_span_tree_skips_strings_and_comments() {
        let src = "#![enable(implicit_some)]\nM( // a: (\n  a: \"b: ( ]\", /* c: [ /* d */ */ e: [ (f: 'x'), (f: r#\"g\")\"#) ],\n  h: Some(1e-7),\n)";
        let doc = Parser::document(src).unwrap();
        let g = doc.root.group.as_ref().unwrap();
        assert_eq!(g.name.as_deref(), Some("M"));
        let keys: Vec<_> = g.entries.iter().map(|e| e.key.clone().unwrap()).collect();
        assert_eq!(keys, ["a", "e", "h"]);
        let e = g.entries[1].value.group.as_ref().unwrap();
        assert!(e.list && e.entries.len() == 2);
        let f = &e.entries[1].value.group.as_ref().unwrap().entries[0];
        assert_eq!(text(src, &f.value), "r#\"g\")\"#");
        assert_eq!(doc.comments.len(), 2);
        assert!(Parser::document("M(a: 1) x").is_none());
        assert!(Parser::document("M(a: 1 b: 2)").is_none());
    }
}
