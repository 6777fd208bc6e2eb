//! Where each field of a mission file's RON text starts, so that an error about a field
//! (found by `boresight-core`'s check, after parsing) can name its `file:line:column`.
//!
//! **How.** One pass over the text tracks the nesting of `( … )`, `[ … ]` and `{ … }` and the
//! key being read, skipping strings, raw strings, characters and comments, and records the
//! position of every `key:` under its path in the form `boresight-core`'s `FieldPath` prints
//! (`satellites[1].attitude_q`), and of every tuple element (`control.kq[1]`). Line
//! and column are 1-based, columns in characters.
//!
//! **Limits.** Map keys (`{ … }`) are not tracked. A field left to its default has no position:
//! [`locate`] falls back to its nearest written ancestor, then to the start of the text.

/// One container of the RON text being scanned by [`field_positions`].
enum Frame {
    /// `( … )`: a struct or tuple; the key being read, if any, and the element's index.
    Paren(Option<String>, usize),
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
    let mut element = false;
    let mut i = 0;
    while i < chars.len() {
        let next = skip_trivia(i);
        if next != i {
            i = next;
            continue;
        }
        let c = chars[i];
        // The first character of a tuple element: where `path[index]` starts. (A list
        // element's error points at the list's field, which names the list.)
        if std::mem::take(&mut element)
            && !matches!(c, ')' | ']' | '}')
            && let Some(Frame::Paren(None, index)) = stack.last()
        {
            out.push((format!("{}[{index}]", path_of(&stack)), at[i]));
        }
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
                stack.push(Frame::Paren(None, 0));
                element = true;
                i += 1;
            }
            '[' => {
                stack.push(Frame::List(0));
                element = true;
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
                match stack.last_mut() {
                    Some(Frame::List(index)) | Some(Frame::Paren(None, index)) => *index += 1,
                    _ => {}
                }
                element = true;
                i += 1;
            }
            c if is_ident_start(c) => {
                let start = i;
                while i < chars.len() && is_ident(chars[i]) {
                    i += 1;
                }
                let after = skip_trivia(i);
                let is_key = chars.get(after) == Some(&':') && chars.get(after + 1) != Some(&':');
                if let (true, Some(Frame::Paren(key, _))) = (is_key, stack.last_mut()) {
                    *key = Some(chars[start..i].iter().collect());
                    out.push((path_of(&stack), at[start]));
                    i = after + 1;
                }
            }
            _ => i += 1,
        }
    }
    out
}

/// The path of the innermost field or element being read, as `FieldPath` prints it.
fn path_of(stack: &[Frame]) -> String {
    let mut path = String::new();
    for frame in stack {
        match frame {
            Frame::Paren(Some(k), _) => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Frame::List(index) => path.push_str(&format!("[{index}]")),
            Frame::Paren(None, _) | Frame::Map => {}
        }
    }
    path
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
        let all: Vec<_> = field_positions(text)
            .into_iter()
            .map(|(p, pos)| (p, pos.line, pos.col))
            .collect();
        // The fields (the elements are checked below).
        let found: Vec<_> = all
            .iter()
            .filter(|(p, ..)| !p.ends_with(']'))
            .cloned()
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

    #[test]
    fn tuple_elements_are_located_at_their_value() {
        let text = "M(
    control: (kw: (2.0, 2.0, -2.0)),
)";
        assert_eq!(
            locate(text, "control.kw[2]"),
            ron::error::Position { line: 2, col: 30 }
        );
        assert_eq!(
            locate(text, "control.kw"),
            ron::error::Position { line: 2, col: 15 }
        );
    }
}
