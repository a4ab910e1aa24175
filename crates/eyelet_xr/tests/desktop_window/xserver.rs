//! The X server: Xvfb started here when `DISPLAY` is unset, a window's pixels read back
//! (`GetImage`), input sent through XTEST, and a window asked to close as a window manager
//! would.

use super::*;

/// The Xvfb this binary started (stopped on drop), or none where `DISPLAY` was set.
pub struct Xvfb(Option<Child>);

impl Xvfb {
    /// Uses `DISPLAY` when set; otherwise starts `Xvfb :N -screen 0 1024x768x24` on the
    /// first free display number from 90 and points `DISPLAY` at it. Fails with what to
    /// install when there is no Xvfb.
    pub fn ensure() -> Result<Self, String> {
        if std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty()) {
            return Ok(Self(None));
        }
        let n = (90..200)
            .find(|n| {
                !std::path::Path::new(&format!("/tmp/.X{n}-lock")).exists()
                    && !std::path::Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
            })
            .ok_or("no free X display number in 90..200")?;
        let child = Command::new("Xvfb")
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                "1024x768x24",
                "-nolisten",
                "tcp",
            ])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| {
                format!(
                    "DISPLAY is unset and Xvfb cannot be started ({e}): install it \
                     (apt-get install -y xvfb) or run under an X server"
                )
            })?;
        let mut server = Self(Some(child));
        let socket = format!("/tmp/.X11-unix/X{n}");
        let start = Instant::now();
        while !std::path::Path::new(&socket).exists() {
            if let Some(Ok(Some(status))) = server.0.as_mut().map(Child::try_wait) {
                return Err(format!("Xvfb :{n} exited at start ({status})"));
            }
            if start.elapsed() > Duration::from_secs(10) {
                return Err(format!("Xvfb :{n} did not open {socket} in 10 s"));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        // SAFETY: called from main before this process starts any other thread (the event
        // loop and the GPU device are created after), so nothing reads the environment
        // concurrently.
        unsafe { std::env::set_var("DISPLAY", format!(":{n}")) };
        println!("started Xvfb on :{n}");
        Ok(server)
    }
}

impl Xvfb {
    /// Ends the process with a failure after `limit` unless it ended before: a check that
    /// hangs (a window that never closes) fails the run instead of stalling CI. Stops the
    /// Xvfb this binary started first.
    pub fn watchdog(&self, limit: Duration) {
        let pid = self.0.as_ref().map(Child::id);
        std::thread::spawn(move || {
            std::thread::sleep(limit);
            eprintln!("desktop_window: still running after {limit:?}: a check hung");
            println!("0 passed, 1 failed");
            if let Some(pid) = pid {
                let _ = Command::new("kill")
                    .args(["-TERM", &pid.to_string()])
                    .status();
            }
            std::process::exit(1);
        });
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        // SIGTERM first, so the server removes its lock file and socket; SIGKILL if it
        // has not gone in 2 s.
        if let Some(child) = self.0.as_mut() {
            let _ = Command::new("kill")
                .args(["-TERM", &child.id().to_string()])
                .status();
            let start = Instant::now();
            while matches!(child.try_wait(), Ok(None)) && start.elapsed() < Duration::from_secs(2) {
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// A second connection to the X server, to read back what windows show.
pub struct X11 {
    conn: RustConnection,
}

/// The X window behind a winit window.
pub fn x11_window(window: &Window) -> Result<u32, String> {
    let handle = window.window_handle().map_err(|e| e.to_string())?;
    match handle.as_raw() {
        RawWindowHandle::Xlib(h) => Ok(h.window as u32),
        RawWindowHandle::Xcb(h) => Ok(h.window.get()),
        other => Err(format!("not an X11 window: {other:?}")),
    }
}

impl X11 {
    pub fn connect() -> Result<Self, String> {
        let (conn, _) = x11rb::connect(None).map_err(|e| format!("cannot connect to X: {e}"))?;
        Ok(Self { conn })
    }

    /// The window's pixels as the X server holds them.
    pub fn read(&self, id: u32) -> Result<Frame, String> {
        let err = |e: &dyn std::fmt::Display| format!("X GetImage of window {id:#x}: {e}");
        let geometry = self
            .conn
            .get_geometry(id)
            .map_err(|e| err(&e))?
            .reply()
            .map_err(|e| err(&e))?;
        let attributes = self
            .conn
            .get_window_attributes(id)
            .map_err(|e| err(&e))?
            .reply()
            .map_err(|e| err(&e))?;
        let setup = self.conn.setup();
        let visual = setup
            .roots
            .iter()
            .flat_map(|s| &s.allowed_depths)
            .flat_map(|d| &d.visuals)
            .find(|v| v.visual_id == attributes.visual)
            .ok_or_else(|| err(&"the window's visual is not in the setup"))?;
        let (w, h) = (u32::from(geometry.width), u32::from(geometry.height));
        let image = self
            .conn
            .get_image(
                ImageFormat::Z_PIXMAP,
                id,
                0,
                0,
                geometry.width,
                geometry.height,
                !0,
            )
            .map_err(|e| err(&e))?
            .reply()
            .map_err(|e| err(&e))?;
        let bpp = setup
            .pixmap_formats
            .iter()
            .find(|f| f.depth == image.depth)
            .map(|f| u32::from(f.bits_per_pixel))
            .ok_or_else(|| err(&format!("no pixmap format of depth {}", image.depth)))?;
        if bpp != 32 || setup.image_byte_order != ImageOrder::LSB_FIRST {
            return Err(err(&format!(
                "only 32-bit LSB-first pixels are read here, got {bpp} bits, {:?}",
                setup.image_byte_order
            )));
        }
        let channel = |pixel: u32, mask: u32| ((pixel & mask) >> mask.trailing_zeros()) as u8;
        let stride = image.data.len() / h.max(1) as usize;
        let mut rgba = Vec::with_capacity((w * h) as usize);
        for y in 0..h as usize {
            for x in 0..w as usize {
                let o = y * stride + x * 4;
                let p = u32::from_le_bytes([
                    image.data[o],
                    image.data[o + 1],
                    image.data[o + 2],
                    image.data[o + 3],
                ]);
                rgba.push([
                    channel(p, visual.red_mask),
                    channel(p, visual.green_mask),
                    channel(p, visual.blue_mask),
                    255,
                ]);
            }
        }
        Ok(Frame {
            width: w,
            height: h,
            rgba,
        })
    }

    /// Presents with `show` and reads the window back until it shows `want` (the window may
    /// be mapped, and its first frames lost, after the first present) or time runs out;
    /// returns the last image read.
    pub fn until_shown(
        &self,
        desktop: &mut Desktop,
        window: u32,
        want: &Frame,
        mut show: impl FnMut() -> Result<bool, String>,
    ) -> Result<Frame, String> {
        let start = Instant::now();
        loop {
            desktop
                .pump(Some(Duration::ZERO))
                .map_err(|e| e.to_string())?;
            show()?;
            std::thread::sleep(Duration::from_millis(20));
            let got = self.read(window)?;
            if got == *want || start.elapsed() > SHOW_TIMEOUT {
                return Ok(got);
            }
        }
    }
}

/// The X keycode of the W key (evdev scancode 17 + 8), which winit reads as `KeyCode::KeyW`
/// whatever the keymap.
pub const KEYCODE_W: u8 = 25;

impl X11 {
    /// Gives `window` the keyboard focus and moves the pointer to `(x, y)` inside it.
    pub fn focus_and_point(&self, window: u32, x: i16, y: i16) -> Result<(), String> {
        use x11rb::protocol::xproto::InputFocus;
        use x11rb::protocol::xtest::ConnectionExt as _;
        let e = |e: &dyn std::fmt::Display| format!("XTEST pointer: {e}");
        let translated = self
            .conn
            .translate_coordinates(window, self.root(), x, y)
            .map_err(|x| e(&x))?
            .reply()
            .map_err(|x| e(&x))?;
        self.conn
            .set_input_focus(InputFocus::POINTER_ROOT, window, x11rb::CURRENT_TIME)
            .map_err(|x| e(&x))?;
        self.conn
            .xtest_fake_input(
                x11rb::protocol::xproto::MOTION_NOTIFY_EVENT,
                0,
                x11rb::CURRENT_TIME,
                self.root(),
                translated.dst_x,
                translated.dst_y,
                0,
            )
            .map_err(|x| e(&x))?;
        self.conn.sync().map_err(|x| e(&x))
    }

    /// Presses or releases key `keycode` through XTEST.
    pub fn key(&self, keycode: u8, down: bool) -> Result<(), String> {
        use x11rb::protocol::xproto::{KEY_PRESS_EVENT, KEY_RELEASE_EVENT};
        let kind = if down {
            KEY_PRESS_EVENT
        } else {
            KEY_RELEASE_EVENT
        };
        self.fake(kind, keycode)
    }

    /// Presses or releases mouse button `button` (1 left, 3 right) through XTEST.
    pub fn button(&self, button: u8, down: bool) -> Result<(), String> {
        use x11rb::protocol::xproto::{BUTTON_PRESS_EVENT, BUTTON_RELEASE_EVENT};
        let kind = if down {
            BUTTON_PRESS_EVENT
        } else {
            BUTTON_RELEASE_EVENT
        };
        self.fake(kind, button)
    }

    fn fake(&self, kind: u8, detail: u8) -> Result<(), String> {
        use x11rb::protocol::xtest::ConnectionExt as _;
        let e = |e: &dyn std::fmt::Display| format!("XTEST input: {e}");
        self.conn
            .xtest_fake_input(kind, detail, x11rb::CURRENT_TIME, self.root(), 0, 0, 0)
            .map_err(|x| e(&x))?;
        self.conn.sync().map_err(|x| e(&x))
    }

    fn root(&self) -> u32 {
        self.conn.setup().roots[0].root
    }
}

/// On another thread and connection: waits for a top-level window titled `title`, lets it
/// run for a moment, then asks it to close as a window manager would (a `WM_PROTOCOLS`
/// client message carrying `WM_DELETE_WINDOW`).
pub fn close_when_open(title: &str) -> std::thread::JoinHandle<Result<(), String>> {
    use x11rb::protocol::xproto::{AtomEnum, ClientMessageEvent, EventMask};
    let title = title.as_bytes().to_vec();
    std::thread::spawn(move || {
        let e = |e: &dyn std::fmt::Display| {
            let message = format!("closing the window: {e}");
            // Printed now: the run it should end goes on until it is closed.
            eprintln!("{message}");
            message
        };
        let (conn, screen) = x11rb::connect(None).map_err(|x| e(&x))?;
        let root = conn.setup().roots[screen].root;
        let atom = |name: &[u8]| -> Result<u32, String> {
            Ok(conn
                .intern_atom(false, name)
                .map_err(|x| e(&x))?
                .reply()
                .map_err(|x| e(&x))?
                .atom)
        };
        let protocols = atom(b"WM_PROTOCOLS")?;
        let delete = atom(b"WM_DELETE_WINDOW")?;
        let net_name = atom(b"_NET_WM_NAME")?;
        let start = Instant::now();
        let window = loop {
            if start.elapsed() > Duration::from_secs(10) {
                return Err(e(&"no window with that title appeared in 10 s"));
            }
            let tree = conn
                .query_tree(root)
                .map_err(|x| e(&x))?
                .reply()
                .map_err(|x| e(&x))?;
            let titled = tree.children.iter().copied().find(|&w| {
                [u32::from(AtomEnum::WM_NAME), net_name].iter().any(|&p| {
                    conn.get_property(false, w, p, AtomEnum::ANY, 0, 256)
                        .ok()
                        .and_then(|c| c.reply().ok())
                        .is_some_and(|r| r.value == title)
                })
            });
            if let Some(w) = titled {
                break w;
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        std::thread::sleep(Duration::from_millis(300));
        let message = ClientMessageEvent::new(32, window, protocols, [delete, 0, 0, 0, 0]);
        conn.send_event(false, window, EventMask::NO_EVENT, message)
            .map_err(|x| e(&x))?;
        // A round trip, not a flush: a connection closed right after its last request
        // may have that request dropped by the server.
        conn.sync().map_err(|x| e(&x))
    })
}

impl X11 {
    /// Reads the window back until it shows `want` (what was just presented, without
    /// presenting again) or 2 s pass; returns the last image read.
    pub fn wait_for(&self, window: u32, want: &Frame) -> Result<Frame, String> {
        let start = Instant::now();
        loop {
            let got = self.read(window)?;
            if got == *want || start.elapsed() > Duration::from_secs(2) {
                return Ok(got);
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}
