//! Undo and redo: whole-scene snapshots. A scene is small (a few thousand numbers), so copies are
//! cheap and every edit, whatever it touched, undoes the same way.

use gse_core::scene::Scene;

/// The undo and redo stacks.
#[derive(Default)]
pub struct History {
    undo: Vec<Scene>,
    redo: Vec<Scene>,
}

/// How many edits are kept.
const LIMIT: usize = 500;

impl History {
    /// Records the scene as it was before an edit; clears the redo stack.
    pub fn record(&mut self, before: Scene) {
        self.undo.push(before);
        if self.undo.len() > LIMIT {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// The scene to go back to, given the current one.
    pub fn undo(&mut self, current: Scene) -> Option<Scene> {
        let s = self.undo.pop()?;
        self.redo.push(current);
        Some(s)
    }

    /// The scene to go forward to, given the current one.
    pub fn redo(&mut self, current: Scene) -> Option<Scene> {
        let s = self.redo.pop()?;
        self.undo.push(current);
        Some(s)
    }

    /// Whether there is anything to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is anything to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}
