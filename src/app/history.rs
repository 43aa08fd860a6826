//! The edited world's undo and redo history. Every edit records the world before it with
//! [`EditHistory::push`], the one place that caps the history and coalesces a drag into one
//! step.

use crate::world::World;

/// How many edits can be undone.
pub const MAX_UNDO: usize = 200;

/// Worlds before each edit (undo) and after each undone one (redo).
#[derive(Debug, Default)]
pub struct EditHistory {
    undo: Vec<World>,
    redo: Vec<World>,
    /// The key of the edit in progress: consecutive edits with the same key (one drag) make
    /// one undo step.
    coalesce: Option<&'static str>,
}

impl EditHistory {
    /// Records `before`, the world an edit is about to change, unless the edit continues the
    /// last one (the same `coalesce` key); forgets what was undone. Keeps at most
    /// [`MAX_UNDO`] steps.
    pub fn push(&mut self, before: &World, coalesce: Option<&'static str>) {
        if coalesce.is_none() || coalesce != self.coalesce {
            self.undo.push(before.clone());
            if self.undo.len() > MAX_UNDO {
                self.undo.remove(0);
            }
        }
        self.coalesce = coalesce;
        self.redo.clear();
    }

    /// Swaps `current` for the world before the last edit; false when there is none.
    pub fn undo(&mut self, current: &mut World) -> bool {
        let Some(w) = self.undo.pop() else {
            return false;
        };
        self.redo.push(std::mem::replace(current, w));
        self.coalesce = None;
        true
    }

    /// Swaps `current` for the world of the last undone edit; false when there is none.
    pub fn redo(&mut self, current: &mut World) -> bool {
        let Some(w) = self.redo.pop() else {
            return false;
        };
        self.undo.push(std::mem::replace(current, w));
        self.coalesce = None;
        true
    }

    /// Ends the coalesced edit in progress (the mouse was released).
    pub fn end_edit(&mut self) {
        self.coalesce = None;
    }

    /// The key of the coalesced edit in progress.
    pub fn coalescing(&self) -> Option<&'static str> {
        self.coalesce
    }

    /// Forgets everything (a new world was loaded).
    pub fn clear(&mut self) {
        *self = Self::default();
    }

    /// Whether there is an edit to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is an undone edit to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// How many edits can be undone.
    pub fn undo_steps(&self) -> usize {
        self.undo.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(name: &str) -> World {
        let mut w = crate::app::DpnaApp::default_world();
        w.name = name.into();
        w
    }

    #[test]
    fn a_drag_is_one_step_and_the_history_is_capped() {
        let mut h = EditHistory::default();
        let mut current = world("a");
        h.push(&current, Some("drag"));
        current.name = "b".into();
        h.push(&current, Some("drag"));
        current.name = "c".into();
        assert_eq!(h.undo_steps(), 1, "one drag, one step");
        assert!(h.undo(&mut current));
        assert_eq!(current.name, "a");
        assert!(h.redo(&mut current) && current.name == "c");
        for i in 0..MAX_UNDO + 50 {
            h.push(&current, None);
            current.name = format!("{i}");
        }
        assert_eq!(h.undo_steps(), MAX_UNDO);
        h.push(&current, Some("goal"));
        h.push(&current, Some("goal"));
        assert_eq!(
            h.undo_steps(),
            MAX_UNDO,
            "a goal drag is capped like every edit"
        );
        assert!(!h.can_redo());
    }
}
