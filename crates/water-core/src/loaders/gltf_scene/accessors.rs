//! Buffers, views and accessors, every offset, stride and count checked against the bytes present.

use super::{Loader, MAX_IMPLICIT_ELEMENTS};
use crate::error::SceneError;
use gltf::json;
use json::accessor::{ComponentType, Type};
use json::validation::Checked;
use std::borrow::Cow;

/// The bytes of one buffer view, checked to lie inside its buffer.
#[derive(Clone, Copy, Debug)]
pub(super) struct ViewRange {
    buffer: usize,
    start: usize,
    len: usize,
    stride: Option<usize>,
}

fn component_size(c: ComponentType) -> usize {
    match c {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        ComponentType::U32 | ComponentType::F32 => 4,
    }
}

fn component_count(t: Type) -> usize {
    match t {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

/// One component as a float: normalised integers to 0..1 (unsigned) or
/// -1..1 (signed), as glTF says; `b` holds exactly the component's bytes.
pub(super) fn to_f32(c: ComponentType, normalized: bool, b: &[u8]) -> f32 {
    match c {
        ComponentType::I8 => {
            let v = b[0] as i8 as f32;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        ComponentType::U8 => {
            let v = b[0] as f32;
            if normalized { v / 255.0 } else { v }
        }
        ComponentType::I16 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized { (v / 32767.0).max(-1.0) } else { v }
        }
        ComponentType::U16 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized { v / 65535.0 } else { v }
        }
        ComponentType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        ComponentType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// One unsigned integer component (indices).
pub(super) fn to_u32(c: ComponentType, _normalized: bool, b: &[u8]) -> u32 {
    match c {
        ComponentType::U8 | ComponentType::I8 => b[0] as u32,
        ComponentType::U16 | ComponentType::I16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        ComponentType::U32 | ComponentType::F32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

impl<'a> Loader<'a> {
    /// Makes sure buffer `index` is loaded and as long as it says.
    fn load_buffer(&mut self, index: usize) -> Result<(), SceneError> {
        if self.buffers.contains_key(&index) {
            return Ok(());
        }
        let Some(buffer) = self.root.buffers.get(index) else {
            return Err(self.err(format!("buffer {index} does not exist")));
        };
        let data: Cow<'a, [u8]> = match (&buffer.uri, self.bin) {
            (Some(uri), _) => Cow::Owned(self.resolve_uri(uri, &format!("buffer {index}"))?.0),
            (None, Some(bin)) if index == 0 => Cow::Borrowed(bin),
            (None, None) if index == 0 && self.glb => {
                return Err(self.err("buffer 0 refers to the GLB's binary chunk, which the file lacks".into()));
            }
            (None, _) => return Err(self.err(format!("buffer {index} has no uri"))),
        };
        let declared = buffer.byte_length.0;
        if (data.len() as u64) < declared {
            return Err(self.err(format!(
                "buffer {index} holds {} bytes but its byteLength is {declared} (truncated?)",
                data.len()
            )));
        }
        self.buffers.insert(index, data);
        Ok(())
    }

    fn buffer_data(&self, index: usize) -> &[u8] {
        self.buffers.get(&index).map_or(&[], |b| b.as_ref())
    }

    /// Buffer view `index`, loaded and checked to lie inside its buffer.
    pub(super) fn view_range(&mut self, index: usize, what: &str) -> Result<ViewRange, SceneError> {
        let Some(view) = self.root.buffer_views.get(index) else {
            return Err(self.err(format!("{what}: buffer view {index} does not exist")));
        };
        let buffer = view.buffer.value();
        self.load_buffer(buffer)?;
        let held = self.buffer_data(buffer).len() as u64;
        let start = view.byte_offset.map_or(0, |o| o.0);
        let len = view.byte_length.0;
        let end = start.checked_add(len).filter(|&e| e <= held);
        let Some(end) = end else {
            return Err(self.err(format!(
                "{what}: buffer view {index} covers bytes {start}..{} of buffer {buffer}, which holds {held}",
                start.saturating_add(len)
            )));
        };
        let stride = match view.byte_stride {
            Some(s) if !(4..=252).contains(&s.0) => {
                return Err(self.err(format!(
                    "{what}: buffer view {index} has byteStride {} (it must be 4 to 252)",
                    s.0
                )));
            }
            s => s.map(|s| s.0),
        };
        Ok(ViewRange {
            buffer,
            start: start as usize,
            len: (end - start) as usize,
            stride,
        })
    }

    pub(super) fn view_bytes(&self, r: &ViewRange) -> &[u8] {
        self.buffer_data(r.buffer).get(r.start..r.start + r.len).unwrap_or(&[])
    }

    /// The element count of accessor `index`, if it exists.
    pub(super) fn accessor_count(&self, index: usize) -> Option<u64> {
        self.root.accessors.get(index).map(|a| a.count.0)
    }

    /// Accessor `index` as `count * components` values, each component
    /// converted by `convert`; `allowed` are the element types accepted.
    /// Every byte read is checked to lie inside its view first.
    pub(super) fn read_accessor<T: Copy + Default>(
        &mut self,
        index: usize,
        what: &str,
        allowed: &[Type],
        integer_only: bool,
        convert: fn(ComponentType, bool, &[u8]) -> T,
    ) -> Result<(Vec<T>, usize), SceneError> {
        let root = self.root;
        let Some(acc) = root.accessors.get(index) else {
            return Err(self.err(format!("{what}: accessor {index} does not exist")));
        };
        let what = format!("accessor {index} ({what})");
        let Checked::Valid(json::accessor::GenericComponentType(comp)) = acc.component_type else {
            return Err(self.err(format!("{what}: invalid componentType")));
        };
        let Checked::Valid(ty) = acc.type_ else {
            return Err(self.err(format!("{what}: invalid type")));
        };
        if !allowed.contains(&ty) {
            let names: Vec<&str> = allowed.iter().map(|&t| type_name(t)).collect();
            return Err(self.err(format!(
                "{what}: is {} but must be {}",
                type_name(ty),
                names.join(" or ")
            )));
        }
        if integer_only && !matches!(comp, ComponentType::U8 | ComponentType::U16 | ComponentType::U32) {
            return Err(self.err(format!(
                "{what}: indices must be unsigned bytes, shorts or ints, not {comp:?}"
            )));
        }
        let n = component_count(ty);
        let size = component_size(comp);
        let elem = n * size;
        let count = usize::try_from(acc.count.0).unwrap_or(usize::MAX);
        let normalized = acc.normalized;

        let mut out: Vec<T>;
        if let Some(view) = acc.buffer_view {
            let r = self.view_range(view.value(), &what)?;
            let stride = r.stride.unwrap_or(elem);
            if stride < elem {
                return Err(self.err(format!(
                    "{what}: byteStride {stride} of buffer view {} is less than the {elem} bytes of one element",
                    view.value()
                )));
            }
            let offset = acc.byte_offset.map_or(0, |o| o.0);
            if count > 0 {
                let need = (count as u64 - 1)
                    .checked_mul(stride as u64)
                    .and_then(|v| v.checked_add(offset))
                    .and_then(|v| v.checked_add(elem as u64));
                if need.is_none_or(|need| need > r.len as u64) {
                    return Err(self.err(format!(
                        "{what}: {count} elements from byte {offset} run past the end of buffer view {}, which holds {} bytes",
                        view.value(),
                        r.len
                    )));
                }
            }
            let bytes = self.view_bytes(&r);
            let offset = offset as usize;
            out = Vec::with_capacity(count * n);
            for i in 0..count {
                let at = offset + i * stride;
                for j in 0..n {
                    let b = &bytes[at + j * size..at + (j + 1) * size];
                    out.push(convert(comp, normalized, b));
                }
            }
        } else {
            if acc.sparse.is_none() {
                return Err(self.err(format!("{what}: has neither bufferView nor sparse values")));
            }
            if count > self.implicit_left {
                return Err(self.err(format!(
                    "{what}: {count} elements with no buffer view exceed the limit of {MAX_IMPLICIT_ELEMENTS} for all such accessors"
                )));
            }
            self.implicit_left -= count;
            out = vec![T::default(); count * n];
        }

        if let Some(sparse) = &acc.sparse {
            let s = usize::try_from(sparse.count.0).unwrap_or(usize::MAX);
            if s > count {
                return Err(self.err(format!("{what}: {s} sparse values for {count} elements")));
            }
            let Checked::Valid(json::accessor::IndexComponentType(index_comp)) = sparse.indices.component_type else {
                return Err(self.err(format!("{what}: invalid sparse index componentType")));
            };
            let index_size = component_size(index_comp);
            let ri = self.view_range(sparse.indices.buffer_view.value(), &format!("{what} sparse indices"))?;
            let rv = self.view_range(sparse.values.buffer_view.value(), &format!("{what} sparse values"))?;
            let (io, vo) = (sparse.indices.byte_offset.0, sparse.values.byte_offset.0);
            let fits = |offset: u64, each: usize, r: &ViewRange| {
                (s as u64)
                    .checked_mul(each as u64)
                    .and_then(|v| v.checked_add(offset))
                    .is_some_and(|end| end <= r.len as u64)
            };
            if !fits(io, index_size, &ri) {
                return Err(self.err(format!("{what}: sparse indices run past the end of their buffer view")));
            }
            if !fits(vo, elem, &rv) {
                return Err(self.err(format!("{what}: sparse values run past the end of their buffer view")));
            }
            let (ib, vb) = (self.view_bytes(&ri), self.view_bytes(&rv));
            let (io, vo) = (io as usize, vo as usize);
            for k in 0..s {
                let at = io + k * index_size;
                let target = to_u32(index_comp, false, &ib[at..at + index_size]) as usize;
                if target >= count {
                    return Err(self.err(format!("{what}: sparse index {target} is past its {count} elements")));
                }
                for j in 0..n {
                    let at = vo + k * elem + j * size;
                    out[target * n + j] = convert(comp, normalized, &vb[at..at + size]);
                }
            }
        }
        Ok((out, n))
    }

    pub(super) fn read_floats(
        &mut self,
        index: usize,
        what: &str,
        allowed: &[Type],
    ) -> Result<(Vec<f32>, usize), SceneError> {
        self.read_accessor(index, what, allowed, false, to_f32)
    }
}
