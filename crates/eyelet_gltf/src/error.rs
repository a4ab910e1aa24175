//! Why a glTF file was refused: [`GltfError`] names the file, the JSON pointer of the part
//! that is wrong (`/accessors/3`, `/meshes/0/primitives/1/indices`) and what is wrong with it.

use std::fmt;
use std::path::{Path, PathBuf};

/// What kind of problem a [`GltfError`] reports, so callers (and tests) can match on it
/// without parsing the message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A file could not be read (missing buffer or image file, unreadable `.gltf`).
    Io,
    /// The JSON does not parse, or does not have glTF's shape.
    Json,
    /// The binary container (`.glb`) is malformed: magic, version, lengths, chunks.
    Glb,
    /// `asset.version` is not 2.x.
    Version,
    /// An index refers to something that does not exist, or a value is out of its range
    /// (what glTF's schema says; found by the `gltf` crate's validation).
    Reference,
    /// The file requires an extension eyelet does not support (Draco, meshopt, …).
    Extension,
    /// A buffer's data is missing, shorter than its `byteLength`, or not decodable.
    Buffer,
    /// A buffer view does not fit its buffer.
    BufferView,
    /// An accessor does not fit its buffer view, has a bad stride, bad sparse data or
    /// non-finite values.
    Accessor,
    /// A mesh primitive is unusable: counts differ, an index is out of range, a mode is
    /// not drawable, an attribute has the wrong type.
    Mesh,
    /// An image is missing, not PNG or JPEG, too large or undecodable.
    Image,
    /// A material or texture reference is unusable.
    Material,
    /// The node hierarchy is not a forest (a loop, a node with two parents) or a
    /// transform is not finite.
    Node,
    /// A `KHR_lights_punctual` light has values outside the extension's rules.
    Light,
    /// The scene asked for does not exist.
    Scene,
    /// A size or count exceeds eyelet's limits (checked before anything is allocated).
    Limit,
    /// The world cannot take the scene (no scene resources).
    World,
}

/// A glTF file eyelet refuses, and why.
///
/// ```
/// let err = eyelet_gltf::load("no/such/file.gltf").unwrap_err();
/// assert_eq!(err.kind, eyelet_gltf::ErrorKind::Io);
/// assert!(err.to_string().starts_with("no/such/file.gltf"));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct GltfError {
    /// The file that was loaded (the `.gltf` or `.glb`, even when a buffer it names failed).
    pub file: PathBuf,
    /// A JSON pointer to what is wrong (`/accessors/0/bufferView`), or for `.glb`
    /// container problems the byte offset (`@12`); empty for the whole file.
    pub pointer: String,
    /// The category.
    pub kind: ErrorKind,
    /// What is wrong, in words.
    pub message: String,
}

impl fmt::Display for GltfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.pointer.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(
                f,
                "{}: {}: {}",
                self.file.display(),
                self.pointer,
                self.message
            )
        }
    }
}

impl std::error::Error for GltfError {}

/// An error without its file yet: stages build these and [`At::in_file`] adds the path.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct At {
    pub pointer: String,
    pub kind: ErrorKind,
    pub message: String,
}

impl At {
    pub fn new(kind: ErrorKind, pointer: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            pointer: pointer.into(),
            kind,
            message: message.into(),
        }
    }

    pub fn in_file(self, file: &Path) -> GltfError {
        GltfError {
            file: file.to_path_buf(),
            pointer: self.pointer,
            kind: self.kind,
            message: self.message,
        }
    }
}

/// Shorthand for `Err(At::new(..))`.
pub(crate) fn fail<T>(
    kind: ErrorKind,
    pointer: impl Into<String>,
    message: impl Into<String>,
) -> Result<T, At> {
    Err(At::new(kind, pointer, message))
}

/// A `gltf-json` path (`meshes[0].primitives[1].indices`) as a JSON pointer
/// (`/meshes/0/primitives/1/indices`).
pub(crate) fn pointer_from_path(path: &str) -> String {
    let mut out = String::with_capacity(path.len() + 4);
    for c in path.chars() {
        match c {
            '.' | '[' => out.push('/'),
            ']' | '"' => {}
            c => out.push(c),
        }
    }
    if !out.starts_with('/') {
        out.insert(0, '/');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gltf_json_paths_become_json_pointers() {
        assert_eq!(
            pointer_from_path("meshes[0].primitives[1].indices"),
            "/meshes/0/primitives/1/indices"
        );
        assert_eq!(pointer_from_path("scene"), "/scene");
        assert_eq!(
            pointer_from_path("meshes[0].primitives[0].attributes[\"COLOR_0\"]"),
            "/meshes/0/primitives/0/attributes/COLOR_0"
        );
    }
}
