//! Where each field of a mission file's RON text starts, so that an error about a field
//! (found by `boresight-core`'s check, after parsing) can name its `file:line:column`.
//!
//! **How.** One pass over the text tracks the nesting of `( … )`, `[ … ]` and `{ … }` and the
//! key being read, skipping strings, raw strings, characters and comments, and records the
//! position of every `key:` under its path in the form `boresight-core`'s `FieldPath` prints
//! (`satellites[1].attitude_q`). Line and column are 1-based, columns in characters.
//!
//! **Limits.** Map keys (`{ … }`) are not tracked. A field left to its default has no position:
//! [`locate`] falls back to its nearest written ancestor, then to the start of the text.

/// One container of the RON text being scanned by [`field_positions`].
enum Frame {
    /// `( … )`: a struct or tuple; the key being read, if any.
    Paren(Option<String>),
    /// `[ … ]`: a list; the index of the element being read.
    List(usize),
    /// `{ … }`: a map (keys are not tracked).
    Map,
}

/// Where every field name of a RON document starts, keyed by its path in the form
/// `serde_path_to_error` prints (`satellites[1].attitude_q`). Strings, raw strings, characters
/// and comments are skipped, so a `name:` inside them does not count.
pub(crate) fn field_positions(text: &str) -> Vec<(String, ron::error::Position)> {
    let chars: Vec<char> = text.chars().collect();
    // 1-based line and column of every character.
    let mut at = Vec::with_capacity(chars.len() + 1);
    let (mut line, mut col) = (1, 1);
    for &c in &chars {
        at.push(ron::error::Position { line, col });
        if c == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
    }
    let is_ident_start = |c: char| c.is_alphabetic() || c == '_';
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let skip_trivia = |mut i: usize| -> usize {
        loop {
            while i < chars.len() && chars[i].is_whitespace() {
                i += 1;
            }
            if chars.get(i) == Some(&'/') && chars.get(i + 1) == Some(&'/') {
                while i < chars.len() && chars[i] != '\n' {
                    i += 1;
                }
            } else if chars.get(i) == Some(&'/') && chars.get(i + 1) == Some(&'*') {
                let mut depth = 0usize;
                while i < chars.len() {
                    if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                        depth += 1;
                        i += 2;
                    } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
            } else {
                return i;
            }
        }
    };
    let mut out = Vec::new();
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let next = skip_trivia(i);
        if next != i {
            i = next;
            continue;
        }
        let c = chars[i];
        match c {
            '"' | '\'' => {
                i += 1;
                while i < chars.len() && chars[i] != c {
                    i += if chars[i] == '\\' { 2 } else { 1 };
                }
                i += 1;
            }
            'r' if matches!(chars.get(i + 1), Some('"') | Some('#')) => {
                let mut j = i + 1;
                while chars.get(j) == Some(&'#') {
                    j += 1;
                }
                let hashes = j - i - 1;
                if chars.get(j) != Some(&'"') {
                    i += 1;
                    continue;
                }
                j += 1;
                while j < chars.len() {
                    if chars[j] == '"' && (1..=hashes).all(|h| chars.get(j + h) == Some(&'#')) {
                        j += 1 + hashes;
                        break;
                    }
                    j += 1;
                }
                i = j;
            }
            '(' => {
                stack.push(Frame::Paren(None));
                i += 1;
            }
            '[' => {
                stack.push(Frame::List(0));
                i += 1;
            }
            '{' => {
                stack.push(Frame::Map);
                i += 1;
            }
            ')' | ']' | '}' => {
                stack.pop();
                i += 1;
            }
            ',' => {
                if let Some(Frame::List(index)) = stack.last_mut() {
                    *index += 1;
                }
                i += 1;
            }
            c if is_ident_start(c) => {
                let start = i;
                while i < chars.len() && is_ident(chars[i]) {
                    i += 1;
                }
                let after = skip_trivia(i);
                let is_key = chars.get(after) == Some(&':') && chars.get(after + 1) != Some(&':');
                if let (true, Some(Frame::Paren(key))) = (is_key, stack.last_mut()) {
                    *key = Some(chars[start..i].iter().collect());
                    let mut path = String::new();
                    for frame in &stack {
                        match frame {
                            Frame::Paren(Some(k)) => {
                                if !path.is_empty() {
                                    path.push('.');
                                }
                                path.push_str(k);
                            }
                            Frame::List(index) => path.push_str(&format!("[{index}]")),
                            Frame::Paren(None) | Frame::Map => {}
                        }
                    }
                    out.push((path, at[start]));
                    i = after + 1;
                }
            }
            _ => i += 1,
        }
    }
    out
}

/// The start of the field `path` in `text`, or of its nearest written ancestor
/// (`control.kq[1]` → `control.kq` → `control`); the start of the text if none is written.
pub fn locate(text: &str, path: &str) -> ron::error::Position {
    let fields = field_positions(text);
    let mut p = path;
    loop {
        if let Some((_, pos)) = fields.iter().find(|(f, _)| f == p) {
            return *pos;
        }
        match p.rfind(['.', '[']) {
            Some(cut) => p = &p[..cut],
            None => {
                return ron::error::Position { line: 1, col: 1 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_positions_skip_strings_and_comments() {
        let text = "M(\n  a: \"b: (\", // c: 1\n  /* d: [ */ e: [ (f: 1), (f: r#\"g: \"#) ],\n)";
        let found: Vec<_> = field_positions(text)
            .into_iter()
            .map(|(p, pos)| (p, pos.line, pos.col))
            .collect();
        assert_eq!(
            found,
            vec![
                ("a".to_string(), 2, 3),
                ("e".to_string(), 3, 14),
                ("e[0].f".to_string(), 3, 20),
                ("e[1].f".to_string(), 3, 28),
            ]
        );
    }
}
