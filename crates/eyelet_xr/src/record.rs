//! Record and replay: every rendered frame's time, eye views and input, written to a file
//! as the frame is shown, so a session on a headset or in a window becomes a deterministic
//! headless test ([`MockHeadset::replay`](crate::MockHeadset::replay)).
//!
//! # Format, version 1 (all numbers little-endian)
//!
//! A 24-byte header, then one 528-byte record per rendered frame, in order; the file ends
//! after the last record (a run cut short leaves a file that is refused as truncated only if
//! it ends inside a record).
//!
//! | bytes | header field |
//! |---|---|
//! | 8 | magic `EYELETRC` |
//! | 4 | version, u32 = 1 |
//! | 4 | the record size in bytes, u32 = 528 |
//! | 4, 4 | eye image width and height in pixels, u32 |
//!
//! | bytes | record field |
//! |---|---|
//! | 8, 8, 8 | frame number u64, predicted display time f64 (s), delta f64 (s) |
//! | 8 | near plane f64 (m) |
//! | 2 × 88 | per eye (left, right): position 3 × f64, orientation quaternion x, y, z, w f64, fov angles left, right, up, down f64 (rad) |
//! | 56 | head pose: position 3 × f64, orientation 4 × f64 |
//! | 2 × 132 | per hand (left, right): tracked u8, primary button u8, secondary button u8, 0 u8, grip pose 7 × f64, aim pose 7 × f64, trigger, squeeze, thumbstick x, y f32 |
//!
//! A file with another magic, version or record size is refused naming what it found, and
//! so is a file that ends inside a record or holds a view or pose that is not finite.

use std::io::Write;
use std::path::{Path, PathBuf};

use eyelet_scene::{EyeView, Fov, StereoView};
use glam::{DQuat, DVec3, Vec2};

use crate::{FrameTime, FrameViews, HandInput, Input, Pose, XrError};

/// The format version this build writes and reads.
pub const RECORDING_VERSION: u32 = 1;

const MAGIC: &[u8; 8] = b"EYELETRC";
const HEADER_BYTES: usize = 24;
/// Bytes per recorded frame.
pub const RECORD_BYTES: usize = 32 + 2 * 88 + 56 + 2 * 132;

/// A recorded session: the eye size and each rendered frame's time, views and input.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Pixels per eye, width and height.
    pub eye_size: (u32, u32),
    /// The frames, in the order they were shown.
    pub frames: Vec<FrameViews>,
}

/// Writes frames to a recording file as they are shown.
#[derive(Debug)]
pub struct Recorder {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    frames: u64,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> XrError + '_ {
    move |source| XrError::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl Recorder {
    /// Creates (or replaces) `path` and writes the header for `eye_size` pixels per eye.
    pub fn create(path: &Path, eye_size: (u32, u32)) -> Result<Self, XrError> {
        let file = std::fs::File::create(path).map_err(io(path))?;
        let mut out = std::io::BufWriter::new(file);
        let mut header = Vec::with_capacity(HEADER_BYTES);
        header.extend_from_slice(MAGIC);
        for v in [
            RECORDING_VERSION,
            RECORD_BYTES as u32,
            eye_size.0,
            eye_size.1,
        ] {
            header.extend_from_slice(&v.to_le_bytes());
        }
        out.write_all(&header).map_err(io(path))?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
            frames: 0,
        })
    }

    /// Appends one frame.
    pub fn push(&mut self, frame: &FrameViews) -> Result<(), XrError> {
        let bytes = encode(frame);
        self.out.write_all(&bytes).map_err(io(&self.path))?;
        self.frames += 1;
        Ok(())
    }

    /// How many frames were written.
    #[must_use]
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Flushes the file; returns its path.
    pub fn finish(mut self) -> Result<PathBuf, XrError> {
        self.out.flush().map_err(io(&self.path))?;
        Ok(self.path)
    }
}

impl Recording {
    /// Reads a recording, refusing another format version, a truncated file or values that
    /// are not finite, naming the file and what was wrong.
    pub fn read(path: &Path) -> Result<Self, XrError> {
        let bytes = std::fs::read(path).map_err(io(path))?;
        Self::from_bytes(&bytes).map_err(|reason| XrError::Recording {
            path: path.to_path_buf(),
            reason,
        })
    }

    /// [`read`](Self::read) from bytes in memory; the error says what was wrong.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < HEADER_BYTES {
            return Err(format!(
                "truncated: {} bytes, shorter than the {HEADER_BYTES}-byte header",
                bytes.len()
            ));
        }
        if &bytes[..8] != MAGIC {
            return Err("not an eyelet recording (the file does not start with EYELETRC)".into());
        }
        let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap_or([0; 4]));
        let version = u32_at(8);
        if version != RECORDING_VERSION {
            return Err(format!(
                "format version {version}; this eyelet reads version {RECORDING_VERSION}"
            ));
        }
        let size = u32_at(12) as usize;
        if size != RECORD_BYTES {
            return Err(format!(
                "records of {size} bytes; version {RECORDING_VERSION} has {RECORD_BYTES}"
            ));
        }
        let eye_size = (u32_at(16), u32_at(20));
        if eye_size.0 == 0 || eye_size.1 == 0 {
            return Err(format!(
                "eye size {}x{} has a zero side",
                eye_size.0, eye_size.1
            ));
        }
        let body = &bytes[HEADER_BYTES..];
        let whole = body.len() / RECORD_BYTES;
        if !body.len().is_multiple_of(RECORD_BYTES) {
            return Err(format!(
                "truncated: frame {whole} has {} of its {RECORD_BYTES} bytes",
                body.len() % RECORD_BYTES
            ));
        }
        let frames = body
            .chunks_exact(RECORD_BYTES)
            .enumerate()
            .map(|(i, chunk)| decode(chunk).map_err(|why| format!("record {i}: {why}")))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self { eye_size, frames })
    }

    /// Writes the whole recording to `path`.
    pub fn write(&self, path: &Path) -> Result<(), XrError> {
        let mut recorder = Recorder::create(path, self.eye_size)?;
        for frame in &self.frames {
            recorder.push(frame)?;
        }
        recorder.finish().map(|_| ())
    }
}

fn encode(frame: &FrameViews) -> Vec<u8> {
    let mut b = Vec::with_capacity(RECORD_BYTES);
    let f64s = |b: &mut Vec<u8>, vs: &[f64]| {
        vs.iter()
            .for_each(|v| b.extend_from_slice(&v.to_le_bytes()))
    };
    let pose = |b: &mut Vec<u8>, p: &Pose| {
        f64s(b, &p.position.to_array());
        f64s(b, &p.orientation.to_array());
    };
    b.extend_from_slice(&frame.time.frame.to_le_bytes());
    f64s(
        &mut b,
        &[frame.time.display_time, frame.time.delta, frame.view.near],
    );
    for eye in &frame.view.eyes {
        pose(&mut b, &Pose::new(eye.position, eye.orientation));
        let f = eye.fov;
        f64s(
            &mut b,
            &[f.angle_left, f.angle_right, f.angle_up, f.angle_down],
        );
    }
    pose(&mut b, &frame.input.head);
    for hand in &frame.input.hands {
        b.extend_from_slice(&[
            u8::from(hand.tracked),
            u8::from(hand.buttons[0]),
            u8::from(hand.buttons[1]),
            0,
        ]);
        pose(&mut b, &hand.grip);
        pose(&mut b, &hand.aim);
        for v in [
            hand.trigger,
            hand.squeeze,
            hand.thumbstick.x,
            hand.thumbstick.y,
        ] {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    debug_assert_eq!(b.len(), RECORD_BYTES);
    b
}

/// Reads fields in order from one record.
struct Fields<'a>(&'a [u8]);

impl Fields<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let (head, rest) = self.0.split_at(N);
        self.0 = rest;
        head.try_into().unwrap_or([0; N])
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
    fn pose(&mut self, what: &str) -> Result<Pose, String> {
        let p = DVec3::new(self.f64(), self.f64(), self.f64());
        let q = DQuat::from_xyzw(self.f64(), self.f64(), self.f64(), self.f64());
        if !p.is_finite() || !q.is_finite() || (q.length() - 1.0).abs() > 1e-6 {
            return Err(format!("{what} pose is not finite or not a unit rotation"));
        }
        Ok(Pose::new(p, q))
    }
}

fn decode(chunk: &[u8]) -> Result<FrameViews, String> {
    let mut r = Fields(chunk);
    let frame = u64::from_le_bytes(r.take());
    let (display_time, delta, near) = (r.f64(), r.f64(), r.f64());
    if !display_time.is_finite() || !delta.is_finite() || !near.is_finite() || near <= 0.0 {
        return Err("time, delta or near plane is not finite (or near <= 0)".into());
    }
    let mut eye = |name: &str| -> Result<EyeView, String> {
        let pose = r.pose(name)?;
        let fov = Fov {
            angle_left: r.f64(),
            angle_right: r.f64(),
            angle_up: r.f64(),
            angle_down: r.f64(),
        };
        if !fov.is_valid() {
            return Err(format!("{name} field of view {fov:?} is not valid"));
        }
        Ok(EyeView {
            position: pose.position,
            orientation: pose.orientation,
            fov,
        })
    };
    let eyes = [eye("left eye")?, eye("right eye")?];
    let head = r.pose("head")?;
    let mut hand = |name: &str| -> Result<HandInput, String> {
        let [tracked, primary, secondary, _] = r.take::<4>();
        let grip = r.pose(name)?;
        let aim = r.pose(name)?;
        let (trigger, squeeze, x, y) = (r.f32(), r.f32(), r.f32(), r.f32());
        if ![trigger, squeeze, x, y].iter().all(|v| v.is_finite()) {
            return Err(format!("{name} controls are not finite"));
        }
        Ok(HandInput {
            tracked: tracked != 0,
            grip,
            aim,
            trigger,
            squeeze,
            thumbstick: Vec2::new(x, y),
            buttons: [primary != 0, secondary != 0],
        })
    };
    let hands = [hand("left hand")?, hand("right hand")?];
    Ok(FrameViews {
        time: FrameTime {
            frame,
            display_time,
            delta,
        },
        view: StereoView { eyes, near },
        input: Input { head, hands },
    })
}
