//! The command panel's own view state: how far it is scrolled.
//!
//! **Units.** Rows. **Limits.** Data only; the drawing clamps the offset to the content.

/// The command panel's scroll position.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CommandView {
    /// Rows scrolled past at the top (PgDn and PgUp while the panel has the focus; back to the
    /// top when the selection changes).
    pub scroll: u16,
    /// The selection the offset is for.
    pub selected: usize,
    /// The rows that did not fit when it was last drawn (the drawing records it: how far the
    /// panel scrolls depends on the terminal).
    pub hidden: std::cell::Cell<u16>,
}

impl CommandView {
    /// The offset for `selected`: 0 for another selection than the one scrolled.
    pub fn offset(&self, selected: usize) -> u16 {
        if self.selected == selected {
            self.scroll
        } else {
            0
        }
    }
}
