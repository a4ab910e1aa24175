//! The JSON's checks before anything is read from it: `asset.version`, required
//! extensions (refused by name) and optional ones (ignored), and the `gltf` crate's schema
//! validation made to follow the spec where it is stricter.

use gltf::json;

use crate::error::{At, ErrorKind, fail, pointer_from_path};

/// Extensions eyelet reads. A file that requires any other one is refused by name; one that
/// only uses another is loaded without it, with one warning.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_texture_transform",
    "KHR_materials_unlit",
];

/// The `gltf` crate's schema validation, less what it asks beyond the spec: an accessor
/// without a `bufferView` is valid (all zeros, or sparse); a primitive without `POSITION` is
/// skipped later with a warning; and a `POSITION` accessor without `min`/`max` is loaded
/// (its bounds are computed) with a warning.
pub(crate) fn validate(root: &json::Root) -> Result<(), At> {
    use json::validation::{Error, Validate};
    let mut errors = Vec::new();
    let mut lenient = Vec::new();
    root.validate(root, json::Path::new, &mut |path, error| {
        let p = path();
        let s = p.as_str();
        let optional_view = s.starts_with("accessors[") && s.ends_with("].bufferView");
        let bounds = s.ends_with("[\"POSITION\"].min") || s.ends_with("[\"POSITION\"].max");
        let no_position = s.ends_with("attributes[\"POSITION\"]");
        if error == Error::Missing && (optional_view || no_position) {
            return;
        }
        if error == Error::Missing && bounds {
            lenient.push(pointer_from_path(s));
            return;
        }
        errors.push((p, error));
    });
    if !lenient.is_empty() {
        tracing::warn!(
            "POSITION accessors without min/max (bounds computed instead): {}",
            lenient.join(", ")
        );
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(validation_error(&errors))
    }
}

/// `gltf-json`'s validation indexes `accessors` with each `POSITION` before it checks the
/// index (and would panic on a bad one): check them first.
pub(crate) fn check_position_indices(value: &serde_json::Value) -> Result<(), At> {
    let accessors = value
        .get("accessors")
        .and_then(|a| a.as_array())
        .map_or(0, Vec::len);
    let meshes = value.get("meshes").and_then(|m| m.as_array());
    for (m, mesh) in meshes.into_iter().flatten().enumerate() {
        let prims = mesh.get("primitives").and_then(|p| p.as_array());
        for (p, prim) in prims.into_iter().flatten().enumerate() {
            let Some(pos) = prim.pointer("/attributes/POSITION") else {
                continue;
            };
            if pos.as_u64().is_none_or(|i| i as usize >= accessors) {
                return fail(
                    ErrorKind::Reference,
                    format!("/meshes/{m}/primitives/{p}/attributes/POSITION"),
                    format!(
                        "invalid reference or value: POSITION is {pos}, but there are {accessors} accessors (Index out of bounds)"
                    ),
                );
            }
        }
    }
    Ok(())
}

fn validation_error(errors: &[(json::Path, json::validation::Error)]) -> At {
    let pointers: Vec<String> = errors
        .iter()
        .map(|(p, e)| format!("{}: {e}", pointer_from_path(p.as_str())))
        .collect();
    let first = errors
        .first()
        .map(|(p, _)| pointer_from_path(p.as_str()))
        .unwrap_or_default();
    let more = if pointers.len() > 4 {
        format!(" (and {} more)", pointers.len() - 4)
    } else {
        String::new()
    };
    At::new(
        ErrorKind::Reference,
        first,
        format!(
            "invalid reference or value: {}{more}",
            pointers[..pointers.len().min(4)].join("; ")
        ),
    )
}

pub(crate) fn check_version(value: &serde_json::Value) -> Result<(), At> {
    let Some(version) = value.pointer("/asset/version").and_then(|v| v.as_str()) else {
        return fail(
            ErrorKind::Json,
            "/asset/version",
            "asset.version is missing",
        );
    };
    let major = version
        .split('.')
        .next()
        .and_then(|m| m.parse::<u32>().ok());
    if major != Some(2) {
        return fail(
            ErrorKind::Version,
            "/asset/version",
            format!(
                "unknown glTF major version in asset.version \"{version}\": eyelet reads glTF 2.x"
            ),
        );
    }
    Ok(())
}

/// What a required extension does, for the refusal's message.
fn describe(ext: &str) -> &'static str {
    match ext {
        "KHR_draco_mesh_compression" => " (Draco mesh compression)",
        "EXT_meshopt_compression" | "KHR_meshopt_compression" => " (meshopt compression)",
        "KHR_texture_basisu" => " (Basis Universal textures)",
        "EXT_texture_webp" => " (WebP textures)",
        "KHR_mesh_quantization" => " (quantized vertex attributes)",
        _ => "",
    }
}

/// Refuses required extensions eyelet lacks; returns those used and those ignored.
pub(crate) fn check_extensions(
    value: &serde_json::Value,
) -> Result<(Vec<String>, Vec<String>), At> {
    let names = |key: &str| -> Vec<String> {
        value
            .get(key)
            .and_then(|v| v.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    };
    for (i, ext) in names("extensionsRequired").iter().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return fail(
                ErrorKind::Extension,
                format!("/extensionsRequired/{i}"),
                format!(
                    "requires extension {ext}{}, which eyelet does not support",
                    describe(ext)
                ),
            );
        }
    }
    let used = names("extensionsUsed");
    let ignored: Vec<String> = used
        .iter()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(&e.as_str()))
        .cloned()
        .collect();
    Ok((used, ignored))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_required_extension_eyelet_lacks_is_refused_by_name() {
        let v: serde_json::Value = serde_json::json!({
            "asset": {"version": "2.0"},
            "extensionsUsed": ["KHR_draco_mesh_compression"],
            "extensionsRequired": ["KHR_draco_mesh_compression"]
        });
        let e = check_extensions(&v).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Extension);
        assert!(
            e.message.contains("KHR_draco_mesh_compression"),
            "{}",
            e.message
        );
        assert!(e.message.contains("Draco"));
    }
}
