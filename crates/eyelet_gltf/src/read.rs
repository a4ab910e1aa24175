//! Reading: the file, the `.glb` container, the JSON (checked by `validate`) and the
//! buffers, each size checked before it is allocated.

use std::path::{Path, PathBuf};

use base64::Engine as _;
use gltf::json;

use crate::error::{At, ErrorKind, fail};
use crate::limits::{MAX_BUFFER_BYTES, MAX_FILE_BYTES};
use crate::validate::{check_extensions, check_position_indices, check_version, validate};

/// A parsed, schema-valid document with its GLB `BIN` chunk, before any buffer is read.
pub(crate) struct Parsed {
    pub doc: gltf::Document,
    pub blob: Option<Vec<u8>>,
    /// The directory relative URIs resolve against.
    pub dir: PathBuf,
    /// Extensions the file uses that eyelet ignores.
    pub ignored_extensions: Vec<String>,
    /// Every extension the file lists in `extensionsUsed`.
    pub extensions_used: Vec<String>,
}

/// Reads `path` whole, refusing files over [`MAX_FILE_BYTES`] before reading them.
pub(crate) fn read_file(path: &Path, pointer: &str) -> Result<Vec<u8>, At> {
    let io = |e: std::io::Error| {
        At::new(
            ErrorKind::Io,
            pointer,
            format!("cannot read {}: {e}", path.display()),
        )
    };
    let len = std::fs::metadata(path).map_err(io)?.len();
    if len > MAX_FILE_BYTES {
        return fail(
            ErrorKind::Limit,
            pointer,
            format!(
                "{} is {len} bytes, over the limit of {MAX_FILE_BYTES}",
                path.display()
            ),
        );
    }
    std::fs::read(path).map_err(io)
}

/// Parses a `.gltf` or `.glb` file's bytes. `binary` says the file is named `.glb` (the
/// container is also recognised by its magic).
pub(crate) fn parse(bytes: &[u8], dir: &Path, binary: bool) -> Result<Parsed, At> {
    let (json_bytes, blob) = if binary || bytes.starts_with(b"glTF") {
        let (j, b) = split_glb(bytes)?;
        (j, b.map(<[u8]>::to_vec))
    } else {
        (bytes, None)
    };
    let value: serde_json::Value = serde_json::from_slice(json_bytes)
        .map_err(|e| At::new(ErrorKind::Json, "", format!("invalid JSON: {e}")))?;
    check_version(&value)?;
    let (extensions_used, ignored_extensions) = check_extensions(&value)?;
    check_position_indices(&value)?;
    let root: json::Root = serde_json::from_value(value)
        .map_err(|e| At::new(ErrorKind::Json, "", format!("not a glTF document: {e}")))?;
    validate(&root)?;
    let doc = gltf::Document::from_json_without_validation(root);
    Ok(Parsed {
        doc,
        blob,
        dir: dir.to_path_buf(),
        ignored_extensions,
        extensions_used,
    })
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at + 4)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// Splits a `.glb` into its JSON chunk and its optional `BIN` chunk, checking the header
/// and every chunk length against the bytes actually there.
pub(crate) fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), At> {
    let glb = |at: usize, msg: String| At::new(ErrorKind::Glb, format!("@{at}"), msg);
    if bytes.len() < 12 {
        return Err(glb(
            0,
            format!(
                "{} bytes is shorter than the 12-byte GLB header",
                bytes.len()
            ),
        ));
    }
    if &bytes[..4] != b"glTF" {
        return Err(glb(
            0,
            format!("invalid GLB magic {:02x?}, expected \"glTF\"", &bytes[..4]),
        ));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(glb(
            4,
            format!("GLB container version {version}, eyelet reads version 2"),
        ));
    }
    let declared = u32_at(bytes, 8).unwrap_or(0) as usize;
    let mut at = 12;
    let mut json = None;
    let mut bin = None;
    while at < bytes.len() {
        let (Some(len), Some(ty)) = (u32_at(bytes, at), u32_at(bytes, at + 4)) else {
            return Err(glb(at, "unexpected end of chunk header".to_string()));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= bytes.len());
        let Some(end) = end else {
            return Err(glb(
                at,
                format!(
                    "unexpected end of chunk data: chunk 0x{ty:08x} declares {len} bytes, only {} remain",
                    bytes.len() - start.min(bytes.len())
                ),
            ));
        };
        match ty {
            CHUNK_JSON if json.is_none() && at == 12 => json = Some(&bytes[start..end]),
            CHUNK_BIN if json.is_some() && bin.is_none() => bin = Some(&bytes[start..end]),
            _ if at == 12 => {
                return Err(glb(at, format!("first chunk is 0x{ty:08x}, not JSON")));
            }
            _ => {} // Unknown chunks are skipped, as the spec says.
        }
        at = end;
    }
    if declared != bytes.len() {
        return Err(glb(
            8,
            format!(
                "declared length {declared} does not match the GLB length {} (length mismatch; a chunk too big for it?)",
                bytes.len()
            ),
        ));
    }
    let Some(json) = json else {
        return Err(glb(12, "no JSON chunk".to_string()));
    };
    Ok((json, bin))
}

/// Reads every buffer: the `BIN` chunk, a `data:` URI or a file beside the glTF, checking
/// each against its declared `byteLength`. Each returned buffer is exactly that long.
pub(crate) fn load_buffers(parsed: &Parsed) -> Result<Vec<Vec<u8>>, At> {
    let mut out = Vec::new();
    for buffer in parsed.doc.buffers() {
        let i = buffer.index();
        let declared = buffer.length();
        let pointer = format!("/buffers/{i}");
        if declared as u64 > MAX_BUFFER_BYTES {
            return fail(
                ErrorKind::Limit,
                pointer,
                format!("byteLength {declared} is over the limit of {MAX_BUFFER_BYTES}"),
            );
        }
        let mut data = match buffer.source() {
            gltf::buffer::Source::Bin => match &parsed.blob {
                Some(blob) => blob.clone(),
                None => {
                    return fail(
                        ErrorKind::Buffer,
                        format!("{pointer}/uri"),
                        "has no uri and the file has no GLB BIN chunk",
                    );
                }
            },
            gltf::buffer::Source::Uri(uri) => {
                read_uri(
                    &parsed.dir,
                    uri,
                    MAX_BUFFER_BYTES,
                    &format!("{pointer}/uri"),
                )?
                .0
            }
        };
        if data.len() < declared {
            return fail(
                ErrorKind::Buffer,
                pointer,
                format!(
                    "byte length mismatch: the data holds {} bytes, less than the declared byteLength {declared}",
                    data.len()
                ),
            );
        }
        data.truncate(declared);
        out.push(data);
    }
    Ok(out)
}

/// The bytes a URI names, and the MIME type a `data:` URI declares: a `data:` URI (base64)
/// or a relative file path (percent-decoded), at most `limit` bytes.
pub(crate) fn read_uri(
    dir: &Path,
    uri: &str,
    limit: u64,
    pointer: &str,
) -> Result<(Vec<u8>, Option<String>), At> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let Some((meta, payload)) = rest.split_once(',') else {
            return fail(ErrorKind::Buffer, pointer, "data: URI without a comma");
        };
        let Some(mime) = meta.strip_suffix(";base64") else {
            return fail(ErrorKind::Buffer, pointer, "data: URI is not base64");
        };
        if payload.len() as u64 / 4 * 3 > limit {
            return fail(
                ErrorKind::Limit,
                pointer,
                format!(
                    "data: URI of {} characters is over the limit of {limit} bytes",
                    payload.len()
                ),
            );
        }
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(payload.trim_end())
            .map_err(|e| {
                At::new(
                    ErrorKind::Buffer,
                    pointer,
                    format!("data: URI is not valid base64: {e}"),
                )
            })?;
        return Ok((bytes, Some(mime.to_string())));
    }
    if uri.contains("://") {
        return fail(
            ErrorKind::Io,
            pointer,
            format!("URI {uri} is not a relative file path"),
        );
    }
    let path = dir.join(percent_decode(uri));
    let io = |e: std::io::Error| {
        At::new(
            ErrorKind::Io,
            pointer,
            format!("cannot read {uri} ({}): {e}", path.display()),
        )
    };
    let len = std::fs::metadata(&path).map_err(io)?.len();
    if len > limit {
        return fail(
            ErrorKind::Limit,
            pointer,
            format!("{uri} is {len} bytes, over the limit of {limit}"),
        );
    }
    Ok((std::fs::read(&path).map_err(io)?, None))
}

/// `%20` and friends decoded; invalid escapes are kept as written.
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%'
            && let Some(v) = s
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        {
            out.push(v);
            i += 3;
            continue;
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_escapes_decode() {
        assert_eq!(percent_decode("a%20b.bin"), "a b.bin");
        assert_eq!(percent_decode("100%"), "100%");
    }

    #[test]
    fn glb_header_problems_are_named() {
        assert!(split_glb(b"glTF").unwrap_err().message.contains("shorter"));
        let mut bad = b"glTF".to_vec();
        bad.extend(1u32.to_le_bytes());
        bad.extend(12u32.to_le_bytes());
        assert!(split_glb(&bad).unwrap_err().message.contains("version 1"));
    }
}
