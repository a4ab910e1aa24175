//! Accessors: every buffer view and accessor checked against the declared buffer lengths
//! (before any buffer is read), then typed reads with normalized integers and sparse
//! substitution applied.
//!
//! Reads are bounds-checked by construction: [`check_layout`] has proved every byte range
//! fits, and [`load_buffers`](crate::read::load_buffers) made each buffer exactly its
//! declared length, so a read never indexes past the data.

use gltf::accessor::{DataType, Dimensions};

use crate::error::{At, ErrorKind, fail};
use crate::limits::MAX_ELEMENTS;

fn accessor_ptr(i: usize) -> String {
    format!("/accessors/{i}")
}

/// Checks that every buffer view fits its buffer and every accessor (sparse parts
/// included) fits its buffer view, with a stride no smaller than its element, and a count
/// under [`MAX_ELEMENTS`].
pub(crate) fn check_layout(doc: &gltf::Document) -> Result<(), At> {
    for view in doc.views() {
        let i = view.index();
        let buffer_len = view.buffer().length();
        let (offset, len) = (view.offset(), view.length());
        let fits = offset.checked_add(len).is_some_and(|end| end <= buffer_len);
        if !fits {
            let field = if offset >= buffer_len && len > 0 {
                "byteOffset"
            } else {
                "byteLength"
            };
            return fail(
                ErrorKind::BufferView,
                format!("/bufferViews/{i}/{field}"),
                format!(
                    "buffer view too long: bytes {offset}..{} do not fit buffer {} (byteLength {buffer_len})",
                    offset as u128 + len as u128,
                    view.buffer().index()
                ),
            );
        }
    }
    for acc in doc.accessors() {
        let i = acc.index();
        let count = acc.count();
        if count > MAX_ELEMENTS {
            return fail(
                ErrorKind::Limit,
                accessor_ptr(i),
                format!("count {count} is over the limit of {MAX_ELEMENTS} elements"),
            );
        }
        let elem = acc.size();
        if let Some(view) = acc.view() {
            let stride = view.stride().unwrap_or(elem);
            if stride < elem {
                return fail(
                    ErrorKind::Accessor,
                    accessor_ptr(i),
                    format!(
                        "small byte stride: buffer view {} has byteStride {stride}, less than the accessor's element size {elem}",
                        view.index()
                    ),
                );
            }
            check_range(
                i,
                "",
                acc.offset(),
                stride,
                elem,
                count,
                view.length(),
                view.index(),
            )?;
        }
        if let Some(sparse) = acc.sparse() {
            let n = sparse.count();
            if n > count {
                return fail(
                    ErrorKind::Accessor,
                    format!("{}/sparse/count", accessor_ptr(i)),
                    format!("sparse count {n} exceeds the accessor's count {count}"),
                );
            }
            let idx = sparse.indices();
            let idx_size = idx.index_type().size();
            let v = idx.view();
            check_range(
                i,
                "/sparse/indices",
                idx.offset(),
                idx_size,
                idx_size,
                n,
                v.length(),
                v.index(),
            )?;
            let vals = sparse.values();
            let v = vals.view();
            check_range(
                i,
                "/sparse/values",
                vals.offset(),
                elem,
                elem,
                n,
                v.length(),
                v.index(),
            )?;
        }
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn check_range(
    accessor: usize,
    part: &str,
    offset: usize,
    stride: usize,
    elem: usize,
    count: usize,
    view_len: usize,
    view: usize,
) -> Result<(), At> {
    if count == 0 {
        return Ok(());
    }
    let end = (count as u128 - 1) * stride as u128 + elem as u128 + offset as u128;
    if end > view_len as u128 {
        return fail(
            ErrorKind::Accessor,
            format!("{}{part}", accessor_ptr(accessor)),
            format!(
                "{count} elements from byte {offset} need {end} bytes of buffer view {view}, which has {view_len}"
            ),
        );
    }
    Ok(())
}

fn component(data: &[u8], at: usize, ty: DataType, normalized: bool) -> f32 {
    let b = |k: usize| data[at + k];
    match ty {
        DataType::I8 => {
            let v = b(0) as i8 as f32;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U8 => {
            let v = b(0) as f32;
            if normalized { v / 255.0 } else { v }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([b(0), b(1)]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([b(0), b(1)]) as f32;
            if normalized { v / 65535.0 } else { v }
        }
        DataType::U32 => {
            let v = u32::from_le_bytes([b(0), b(1), b(2), b(3)]) as f32;
            if normalized { v / u32::MAX as f32 } else { v }
        }
        DataType::F32 => f32::from_le_bytes([b(0), b(1), b(2), b(3)]),
    }
}

fn index_at(data: &[u8], at: usize, size: usize) -> u32 {
    match size {
        1 => data[at] as u32,
        2 => u16::from_le_bytes([data[at], data[at + 1]]) as u32,
        _ => u32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]]),
    }
}

/// The number of components of a vector or scalar accessor (matrices are not attributes).
fn components(d: Dimensions) -> Option<usize> {
    match d {
        Dimensions::Scalar => Some(1),
        Dimensions::Vec2 => Some(2),
        Dimensions::Vec3 => Some(3),
        Dimensions::Vec4 => Some(4),
        _ => None,
    }
}

/// Reads an accessor as `count × N` floats (normalized integers mapped to [0, 1] or
/// [−1, 1], sparse values substituted). Refused: a matrix accessor, a sparse index out of
/// range or not increasing, a non-finite value.
pub(crate) fn read_floats(
    acc: &gltf::Accessor<'_>,
    buffers: &[Vec<u8>],
) -> Result<(Vec<f32>, usize), At> {
    let i = acc.index();
    let Some(n) = components(acc.dimensions()) else {
        return fail(
            ErrorKind::Accessor,
            accessor_ptr(i),
            format!("type {:?} cannot be a vertex attribute", acc.dimensions()),
        );
    };
    let (count, ty, normalized) = (acc.count(), acc.data_type(), acc.normalized());
    let csize = ty.size();
    let mut out = vec![0.0f32; count * n];
    if let Some(view) = acc.view() {
        let data = &buffers[view.buffer().index()];
        let stride = view.stride().unwrap_or(acc.size());
        let base = view.offset() + acc.offset();
        for e in 0..count {
            for c in 0..n {
                out[e * n + c] = component(data, base + e * stride + c * csize, ty, normalized);
            }
        }
    }
    if let Some(sparse) = acc.sparse() {
        let idx = sparse.indices();
        let iv = idx.view();
        let idata = &buffers[iv.buffer().index()];
        let isize = idx.index_type().size();
        let ibase = iv.offset() + idx.offset();
        let vals = sparse.values();
        let vv = vals.view();
        let vdata = &buffers[vv.buffer().index()];
        let vbase = vv.offset() + vals.offset();
        let mut last: Option<u32> = None;
        for k in 0..sparse.count() {
            let target = index_at(idata, ibase + k * isize, isize);
            if target as usize >= count || last.is_some_and(|l| target <= l) {
                return fail(
                    ErrorKind::Accessor,
                    format!("{}/sparse/indices", accessor_ptr(i)),
                    format!(
                        "sparse index {k} is {target}: indices must increase and stay below the count {count}"
                    ),
                );
            }
            last = Some(target);
            for c in 0..n {
                out[target as usize * n + c] =
                    component(vdata, vbase + k * acc.size() + c * csize, ty, normalized);
            }
        }
    }
    if let Some(bad) = out.iter().position(|v| !v.is_finite()) {
        return fail(
            ErrorKind::Accessor,
            accessor_ptr(i),
            format!(
                "element {} holds a non-finite value ({})",
                bad / n,
                out[bad]
            ),
        );
    }
    Ok((out, n))
}

/// Reads an index accessor (SCALAR of unsigned byte, short or int), sparse values applied.
pub(crate) fn read_indices(acc: &gltf::Accessor<'_>, buffers: &[Vec<u8>]) -> Result<Vec<u32>, At> {
    let i = acc.index();
    let ok_type = matches!(
        acc.data_type(),
        DataType::U8 | DataType::U16 | DataType::U32
    );
    if acc.dimensions() != Dimensions::Scalar || !ok_type || acc.normalized() {
        return fail(
            ErrorKind::Accessor,
            accessor_ptr(i),
            format!(
                "indices must be unnormalized SCALAR u8, u16 or u32, not {:?} {:?}",
                acc.dimensions(),
                acc.data_type()
            ),
        );
    }
    if acc.data_type() == DataType::U32 && acc.sparse().is_none() {
        // Exact for every u32 (a float round trip would not be).
        let mut out = vec![0u32; acc.count()];
        if let Some(view) = acc.view() {
            let data = &buffers[view.buffer().index()];
            let stride = view.stride().unwrap_or(4);
            let base = view.offset() + acc.offset();
            for (e, o) in out.iter_mut().enumerate() {
                *o = index_at(data, base + e * stride, 4);
            }
        }
        return Ok(out);
    }
    let (floats, _) = read_floats(acc, buffers)?;
    Ok(floats.into_iter().map(|f| f as u32).collect())
}
