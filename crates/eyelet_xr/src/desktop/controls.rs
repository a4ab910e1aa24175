//! Keyboard and mouse as a headset: the flatscreen head walks with WASD (Q/E or Space/Ctrl
//! for down/up), looks with the mouse, and the mouse buttons are the right hand's trigger
//! (left button) and squeeze (right button). Tab or V toggles what the window shows.
//!
//! Pure: winit events in, a head pose and button states out, so it is tested by feeding it
//! events, with no window.

use glam::{DQuat, DVec3};
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::keyboard::{KeyCode, PhysicalKey};

use crate::Pose;

/// The steepest the head looks up or down, radians (just short of straight, where yaw would
/// be undefined).
const MAX_PITCH: f64 = 1.55;

/// What the keys and mouse do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlSettings {
    /// Walking speed, metres per second.
    pub speed: f64,
    /// Mouse look, radians per pixel the cursor moves.
    pub look_per_pixel: f64,
}

impl Default for ControlSettings {
    /// 1.5 m/s (a brisk walk) and 0.004 rad per pixel (a 400-pixel sweep turns ~90°).
    fn default() -> Self {
        Self {
            speed: 1.5,
            look_per_pixel: 0.004,
        }
    }
}

/// What an event asks of the window, beyond moving the head.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// Cycle the view: left eye, right eye, both side by side.
    ToggleView,
}

/// The keys that move the head, as a direction in the head's yaw frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Held {
    forward: bool,
    back: bool,
    left: bool,
    right: bool,
    up: bool,
    down: bool,
}

/// The state keyboard and mouse drive: the head's position and yaw/pitch, the keys held,
/// and the mouse buttons.
///
/// The orientation is rebuilt from yaw and pitch each time (never chained from deltas), so
/// it stays normalized however long the session runs.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyboardMouse {
    settings: ControlSettings,
    position: DVec3,
    /// Radians about +Y (positive turns left, towards −X).
    yaw: f64,
    /// Radians about the head's +X (positive looks up), within ±[`MAX_PITCH`].
    pitch: f64,
    held: Held,
    /// The last cursor position seen in the window, pixels; `None` after it left.
    cursor: Option<(f64, f64)>,
    /// Cursor travel not yet turned into look, pixels.
    look: (f64, f64),
    /// Left and right mouse buttons.
    buttons: [bool; 2],
}

impl KeyboardMouse {
    /// Standing at `start` (its yaw and pitch are kept, any roll dropped).
    #[must_use]
    pub fn new(start: Pose, settings: ControlSettings) -> Self {
        let forward = start.forward();
        let yaw = (-forward.x).atan2(-forward.z);
        let pitch = forward
            .y
            .clamp(-1.0, 1.0)
            .asin()
            .clamp(-MAX_PITCH, MAX_PITCH);
        Self {
            settings,
            position: start.position,
            yaw,
            pitch,
            held: Held::default(),
            cursor: None,
            look: (0.0, 0.0),
            buttons: [false; 2],
        }
    }

    /// Feeds a window event: keys, cursor motion, mouse buttons, focus. Returns the command
    /// it asks for, if any. Losing focus releases every key and button (their releases go
    /// to another window); entering the window or gaining focus re-anchors the cursor, so
    /// the head does not jump by where the pointer was meanwhile.
    pub fn window_event(&mut self, event: &WindowEvent) -> Option<Command> {
        match event {
            WindowEvent::KeyboardInput { event, .. } => {
                self.key(event.physical_key, event.state, event.repeat)
            }
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor_moved(position.x, position.y);
                None
            }
            // Travel outside the window, or before it had focus, is no look: the next
            // position inside only anchors (the pointer may enter far from where it left).
            WindowEvent::CursorLeft { .. }
            | WindowEvent::CursorEntered { .. }
            | WindowEvent::Focused(true) => {
                self.cursor = None;
                None
            }
            WindowEvent::MouseInput { state, button, .. } => {
                self.mouse_button(*button, *state);
                None
            }
            WindowEvent::Focused(false) => {
                self.held = Held::default();
                self.buttons = [false; 2];
                self.cursor = None;
                None
            }
            _ => None,
        }
    }

    /// A key went down or up (`repeat`: the key is held and the system repeats it).
    pub fn key(&mut self, key: PhysicalKey, state: ElementState, repeat: bool) -> Option<Command> {
        let PhysicalKey::Code(code) = key else {
            return None;
        };
        let down = state == ElementState::Pressed;
        let held = &mut self.held;
        match code {
            KeyCode::KeyW | KeyCode::ArrowUp => held.forward = down,
            KeyCode::KeyS | KeyCode::ArrowDown => held.back = down,
            KeyCode::KeyA | KeyCode::ArrowLeft => held.left = down,
            KeyCode::KeyD | KeyCode::ArrowRight => held.right = down,
            KeyCode::KeyE | KeyCode::Space => held.up = down,
            KeyCode::KeyQ | KeyCode::ControlLeft | KeyCode::ControlRight => held.down = down,
            KeyCode::Tab | KeyCode::KeyV if down && !repeat => return Some(Command::ToggleView),
            _ => {}
        }
        None
    }

    /// The cursor moved to `(x, y)` pixels in the window: its travel since the last position
    /// turns the head (right turns right, down looks down).
    pub fn cursor_moved(&mut self, x: f64, y: f64) {
        if let Some((px, py)) = self.cursor {
            self.look.0 += x - px;
            self.look.1 += y - py;
        }
        self.cursor = Some((x, y));
    }

    /// Relative mouse motion (a grabbed cursor's raw device motion), pixels.
    pub fn mouse_motion(&mut self, dx: f64, dy: f64) {
        self.look.0 += dx;
        self.look.1 += dy;
    }

    /// A mouse button went down or up: left is the trigger, right the squeeze.
    pub fn mouse_button(&mut self, button: MouseButton, state: ElementState) {
        let down = state == ElementState::Pressed;
        match button {
            MouseButton::Left => self.buttons[0] = down,
            MouseButton::Right => self.buttons[1] = down,
            _ => {}
        }
    }

    /// Advances `dt` seconds: applies the mouse travel since the last call, then walks at
    /// the set speed along the held keys (forward and sideways in the horizontal plane of the
    /// head's yaw, up and down along world +Y; diagonals are not faster). Returns the head.
    /// A negative or non-finite `dt` walks nowhere.
    pub fn advance(&mut self, dt: f64) -> Pose {
        let (dx, dy) = std::mem::take(&mut self.look);
        if dx.is_finite() && dy.is_finite() {
            self.yaw -= dx * self.settings.look_per_pixel;
            self.yaw = self.yaw.rem_euclid(std::f64::consts::TAU);
            self.pitch =
                (self.pitch - dy * self.settings.look_per_pixel).clamp(-MAX_PITCH, MAX_PITCH);
        }
        let h = self.held;
        let axis = |plus: bool, minus: bool| f64::from(u8::from(plus)) - f64::from(u8::from(minus));
        let local = DVec3::new(
            axis(h.right, h.left),
            axis(h.up, h.down),
            -axis(h.forward, h.back),
        );
        let dt = if dt.is_finite() { dt.max(0.0) } else { 0.0 };
        if let Some(dir) = local.try_normalize() {
            let turn = DQuat::from_rotation_y(self.yaw);
            let walk = turn * DVec3::new(dir.x, 0.0, dir.z) + DVec3::new(0.0, dir.y, 0.0);
            self.position += walk * (self.settings.speed * dt);
        }
        self.head()
    }

    /// The head now: its position, and the orientation rebuilt from yaw then pitch.
    #[must_use]
    pub fn head(&self) -> Pose {
        let orientation =
            (DQuat::from_rotation_y(self.yaw) * DQuat::from_rotation_x(self.pitch)).normalize();
        Pose::new(self.position, orientation)
    }

    /// The right hand's trigger: 1 while the left mouse button is down, else 0.
    #[must_use]
    pub fn trigger(&self) -> f32 {
        f32::from(u8::from(self.buttons[0]))
    }

    /// The right hand's squeeze: 1 while the right mouse button is down, else 0.
    #[must_use]
    pub fn squeeze(&self) -> f32 {
        f32::from(u8::from(self.buttons[1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use winit::dpi::PhysicalPosition;
    use winit::event::DeviceId;

    fn at_origin() -> KeyboardMouse {
        KeyboardMouse::new(
            Pose::new(DVec3::new(0.0, 1.6, 0.0), DQuat::IDENTITY),
            ControlSettings::default(),
        )
    }

    fn cursor(x: f64, y: f64) -> WindowEvent {
        WindowEvent::CursorMoved {
            device_id: DeviceId::dummy(),
            position: PhysicalPosition::new(x, y),
        }
    }

    fn click(button: MouseButton, state: ElementState) -> WindowEvent {
        WindowEvent::MouseInput {
            device_id: DeviceId::dummy(),
            state,
            button,
        }
    }

    fn near(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-9
    }

    fn press(c: &mut KeyboardMouse, key: KeyCode, state: ElementState) -> Option<Command> {
        c.key(PhysicalKey::Code(key), state, false)
    }

    #[test]
    fn w_walks_forward_at_the_set_speed_and_stops_on_release() {
        let mut c = at_origin();
        press(&mut c, KeyCode::KeyW, ElementState::Pressed);
        let head = c.advance(2.0);
        assert!(near(head.position, DVec3::new(0.0, 1.6, -3.0)), "{head:?}");
        press(&mut c, KeyCode::KeyW, ElementState::Released);
        assert!(near(c.advance(1.0).position, DVec3::new(0.0, 1.6, -3.0)));
    }

    #[test]
    fn diagonals_are_not_faster_and_space_rises() {
        let mut c = at_origin();
        press(&mut c, KeyCode::KeyW, ElementState::Pressed);
        press(&mut c, KeyCode::KeyD, ElementState::Pressed);
        let p = c.advance(1.0).position - DVec3::new(0.0, 1.6, 0.0);
        assert!(
            (p.length() - 1.5).abs() < 1e-9 && p.x > 0.0 && p.z < 0.0,
            "{p:?}"
        );
        let mut c = at_origin();
        press(&mut c, KeyCode::Space, ElementState::Pressed);
        assert!(near(c.advance(1.0).position, DVec3::new(0.0, 3.1, 0.0)));
    }

    #[test]
    fn cursor_travel_turns_the_head_and_walking_follows_the_yaw() {
        let mut c = at_origin();
        // The first position only anchors; 100 px to the left then turns left.
        c.window_event(&cursor(200.0, 100.0));
        c.window_event(&cursor(100.0, 100.0));
        let yaw = 100.0 * ControlSettings::default().look_per_pixel;
        let head = c.advance(0.0);
        let want = DVec3::new(-yaw.sin(), 0.0, -yaw.cos());
        assert!(
            near(head.forward(), want),
            "{:?} vs {want:?}",
            head.forward()
        );
        press(&mut c, KeyCode::KeyW, ElementState::Pressed);
        let moved = c.advance(1.0).position - head.position;
        assert!(near(moved, want * 1.5), "{moved:?}");
    }

    #[test]
    fn entering_the_window_re_anchors_the_cursor_without_a_jump() {
        let mut c = at_origin();
        c.window_event(&cursor(512.0, 384.0));
        c.window_event(&WindowEvent::CursorEntered {
            device_id: DeviceId::dummy(),
        });
        c.window_event(&cursor(48.0, 32.0));
        assert_eq!(c.advance(0.0).orientation, DQuat::IDENTITY);
        c.window_event(&cursor(58.0, 32.0));
        assert!(c.advance(0.0).forward().x > 0.0, "moving right turns right");
    }

    #[test]
    fn pitch_stops_short_of_straight_up_and_the_orientation_stays_unit() {
        let mut c = at_origin();
        for _ in 0..1000 {
            c.mouse_motion(3.0, -50.0);
            c.advance(0.01);
        }
        let head = c.head();
        assert!(
            head.forward().y < 1.0 && head.forward().y > 0.99,
            "{head:?}"
        );
        assert!((head.orientation.length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn mouse_buttons_are_trigger_and_squeeze_and_focus_loss_releases_them() {
        let mut c = at_origin();
        c.window_event(&click(MouseButton::Left, ElementState::Pressed));
        assert_eq!((c.trigger(), c.squeeze()), (1.0, 0.0));
        c.window_event(&click(MouseButton::Right, ElementState::Pressed));
        assert_eq!((c.trigger(), c.squeeze()), (1.0, 1.0));
        c.window_event(&click(MouseButton::Left, ElementState::Released));
        assert_eq!((c.trigger(), c.squeeze()), (0.0, 1.0));
        press(&mut c, KeyCode::KeyW, ElementState::Pressed);
        c.window_event(&WindowEvent::Focused(false));
        assert_eq!((c.trigger(), c.squeeze()), (0.0, 0.0));
        assert!(near(c.advance(1.0).position, DVec3::new(0.0, 1.6, 0.0)));
    }

    #[test]
    fn tab_and_v_toggle_once_per_press_not_on_repeat() {
        let mut c = at_origin();
        assert_eq!(
            press(&mut c, KeyCode::Tab, ElementState::Pressed),
            Some(Command::ToggleView)
        );
        let repeat = c.key(PhysicalKey::Code(KeyCode::Tab), ElementState::Pressed, true);
        assert_eq!(repeat, None);
        assert_eq!(press(&mut c, KeyCode::Tab, ElementState::Released), None);
        assert_eq!(
            press(&mut c, KeyCode::KeyV, ElementState::Pressed),
            Some(Command::ToggleView)
        );
    }

    #[test]
    fn the_start_pose_keeps_its_yaw() {
        let start = Pose::from_yaw(DVec3::new(1.0, 1.7, 2.0), 0.5);
        let c = KeyboardMouse::new(start, ControlSettings::default());
        assert!(near(c.head().forward(), start.forward()));
        assert!(near(c.head().position, start.position));
    }
}
