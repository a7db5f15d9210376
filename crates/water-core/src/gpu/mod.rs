//! GPU helpers: the target conventions (depth direction, formats,
//! encoding), the GPU twins of the WGSL structs, pipeline and texture
//! helpers, the DU/DV and normal maps, GPU timestamps.

pub(crate) mod formats;
pub(crate) mod gpu_timer;
pub(crate) mod gpu_types;
pub(crate) mod gpu_util;
pub(crate) mod limits;
pub(crate) mod maps;
pub(crate) mod noise;
pub(crate) mod readback;
