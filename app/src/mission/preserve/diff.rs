//! The walk over the old and new serialisations, the original's span tree alongside: where
//! they differ, and which edit of the original makes the difference — a value patched in
//! place, a field inserted or removed, a list matched element by element (longest common
//! subsequence), or a value replaced whole.
//!
//! **Limits.** A value whose shape differs (another enum variant, a tuple of another
//! length) is replaced whole, its comments lost. The walk gives up (`None`) where the
//! original's tree does not match the old serialisation's.

use super::patch::{Ctx, Piece, apply};
use super::render::{Out, Rendered};
use super::tree::{Group, Node, text};

impl Ctx<'_> {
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
    pub(super) fn diff(&mut self, a: &Node, b: &Node, o: &Node) -> Option<()> {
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
}
