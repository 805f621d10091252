//! Level switching in the window: reload, next and previous, by number.
//! A level that fails to load leaves the current one running.

use std::path::PathBuf;

use super::App;
use crate::level::available_levels;

impl App {
    /// Switches to a level file; on error the current level keeps running.
    pub(super) fn switch_level(&mut self, path: PathBuf) {
        let Some(gfx) = &self.gfx else { return };
        match self.game.switch_to(&path, &gfx.device, &gfx.queue) {
            Ok(()) => {
                self.drag = None;
                gfx.window.set_title(&format!(
                    "Onde — {}",
                    crate::level::printable(&self.game.level.name)
                ));
                let text = match &self.game.hook_error {
                    Some(e) => (
                        format!(
                            "loaded {}, but the fluid failed: {e}",
                            crate::level::shown(&path)
                        ),
                        true,
                    ),
                    None => (format!("loaded {}", crate::level::shown(&path)), false),
                };
                self.set_message(text.0, text.1);
            }
            Err(e) => self.set_message(format!("{e} (keeping the current level)"), true),
        }
    }

    /// The current level's place among [`available_levels`], if it is one
    /// of them.
    pub(super) fn level_slot(&self) -> Option<(usize, usize)> {
        let levels = available_levels();
        let current = &self.game.level_path;
        let canonical = std::fs::canonicalize(current).ok();
        let i = levels.iter().position(|(_, p)| {
            p == current || (canonical.is_some() && std::fs::canonicalize(p).ok() == canonical)
        })?;
        Some((i + 1, levels.len()))
    }

    pub(super) fn switch_relative(&mut self, step: isize) {
        let levels = available_levels();
        if levels.is_empty() {
            self.set_message("no levels found".into(), true);
            return;
        }
        let n = levels.len() as isize;
        let i = match self.level_slot() {
            Some((slot, _)) => (slot as isize - 1 + step).rem_euclid(n),
            None => 0,
        };
        self.switch_level(levels[i as usize].1.clone());
    }

    pub(super) fn switch_numbered(&mut self, number: usize) {
        let levels = available_levels();
        match levels.get(number - 1) {
            Some((_, p)) => self.switch_level(p.clone()),
            None => self.set_message(
                format!("no level {number}: there are {}", levels.len()),
                true,
            ),
        }
    }
}
