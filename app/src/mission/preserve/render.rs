//! Writing a value into the text: [`Out`], a value of a serialisation (as it is, or a struct
//! with only the fields that changed), and [`Rendered`], one placed in the original with what
//! goes before and after it, on one line or one entry a line.
//!
//! **Limits.** A value is split over lines only when it would pass [`WIDTH`] columns, each
//! entry [`INDENT`] beyond the value's line. An `Out` holds no comments: a value written
//! from it has none.

use super::tree::{Node, text};

/// One level of indentation in new lines.
pub(super) const INDENT: &str = "    ";
/// New values longer than this (with what precedes them on their line) are split, one entry
/// a line.
const WIDTH: usize = 100;

/// A written value: `before`, `lead`, the value, `after`.
#[derive(Clone, Debug)]
pub(super) struct Rendered {
    pub(super) before: String,
    pub(super) lead: String,
    pub(super) out: Out,
    pub(super) after: String,
    /// The indentation of the value's line, and its column.
    pub(super) indent: String,
    pub(super) column: usize,
    /// Whether the value may be split over lines.
    pub(super) multiline: bool,
}

impl Rendered {
    pub(super) fn text(&self) -> String {
        let value = if self.multiline {
            self.out.render(&self.indent, self.column)
        } else {
            self.out.flat()
        };
        format!("{}{}{value}{}", self.before, self.lead, self.after)
    }
}

/// A value to write: an atom's text, or a bracketed group of entries.
#[derive(Clone, Debug)]
pub(super) enum Out {
    Atom(String),
    Group {
        name: Option<String>,
        list: bool,
        entries: Vec<(Option<String>, Out)>,
    },
}

impl Out {
    /// The value in `src` as it is.
    pub(super) fn of(src: &str, node: &Node) -> Out {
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
    pub(super) fn changed(a_src: &str, a: &Node, b_src: &str, b: &Node) -> Out {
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

    /// On one line, with a space after every `:` and `,`.
    pub(super) fn flat(&self) -> String {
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
    pub(super) fn render(&self, indent: &str, column: usize) -> String {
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
