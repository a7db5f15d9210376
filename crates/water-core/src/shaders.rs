//! Every shader, composed from the files in `shaders/` at compile time.
//! (`crates/water-core/shaders` links to the workspace's `shaders/`, and
//! `cargo package` copies the files, so this works from any workspace.)

macro_rules! wgsl {
    ($($file:literal),+ $(,)?) => {
        concat!($(include_str!(concat!("../shaders/", $file)), "\n"),+)
    };
}

/// The scene for the main pass and the discard-clipped offscreen passes.
pub const SCENE: &str = wgsl!("color.wgsl", "common.wgsl", "scene.wgsl");
/// The scene with hardware clip distances (needs `Features::CLIP_DISTANCES`).
pub const SCENE_CLIPPED: &str = wgsl!(
    "enable_clip_distances.wgsl",
    "color.wgsl",
    "common.wgsl",
    "scene.wgsl",
    "scene_clip_hw.wgsl",
);
pub const SKY: &str = wgsl!("color.wgsl", "common.wgsl", "sky.wgsl");
pub const WATER: &str = wgsl!("color.wgsl", "common.wgsl", "water.wgsl");
pub const BLIT: &str = wgsl!("color.wgsl", "blit.wgsl");

/// Every composed shader with its name.
pub const ALL: &[(&str, &str)] = &[
    ("scene", SCENE),
    ("scene_clipped", SCENE_CLIPPED),
    ("sky", SKY),
    ("water", WATER),
    ("blit", BLIT),
];

#[cfg(test)]
mod tests {
    use super::*;

    fn validate(name: &str, src: &str) -> (naga::Module, naga::valid::ModuleInfo) {
        let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
        let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {e:?}"));
        (module, info)
    }

    #[test]
    fn every_shader_parses_and_validates() {
        for (name, src) in ALL {
            validate(name, src);
        }
    }

    fn struct_size(module: &naga::Module, name: &str) -> u32 {
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).unwrap();
        let (handle, _) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no struct {name}"));
        layouter[handle].size
    }

    #[test]
    fn gpu_structs_match_their_wgsl_twins() {
        use crate::gpu_types::*;
        let (module, _) = validate("water", WATER);
        assert_eq!(struct_size(&module, "View") as usize, std::mem::size_of::<GpuView>());
        assert_eq!(struct_size(&module, "Frame") as usize, std::mem::size_of::<GpuFrame>());
        // The vertex: every attribute fits the stride in order.
        let end = GpuVertex::ATTRIBUTES
            .last()
            .map(|a| a.offset + a.format.size())
            .unwrap();
        assert_eq!(end as usize, std::mem::size_of::<GpuVertex>());
    }

    #[test]
    fn hardware_clip_distances_stay_out_of_the_fragment_stage() {
        let (module, _) = validate("scene_clipped", SCENE_CLIPPED);
        for ep in module
            .entry_points
            .iter()
            .filter(|e| e.stage == naga::ShaderStage::Fragment)
        {
            for arg in &ep.function.arguments {
                let ty = &module.types[arg.ty];
                if let naga::TypeInner::Struct { members, .. } = &ty.inner {
                    for m in members {
                        assert!(
                            !matches!(m.binding, Some(naga::Binding::BuiltIn(naga::BuiltIn::ClipDistances))),
                            "{} reads clip_distances",
                            ep.name
                        );
                    }
                }
            }
        }
    }
}
