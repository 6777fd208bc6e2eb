//! The one line of text a prompt edits, with a cursor, as a shell's line editor behaves.
//!
//! A prompt that opens filled with the current value opens with it **selected**: the first
//! character typed replaces it, Backspace or Delete clears it, and a movement key (←, →, Home,
//! End) keeps it and puts the cursor there. The keys: ← →, Home End (and Ctrl-A Ctrl-E),
//! Backspace Delete, Ctrl-U (delete to the start), Ctrl-K (delete to the end), Ctrl-W (delete
//! the word before the cursor: a run of spaces, then of anything but spaces and commas).
//!
//! **Units.** Positions count characters (`char`s), not bytes, so `°`, `″` and names in any
//! script edit as one character each. Widths are terminal columns, one per character (the
//! prompts' texts are numbers, names and paths).

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// One editing action, from a key ([`Edit::from_key`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edit {
    /// Type a character at the cursor (replacing a selection).
    Insert(char),
    /// Delete the character before the cursor (or the selection).
    Backspace,
    /// Delete the character under the cursor (or the selection).
    Delete,
    /// Cursor one character left.
    Left,
    /// Cursor one character right.
    Right,
    /// Cursor to the start.
    Home,
    /// Cursor to the end.
    End,
    /// Delete from the start to the cursor (Ctrl-U).
    DeleteToStart,
    /// Delete from the cursor to the end (Ctrl-K).
    DeleteToEnd,
    /// Delete the word before the cursor (Ctrl-W).
    DeleteWord,
}

impl Edit {
    /// The editing action of a key, if it is one; a key with Ctrl that is not an editing
    /// shortcut is none (it must not type its letter).
    pub fn from_key(key: KeyEvent) -> Option<Edit> {
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        Some(match key.code {
            KeyCode::Char('u') if ctrl => Edit::DeleteToStart,
            KeyCode::Char('k') if ctrl => Edit::DeleteToEnd,
            KeyCode::Char('w') if ctrl => Edit::DeleteWord,
            KeyCode::Char('a') if ctrl => Edit::Home,
            KeyCode::Char('e') if ctrl => Edit::End,
            KeyCode::Char('h') if ctrl => Edit::Backspace,
            KeyCode::Char(_) if ctrl || key.modifiers.contains(KeyModifiers::ALT) => return None,
            KeyCode::Char(c) if !c.is_control() => Edit::Insert(c),
            KeyCode::Backspace => Edit::Backspace,
            KeyCode::Delete => Edit::Delete,
            KeyCode::Left => Edit::Left,
            KeyCode::Right => Edit::Right,
            KeyCode::Home => Edit::Home,
            KeyCode::End => Edit::End,
            _ => return None,
        })
    }
}

/// A line of text with a cursor and, when it was filled in, a selection of all of it.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LineEdit {
    chars: Vec<char>,
    /// Characters before the cursor.
    cursor: usize,
    /// Whether the whole text is selected (a prefilled value not yet touched).
    selected: bool,
}

impl LineEdit {
    /// An empty line.
    pub fn new() -> LineEdit {
        LineEdit::default()
    }

    /// A line holding `text`, selected, the cursor at its end.
    pub fn filled(text: &str) -> LineEdit {
        let chars: Vec<char> = text.chars().collect();
        LineEdit {
            cursor: chars.len(),
            selected: !chars.is_empty(),
            chars,
        }
    }

    /// The text.
    pub fn text(&self) -> String {
        self.chars.iter().collect()
    }

    /// Whether the whole text is selected.
    pub fn is_selected(&self) -> bool {
        self.selected
    }

    /// The cursor's position in characters.
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    /// Applies one editing action.
    pub fn apply(&mut self, edit: Edit) {
        let was_selected = std::mem::take(&mut self.selected);
        let n = self.chars.len();
        match edit {
            Edit::Insert(c) => {
                if was_selected {
                    self.clear();
                }
                self.chars.insert(self.cursor, c);
                self.cursor += 1;
            }
            Edit::Backspace | Edit::Delete if was_selected => self.clear(),
            Edit::Backspace if self.cursor > 0 => {
                self.cursor -= 1;
                self.chars.remove(self.cursor);
            }
            Edit::Delete if self.cursor < n => {
                self.chars.remove(self.cursor);
            }
            Edit::Backspace | Edit::Delete => {}
            Edit::Left => self.cursor = self.cursor.saturating_sub(1),
            Edit::Right => self.cursor = (self.cursor + 1).min(n),
            Edit::Home => self.cursor = 0,
            Edit::End => self.cursor = n,
            Edit::DeleteToStart => {
                self.chars.drain(..self.cursor);
                self.cursor = 0;
            }
            Edit::DeleteToEnd => self.chars.truncate(self.cursor),
            Edit::DeleteWord => {
                let is_space = |c: char| c.is_whitespace();
                let is_word = |c: char| !c.is_whitespace() && c != ',';
                let mut start = self.cursor;
                while start > 0 && is_space(self.chars[start - 1]) {
                    start -= 1;
                }
                let word_end = start;
                while start > 0 && is_word(self.chars[start - 1]) {
                    start -= 1;
                }
                // A lone separator (a comma) goes on its own.
                if start == word_end && start > 0 {
                    start -= 1;
                }
                self.chars.drain(start..self.cursor);
                self.cursor = start;
            }
        }
    }

    fn clear(&mut self) {
        self.chars.clear();
        self.cursor = 0;
    }

    /// What to draw in `width` columns (at least 1): the text before the cursor, the character
    /// under it (a space at the end) and the text after it, scrolled so the cursor shows.
    pub fn visible(&self, width: usize) -> (String, char, String) {
        let width = width.max(1);
        // The first character shown: as far left as keeps the cursor's column in view.
        let first = (self.cursor + 1).saturating_sub(width);
        let before: String = self.chars[first..self.cursor].iter().collect();
        let under = self.chars.get(self.cursor).copied().unwrap_or(' ');
        let room = width - (self.cursor - first) - 1;
        let after: String = self.chars.iter().skip(self.cursor + 1).take(room).collect();
        (before, under, after)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn typed(line: &mut LineEdit, text: &str) {
        for c in text.chars() {
            line.apply(Edit::Insert(c));
        }
    }

    fn key(code: KeyCode, modifiers: KeyModifiers) -> Option<Edit> {
        Edit::from_key(KeyEvent::new(code, modifiers))
    }

    #[test]
    fn a_prefilled_value_is_replaced_by_the_first_character_typed() {
        // The README's example: `T` opens on the preview time; typing `m1` gives "m1", not
        // "0m1".
        let mut line = LineEdit::filled("0");
        assert!(line.is_selected());
        typed(&mut line, "m1");
        assert_eq!(line.text(), "m1");
        assert!(!line.is_selected());

        let mut line = LineEdit::filled("1476.5227007865906");
        line.apply(Edit::Backspace);
        assert_eq!(line.text(), "");
    }

    #[test]
    fn moving_keeps_a_prefilled_value_and_edits_where_the_cursor_is() {
        let mut line = LineEdit::filled("10, 20, 30");
        line.apply(Edit::Home);
        assert!(!line.is_selected());
        line.apply(Edit::Right);
        typed(&mut line, "5");
        assert_eq!(line.text(), "150, 20, 30");
        line.apply(Edit::End);
        line.apply(Edit::Backspace);
        assert_eq!(line.text(), "150, 20, 3");
        line.apply(Edit::Left);
        line.apply(Edit::Delete);
        assert_eq!(line.text(), "150, 20, ");
        assert_eq!(line.cursor(), 9);
    }

    #[test]
    fn ctrl_u_w_and_k_delete_as_in_a_shell() {
        let mut line = LineEdit::filled("1, 2.5, 300");
        line.apply(Edit::End);
        line.apply(Edit::DeleteWord);
        assert_eq!(line.text(), "1, 2.5, ");
        line.apply(Edit::DeleteWord);
        assert_eq!(line.text(), "1, 2.5");
        line.apply(Edit::DeleteWord);
        assert_eq!(line.text(), "1, ");
        line.apply(Edit::DeleteWord);
        assert_eq!(line.text(), "1");
        typed(&mut line, "0 s");
        line.apply(Edit::Left);
        line.apply(Edit::Left);
        line.apply(Edit::DeleteToEnd);
        assert_eq!(line.text(), "10");
        line.apply(Edit::DeleteToStart);
        assert_eq!((line.text().as_str(), line.cursor()), ("", 0));
    }

    #[test]
    fn keys_map_to_edits_and_ctrl_letters_never_type() {
        let none = KeyModifiers::NONE;
        let ctrl = KeyModifiers::CONTROL;
        assert_eq!(key(KeyCode::Char('u'), ctrl), Some(Edit::DeleteToStart));
        assert_eq!(key(KeyCode::Char('w'), ctrl), Some(Edit::DeleteWord));
        assert_eq!(key(KeyCode::Home, none), Some(Edit::Home));
        assert_eq!(key(KeyCode::Left, none), Some(Edit::Left));
        assert_eq!(key(KeyCode::Char('x'), ctrl), None);
        assert_eq!(
            key(KeyCode::Char('x'), KeyModifiers::SHIFT),
            Some(Edit::Insert('x'))
        );
        assert_eq!(key(KeyCode::Enter, none), None);
    }

    #[test]
    fn characters_not_bytes() {
        let mut line = LineEdit::filled("Ωmega°");
        line.apply(Edit::End);
        line.apply(Edit::Backspace);
        line.apply(Edit::Home);
        line.apply(Edit::Delete);
        assert_eq!(line.text(), "mega");
    }

    #[test]
    fn the_visible_part_keeps_the_cursor_in_view() {
        let mut line = LineEdit::new();
        typed(&mut line, "abcdefghij");
        assert_eq!(line.visible(4), ("hij".to_string(), ' ', String::new()));
        line.apply(Edit::Home);
        assert_eq!(line.visible(4), (String::new(), 'a', "bcd".to_string()));
        line.apply(Edit::Right);
        line.apply(Edit::Right);
        assert_eq!(
            line.visible(20),
            ("ab".to_string(), 'c', "defghij".to_string())
        );
        assert_eq!(line.visible(0).1, 'c');
    }
}
