//! The span tree of a RON text: the byte span of every value and, for a struct, tuple, list
//! or named value (`Some(…)`, an enum variant), its entries, with the span of every comment;
//! read by a recursive-descent parser.
//!
//! **Limits.** Only the syntax is read: numbers, strings, characters and identifiers are
//! atoms, and a map (`{ … }`) is one atom too. Strings, raw strings, characters and (nested)
//! comments are skipped. A text with anything after its one value, entries without a comma
//! between them, or a bracket, string or comment left open does not parse.

/// A RON value in some text: its byte span and, for `( … )` and `[ … ]`, its entries.
#[derive(Debug)]
pub(super) struct Node {
    /// The first byte of the value (of its name, for a named value).
    pub(super) start: usize,
    /// One past its last byte.
    pub(super) end: usize,
    /// The bracketed part, if any; `None` for an atom.
    pub(super) group: Option<Group>,
}

/// A struct, tuple, list or named value (`Some(…)`, an enum variant).
#[derive(Debug)]
pub(super) struct Group {
    /// The identifier before the bracket, if any.
    pub(super) name: Option<String>,
    /// `[ … ]` rather than `( … )`.
    pub(super) list: bool,
    /// The byte after the opening bracket.
    pub(super) open: usize,
    /// The byte of the closing bracket.
    pub(super) close: usize,
    /// The fields or elements, in order.
    pub(super) entries: Vec<Entry>,
}

/// One field (`key: value`) or element of a [`Group`].
#[derive(Debug)]
pub(super) struct Entry {
    /// The field's name; `None` for a tuple or list element.
    pub(super) key: Option<String>,
    /// The first byte of the entry (of the key, for a field).
    pub(super) start: usize,
    /// The value.
    pub(super) value: Node,
    /// The byte of the comma after it, if any.
    pub(super) comma: Option<usize>,
}

impl Entry {
    /// One past the entry and its comma.
    pub(super) fn end(&self) -> usize {
        self.comma.map_or(self.value.end, |c| c + 1)
    }
}

impl Group {
    /// Whether the entries are fields (an empty `()` counts as a struct too).
    pub(super) fn is_struct(&self) -> bool {
        !self.list && self.entries.iter().all(|e| e.key.is_some())
    }

    /// The entry named `key`.
    pub(super) fn field(&self, key: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.key.as_deref() == Some(key))
    }

    /// The index of the entry named `key`.
    pub(super) fn field_index(&self, key: &str) -> Option<usize> {
        self.entries
            .iter()
            .position(|e| e.key.as_deref() == Some(key))
    }
}

/// A parsed RON document: its value and its comments.
pub(super) struct Document {
    /// The top-level value.
    pub(super) root: Node,
    /// The span of every comment, in order.
    pub(super) comments: Vec<(usize, usize)>,
}

/// A recursive-descent reader of RON's value syntax, keeping spans.
pub(super) struct Parser<'a> {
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
    pub(super) fn document(text: &'a str) -> Option<Document> {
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

/// The text of `node` in `src`.
pub(super) fn text<'s>(src: &'s str, node: &Node) -> &'s str {
    &src[node.start..node.end]
}

#[cfg(test)]
mod tests {
    use super::*;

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
