//! Every shader, composed from the files in `shaders/` at compile time.
//! (`crates/water-core/shaders` links to the workspace's `shaders/`, and
//! `cargo package` copies the files, so this works from any workspace.)

macro_rules! wgsl {
    ($($file:literal),+ $(,)?) => {
        concat!($(include_str!(concat!("../shaders/", $file)), "\n"),+)
    };
}

/// The view of one scene pass for an app's WGSL: the `WaterView` uniform
/// struct bound at group 0, binding 0 (`water_view`), and
/// `water_clip_distance(world_position) -> f32`, the paper's clip plane (keep
/// where `>= 0`). Put it in front of your shader's source:
///
/// ```
/// let source = format!("{}\n{}", water_core::shaders::WATER_VIEW, "
///     @vertex fn vs(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {
///         return water_view.clip_from_world * vec4<f32>(p, 1.0);
///     }");
/// # let _ = source;
/// ```
pub const WATER_VIEW: &str = include_str!("../shaders/water_view.wgsl");

/// `enable clip_distances;`: the first line of a shader that writes
/// `@builtin(clip_distances)` (needs `Features::CLIP_DISTANCES`).
pub const ENABLE_CLIP_DISTANCES: &str = include_str!("../shaders/enable_clip_distances.wgsl");

/// The mesh scene for the main pass, and offscreen with discard or oblique clipping.
pub const SCENE: &str = wgsl!(
    "color.wgsl",
    "water_view.wgsl",
    "sim_sample.wgsl",
    "common.wgsl",
    "scene.wgsl"
);
/// The mesh scene with hardware clip distances (needs `Features::CLIP_DISTANCES`).
pub const SCENE_CLIPPED: &str = wgsl!(
    "enable_clip_distances.wgsl",
    "color.wgsl",
    "water_view.wgsl",
    "sim_sample.wgsl",
    "common.wgsl",
    "scene.wgsl",
    "scene_clip_hw.wgsl",
);
/// The sky: a fullscreen triangle at the far plane, drawn after the scene so
/// it fills only the pixels nothing covered.
pub const SKY: &str = wgsl!("color.wgsl", "water_view.wgsl", "common.wgsl", "sky.wgsl");
/// The water surface, reading depth with `textureGather` (every backend but GL).
pub const WATER: &str = wgsl!(
    "color.wgsl",
    "water_view.wgsl",
    "sim_sample.wgsl",
    "common.wgsl",
    "water_depth_gather.wgsl",
    "water.wgsl"
);
/// The water surface for wgpu's GL backend (WebGL2): the same shader with
/// the depth targets bound as unfilterable float textures and read with
/// four nearest lookups (GLSL ES 3.0 has no `textureGather`, and no read of
/// a depth texture without a comparison).
pub const WATER_SAMPLED_DEPTH: &str = wgsl!(
    "color.wgsl",
    "water_view.wgsl",
    "sim_sample.wgsl",
    "common.wgsl",
    "water_depth_sampled.wgsl",
    "water.wgsl"
);
/// Copies a texture to the whole target (the reflection and refraction
/// debug views).
pub const BLIT: &str = wgsl!("color.wgsl", "blit.wgsl");
/// The wave simulation's height field for shaders that draw, bound at group 2
/// (`water_sim_height(xz)`, `water_sim_sample(xz) -> vec3(h, dh/dx, dh/dz)`,
/// `water_sim_curvature(xz)`).
pub const WATER_SIMULATION: &str = include_str!("../shaders/sim_sample.wgsl");
/// Compute: one step of the wave simulation's height field (wave equation,
/// damping, this step's pushes).
pub const SIM_STEP: &str = wgsl!("sim_common.wgsl", "sim_step.wgsl");
/// Compute: one step's pushes, summed per cell into the buffer the step reads.
pub const SIM_PUSH: &str = wgsl!("sim_common.wgsl", "sim_push.wgsl");
/// Compute: the simulation's walls and wave speeds from a top-down depth
/// pass of the scene.
pub const SIM_GROUND: &str = wgsl!("sim_common.wgsl", "sim_ground.wgsl");
/// Compute: the height, slope and curvature texture the water and the scene
/// sample, once a frame from the latest state.
pub const SIM_SURFACE: &str = wgsl!("sim_common.wgsl", "sim_surface.wgsl");
/// Compute: the simulation's height, slope and velocity at points (`SurfaceQuery`).
pub const SIM_QUERY: &str = wgsl!("sim_common.wgsl", "sim_query.wgsl");
/// Props (boxes and balls an app moves, `Props`).
pub const PROPS: &str = wgsl!("water_view.wgsl", "props.wgsl");
/// The boxes of bodies of water, depth-tested with an occlusion query each.
pub const OCCLUSION: &str = include_str!("../shaders/occlusion.wgsl");

/// Every composed shader with its name.
pub const ALL: &[(&str, &str)] = &[
    ("water_view", WATER_VIEW),
    ("scene", SCENE),
    ("scene_clipped", SCENE_CLIPPED),
    ("sky", SKY),
    ("water", WATER),
    ("water_sampled_depth", WATER_SAMPLED_DEPTH),
    ("blit", BLIT),
    ("sim_step", SIM_STEP),
    ("sim_push", SIM_PUSH),
    ("sim_ground", SIM_GROUND),
    ("sim_surface", SIM_SURFACE),
    ("occlusion", OCCLUSION),
    ("sim_query", SIM_QUERY),
    ("props", PROPS),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Shaders outside the library: the examples' and the tests' materials
    /// (composed with [`WATER_VIEW`], or, for an engine's own, alone).
    const APP_SHADERS: &[(&str, &str)] = &[
        ("own_scene example", wgsl!("water_view.wgsl", "examples/own_scene.wgsl")),
        (
            "own_scene example, hardware clipping",
            wgsl!(
                "enable_clip_distances.wgsl",
                "water_view.wgsl",
                "examples/own_scene.wgsl",
                "examples/own_scene_clip_hw.wgsl"
            ),
        ),
        ("app scene test", wgsl!("water_view.wgsl", "tests/app_scene.wgsl")),
        (
            "app scene test, hardware clipping",
            wgsl!(
                "enable_clip_distances.wgsl",
                "water_view.wgsl",
                "tests/app_scene.wgsl",
                "tests/app_scene_clip_hw.wgsl"
            ),
        ),
        ("engine views test", wgsl!("tests/engine_views.wgsl")),
        ("own_views example", wgsl!("examples/own_views.wgsl")),
        ("own_views example, tonemap", wgsl!("examples/own_views_tonemap.wgsl")),
    ];

    fn every_shader() -> impl Iterator<Item = &'static (&'static str, &'static str)> {
        ALL.iter().chain(APP_SHADERS)
    }

    fn validate(name: &str, src: &str) -> (naga::Module, naga::valid::ModuleInfo) {
        let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(src)));
        let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {e:?}"));
        (module, info)
    }

    #[test]
    fn every_shader_parses_and_validates() {
        for (name, src) in every_shader() {
            validate(name, src);
        }
    }

    /// The fragment stage of a water shader as wgpu's GL backend writes it
    /// for WebGL2: GLSL ES 3.00 from naga. (Run in a browser by web/test_browser.py.)
    fn webgl_fragment(src: &str) -> Result<String, String> {
        use naga::back::glsl;
        let (module, info) = validate("water", src);
        let stage = Some((naga::ShaderStage::Fragment, "fs_water"));
        let (module, info) =
            naga::back::pipeline_constants::process_overrides(&module, &info, stage, &Default::default())
                .map_err(|e| format!("{e:?}"))?;
        let options = glsl::Options {
            version: glsl::Version::Embedded {
                version: 300,
                is_webgl: true,
            },
            ..Default::default()
        };
        let pipeline = glsl::PipelineOptions {
            shader_stage: naga::ShaderStage::Fragment,
            entry_point: "fs_water".into(),
            multiview: None,
        };
        let mut out = String::new();
        glsl::Writer::new(&mut out, &module, &info, &options, &pipeline, Default::default())
            .and_then(|mut w| w.write())
            .map_err(|e| format!("{e:?}"))?;
        Ok(out)
    }

    #[test]
    fn only_the_sampled_depth_water_is_valid_glsl_es_300() {
        let sampled = webgl_fragment(WATER_SAMPLED_DEPTH).expect("the WebGL2 variant becomes GLSL ES 3.00");
        assert!(
            !sampled.contains("textureGather") && !sampled.contains("Shadow"),
            "{sampled}"
        );
        assert!(sampled.contains("textureLod("), "four nearest lookups: {sampled}");
        // naga writes the gather as `textureGather` of a sampler2DShadow,
        // which GLSL ES 3.00 (WebGL2) does not have: ANGLE rejects it.
        let gathering = webgl_fragment(WATER).expect("naga writes the gathering variant too");
        assert!(
            gathering.contains("sampler2DShadow") && gathering.contains("textureGather("),
            "{gathering}"
        );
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
        use crate::gpu::gpu_types::*;
        let (module, _) = validate("water", WATER);
        assert_eq!(
            struct_size(&module, "WaterView") as usize,
            std::mem::size_of::<GpuWaterView>()
        );
        assert_eq!(struct_size(&module, "Water") as usize, std::mem::size_of::<GpuWater>());
        let (module, _) = validate("scene", SCENE);
        assert_eq!(
            struct_size(&module, "MeshShading") as usize,
            std::mem::size_of::<GpuMeshShading>()
        );
        // The simulation's uniform, as its kernels and the drawing shaders read it.
        let (module, _) = validate("sim_step", SIM_STEP);
        assert_eq!(struct_size(&module, "Sim") as usize, std::mem::size_of::<GpuSim>());
        let (module, _) = validate("water", WATER);
        assert_eq!(struct_size(&module, "WaterSim") as usize, std::mem::size_of::<GpuSim>());
        let (module, _) = validate("occlusion", OCCLUSION);
        assert_eq!(
            struct_size(&module, "OcclusionBoxes") as usize,
            std::mem::size_of::<GpuOcclusionBoxes>()
        );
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

    /// What a value depends on, from least to most.
    #[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
    enum Dep {
        Constant,
        Uniform,
        Varying,
    }

    struct DepScan<'a> {
        module: &'a naga::Module,
        function: &'a naga::Function,
        locals: std::collections::HashMap<naga::Handle<naga::LocalVariable>, Dep>,
    }

    impl DepScan<'_> {
        fn expr(&self, h: naga::Handle<naga::Expression>) -> Dep {
            use naga::Expression as E;
            let all =
                |hs: &[naga::Handle<naga::Expression>]| hs.iter().map(|&h| self.expr(h)).max().unwrap_or(Dep::Constant);
            match &self.function.expressions[h] {
                E::Literal(_) | E::Constant(_) | E::Override(_) | E::ZeroValue(_) => Dep::Constant,
                E::GlobalVariable(g) => match self.module.global_variables[*g].space {
                    naga::AddressSpace::Uniform => Dep::Uniform,
                    _ => Dep::Varying,
                },
                E::LocalVariable(l) => self.locals.get(l).copied().unwrap_or(Dep::Constant),
                E::Load { pointer } => self.expr(*pointer),
                E::AccessIndex { base, .. } => self.expr(*base),
                E::Access { base, index } => all(&[*base, *index]),
                E::Splat { value, .. } => self.expr(*value),
                E::Swizzle { vector, .. } => self.expr(*vector),
                E::Compose { components, .. } => all(components),
                E::Unary { expr, .. } | E::As { expr, .. } => self.expr(*expr),
                E::Binary { left, right, .. } => all(&[*left, *right]),
                E::Select {
                    condition,
                    accept,
                    reject,
                } => all(&[*condition, *accept, *reject]),
                E::Relational { argument, .. } => self.expr(*argument),
                E::Math {
                    arg, arg1, arg2, arg3, ..
                } => {
                    let rest: Vec<_> = [arg1, arg2, arg3].into_iter().flatten().copied().collect();
                    self.expr(*arg).max(all(&rest))
                }
                // Arguments, call results, texture reads, builtins...
                _ => Dep::Varying,
            }
        }

        /// A local depends on its initialiser and on everything stored into it.
        fn settle_locals(&mut self) {
            loop {
                let mut changed = false;
                let mut stores = Vec::new();
                collect_stores(&self.function.body, &mut stores);
                for (l, var) in self.function.local_variables.iter() {
                    let mut d = var.init.map_or(Dep::Constant, |i| self.expr(i));
                    for &(pointer, value) in &stores {
                        if self.root_local(pointer) == Some(l) {
                            d = d.max(self.expr(value));
                        }
                    }
                    if self.locals.get(&l) != Some(&d) {
                        self.locals.insert(l, d);
                        changed = true;
                    }
                }
                if !changed {
                    return;
                }
            }
        }

        fn root_local(&self, mut h: naga::Handle<naga::Expression>) -> Option<naga::Handle<naga::LocalVariable>> {
            loop {
                match &self.function.expressions[h] {
                    naga::Expression::LocalVariable(l) => return Some(*l),
                    naga::Expression::Access { base, .. } | naga::Expression::AccessIndex { base, .. } => h = *base,
                    _ => return None,
                }
            }
        }

        fn branches(&self, block: &naga::Block, out: &mut Vec<naga::Handle<naga::Expression>>) {
            for s in block.iter() {
                match s {
                    naga::Statement::Block(b) => self.branches(b, out),
                    naga::Statement::If {
                        condition,
                        accept,
                        reject,
                    } => {
                        out.push(*condition);
                        self.branches(accept, out);
                        self.branches(reject, out);
                    }
                    naga::Statement::Switch { selector, cases } => {
                        out.push(*selector);
                        for c in cases {
                            self.branches(&c.body, out);
                        }
                    }
                    naga::Statement::Loop {
                        body,
                        continuing,
                        break_if,
                    } => {
                        out.extend(*break_if);
                        self.branches(body, out);
                        self.branches(continuing, out);
                    }
                    _ => {}
                }
            }
        }
    }

    fn collect_stores(
        block: &naga::Block,
        out: &mut Vec<(naga::Handle<naga::Expression>, naga::Handle<naga::Expression>)>,
    ) {
        for s in block.iter() {
            match s {
                naga::Statement::Store { pointer, value } => out.push((*pointer, *value)),
                naga::Statement::Block(b) => collect_stores(b, out),
                naga::Statement::If { accept, reject, .. } => {
                    collect_stores(accept, out);
                    collect_stores(reject, out);
                }
                naga::Statement::Switch { cases, .. } => cases.iter().for_each(|c| collect_stores(&c.body, out)),
                naga::Statement::Loop { body, continuing, .. } => {
                    collect_stores(body, out);
                    collect_stores(continuing, out);
                }
                _ => {}
            }
        }
    }

    /// Branch and loop conditions made only of uniform buffer values (and
    /// constants), per function. Mesa's lavapipe 22.x inlines such uniforms
    /// and recompiles the shader at every bind without freeing the old one
    /// (1.6 MiB per frame here), so switches on parameters must be `select`s.
    /// Conditions reached through a function argument are not followed.
    fn uniform_only_branches(module: &naga::Module) -> Vec<String> {
        let functions = module
            .functions
            .iter()
            .map(|(_, f)| f)
            .chain(module.entry_points.iter().map(|e| &e.function));
        let mut found = Vec::new();
        for function in functions {
            let mut scan = DepScan {
                module,
                function,
                locals: Default::default(),
            };
            scan.settle_locals();
            let mut conditions = Vec::new();
            scan.branches(&function.body, &mut conditions);
            for c in conditions {
                if scan.expr(c) == Dep::Uniform {
                    found.push(format!(
                        "{}: {:?}",
                        function.name.as_deref().unwrap_or("?"),
                        function.expressions[c]
                    ));
                }
            }
        }
        found
    }

    #[test]
    fn no_branch_or_loop_depends_only_on_uniforms() {
        for (name, src) in every_shader() {
            let (module, _) = validate(name, src);
            let found = uniform_only_branches(&module);
            assert!(found.is_empty(), "{name}: conditions on uniforms alone: {found:?}");
        }
    }

    #[test]
    fn the_uniform_branch_check_finds_them() {
        let src = concat!(
            include_str!("../shaders/water_view.wgsl"),
            "
@fragment fn a(@location(0) x: f32) -> @location(0) vec4<f32> {
    var c = x;
    if (water_view.pass_info.x > 0.5 && x > 0.0) { c = 1.0; }
    for (var i = 0u; i < u32(water_view.pass_info.w); i++) { c += 1.0; }
    if (x > water_view.pass_info.y) { c = 2.0; }
    var m = water_view.pass_info.z;
    if (m > 1.0) { c = 3.0; }
    return vec4<f32>(c);
}"
        );
        let (module, _) = validate("probe", src);
        let found = uniform_only_branches(&module);
        // The `&&`'s left side, the loop bound and the local holding a uniform;
        // not the comparison with the varying.
        assert_eq!(found.len(), 3, "{found:#?}");
    }
}
