//! Keys and mouse buttons: what each does in movement and interaction mode
//! (the README's controls table).

use winit::event::MouseButton;
use winit::keyboard::KeyCode;

use super::App;
use crate::hook::Mode;
use crate::picking::{Drag, pick};

impl App {
    pub(super) fn on_key(&mut self, code: KeyCode, pressed: bool, repeat: bool) {
        let i = &mut self.input;
        match code {
            KeyCode::KeyW => i.forward = pressed,
            KeyCode::KeyS => i.back = pressed,
            KeyCode::KeyA => i.left = pressed,
            KeyCode::KeyD => i.right = pressed,
            KeyCode::Space | KeyCode::KeyE => i.up = pressed,
            KeyCode::ShiftLeft | KeyCode::ShiftRight | KeyCode::KeyQ => i.down = pressed,
            KeyCode::ControlLeft | KeyCode::ControlRight => i.fast = pressed,
            KeyCode::ArrowLeft => i.turn_left = pressed,
            KeyCode::ArrowRight => i.turn_right = pressed,
            KeyCode::ArrowUp => i.turn_up = pressed,
            KeyCode::ArrowDown => i.turn_down = pressed,
            KeyCode::KeyF => self.game.interaction.pouring = pressed,
            _ => {}
        }
        if !pressed || repeat {
            return;
        }
        match code {
            KeyCode::Tab => self.set_mode(self.game.interaction.mode.toggled()),
            KeyCode::Escape => self.capture_cursor(false),
            KeyCode::Equal | KeyCode::NumpadAdd => {
                self.game.camera.speed = (self.game.camera.speed * 1.25).min(50.0)
            }
            KeyCode::Minus | KeyCode::NumpadSubtract => {
                self.game.camera.speed = (self.game.camera.speed / 1.25).max(0.05)
            }
            KeyCode::PageUp => self.switch_relative(-1),
            KeyCode::PageDown => self.switch_relative(1),
            KeyCode::KeyR => self.switch_level(self.game.level_path.clone()),
            KeyCode::KeyH | KeyCode::F1 => self.show_help = !self.show_help,
            _ => {
                if let Some(n) = digit(code) {
                    self.switch_numbered(n);
                }
            }
        }
    }

    pub(super) fn on_mouse_button(&mut self, button: MouseButton, pressed: bool) {
        match button {
            MouseButton::Left => self.game.interaction.left_down = pressed,
            MouseButton::Right => self.game.interaction.right_down = pressed,
            _ => {}
        }
        if button != MouseButton::Left {
            return;
        }
        match self.game.interaction.mode {
            Mode::Movement => {
                if pressed && !self.captured {
                    self.capture_cursor(true);
                }
            }
            Mode::Interaction => {
                if !pressed {
                    self.end_drag();
                    return;
                }
                let Some(ray) = self.cursor_ray() else { return };
                let scene = &mut self.game.scene;
                match pick(scene, &ray) {
                    Some((id, t)) => {
                        scene.highlighted = Some(id);
                        if scene.get(id).is_some_and(|e| e.movable) {
                            self.drag = Drag::start(scene, id, &ray, t, self.game.camera.forward());
                            self.game.interaction.dragging = Some(id);
                        }
                    }
                    None => scene.highlighted = None,
                }
            }
        }
    }
}

fn digit(code: KeyCode) -> Option<usize> {
    Some(match code {
        KeyCode::Digit1 | KeyCode::Numpad1 => 1,
        KeyCode::Digit2 | KeyCode::Numpad2 => 2,
        KeyCode::Digit3 | KeyCode::Numpad3 => 3,
        KeyCode::Digit4 | KeyCode::Numpad4 => 4,
        KeyCode::Digit5 | KeyCode::Numpad5 => 5,
        KeyCode::Digit6 | KeyCode::Numpad6 => 6,
        KeyCode::Digit7 | KeyCode::Numpad7 => 7,
        KeyCode::Digit8 | KeyCode::Numpad8 => 8,
        KeyCode::Digit9 | KeyCode::Numpad9 => 9,
        _ => return None,
    })
}
