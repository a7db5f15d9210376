//! The side panel's groups of parameters: water, waves, foam, crates, simulation, ripples, Fresnel, sun, quality.

use super::{WaterApp, sun_angles, sun_vector};
use crate::view3d::ViewStatus;
use egui::{Color32, RichText, Slider};
use water_core::params::range_of;
use water_core::{
    params::ClipMode, params::FresnelModel, params::OffscreenDetail, params::SpecularModel, params::WaterExtent,
};

impl WaterApp {
    pub(super) fn slider(ui: &mut egui::Ui, value: &mut f32, field: &str, label: &str, unit: &str) {
        let (min, max) = range_of(field).unwrap_or((0.0, 1.0));
        let logarithmic = min > 0.0 && max / min > 100.0;
        ui.add(
            Slider::new(value, min..=max)
                .text(label)
                .suffix(unit)
                .logarithmic(logarithmic)
                .clamping(egui::SliderClamping::Always),
        );
    }

    pub(super) fn color(ui: &mut egui::Ui, value: &mut [f32; 3], label: &str) {
        // Edit a copy: egui's picker round-trips the colour through HSV each
        // frame, which must not drift a value nobody touched.
        ui.horizontal(|ui| {
            let mut edited = *value;
            if ui.color_edit_button_rgb(&mut edited).changed() {
                *value = edited;
            }
            ui.label(label);
        });
    }

    /// A wrapped coloured line (long paths must not widen the panel).
    pub(super) fn note(ui: &mut egui::Ui, color: Color32, text: String) {
        ui.add(egui::Label::new(RichText::new(text).color(color)).wrap_mode(egui::TextWrapMode::Wrap));
    }

    /// The "Water" group: height, tint, haze, absorption, caustics.
    pub(super) fn water_section(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Water").default_open(true).show(ui, |ui| {
            let h = &mut self.params.water_height;
            let (lo, hi) = (self.bounds.min.y.min(*h) - 1.0, self.bounds.max.y.max(*h) + 1.0);
            ui.add(Slider::new(h, lo..=hi).text("Water height").suffix(" m"));
            Self::color(ui, &mut self.params.water_tint, "Water tint");
            Self::slider(ui, &mut self.params.tint_strength, "tint_strength", "Tint strength", "");
            Self::slider(ui, &mut self.params.haze_density, "haze_density", "Haze density", " /m");
            let p = &mut self.params;
            Self::slider(ui, &mut p.shore_softness, "shore_softness", "Shore softness", " m");
            for (i, channel) in ["red", "green", "blue"].iter().enumerate() {
                let label = format!("Absorption {channel}");
                Self::slider(ui, &mut p.absorption[i], "absorption", &label, " /m");
            }
            Self::color(ui, &mut p.deep_color, "Deep colour");
            Self::slider(ui, &mut p.caustic_strength, "caustic_strength", "Caustic strength", "");
            Self::slider(ui, &mut p.underwater_fog, "underwater_fog", "Underwater fog", " /m");
        });
    }

    /// The "Waves" group.
    pub(super) fn waves_section(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Waves").default_open(true).show(ui, |ui| {
            let p = &mut self.params;
            Self::slider(ui, &mut p.wave_amplitude, "wave_amplitude", "Wave amplitude", " m");
            Self::slider(ui, &mut p.wave_length, "wave_length", "Wave length", " m");
            Self::slider(ui, &mut p.wave_steepness, "wave_steepness", "Wave steepness", "");
        });
    }

    /// The "Foam" group.
    pub(super) fn foam_section(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Foam").default_open(false).show(ui, |ui| {
            let p = &mut self.params;
            Self::slider(ui, &mut p.foam_strength, "foam_strength", "Foam strength", "");
            Self::slider(
                ui,
                &mut p.foam_threshold,
                "foam_threshold",
                "Foaming crest height",
                " m",
            );
            Self::slider(ui, &mut p.foam_decay, "foam_decay", "Foam decay (to a tenth)", " s");
            Self::slider(ui, &mut p.foam_fold, "foam_fold", "Wave fold foam below", "");
            Self::slider(ui, &mut p.foam_shore, "foam_shore", "Shore foam depth", " m");
        });
    }

    /// The "Floating crates" group: dropping crates, and the model floating.
    pub(super) fn crates_section(&mut self, ui: &mut egui::Ui, status: &ViewStatus) {
        egui::CollapsingHeader::new("Floating crates")
            .default_open(false)
            .show(ui, |ui| {
                ui.checkbox(&mut self.drop_crates, "Clicks drop crates");
                ui.add(
                    Slider::new(&mut self.crate_size, 0.2..=5.0)
                        .text("Crate size")
                        .suffix(" m"),
                );
                ui.add(Slider::new(&mut self.crate_density, 0.05..=2.0).text("Crate density (water: 1)"));
                ui.horizontal(|ui| {
                    ui.label(format!("{} floating", status.crates));
                    if ui.button("Remove crates").clicked() {
                        self.remove_crates();
                    }
                });
                let floats = ui
                    .checkbox(&mut self.float_model, "The model floats")
                    .on_hover_text(
                        "The scene as a whole rides the water, as a box of its bounds as dense as the share of its height under the water (a loaded model: the Duck)",
                    );
                if floats.changed()
                    && let Ok(mut inbox) = self.inbox.lock()
                {
                    inbox.float_model = Some(self.float_model);
                }
            });
    }

    /// The "Simulation" group: the wave simulation, rain and pushes.
    pub(super) fn simulation_section(&mut self, ui: &mut egui::Ui, status: &ViewStatus) {
        egui::CollapsingHeader::new("Simulation")
            .default_open(true)
            .show(ui, |ui| {
                ui.add(
                    egui::Label::new(
                        RichText::new(
                            "Left-drag on the water pushes it; right-drag orbits (or left-drag off the water); middle- or shift-drag pans.",
                        )
                        .small(),
                    )
                    .wrap_mode(egui::TextWrapMode::Wrap),
                );
                if !status.simulation_available {
                    Self::note(
                        ui,
                        Color32::YELLOW,
                        "The wave simulation needs compute shaders, which this device lacks (WebGL2): the water does not move when pushed.".into(),
                    );
                }
                let p = &mut self.params;
                Self::slider(ui, &mut p.sim_wave_speed, "sim_wave_speed", "Simulated wave speed", " m/s");
                Self::slider(ui, &mut p.sim_damping, "sim_damping", "Simulation damping", " /s");
                ui.add(Slider::new(&mut p.sim_resolution, 64..=1024).text("Simulation cells").suffix(" per side"));
                ui.checkbox(&mut p.sim_shallow_water, "Shallow water slows waves");
                Self::slider(ui, &mut p.rain_rate, "rain_rate", "Rain", " drops/s/m²");
                ui.horizontal(|ui| {
                    ui.add(egui::DragValue::new(&mut p.rain_seed).prefix("rain seed "));
                });
                ui.add(Slider::new(&mut self.push_radius, 0.2..=10.0).text("Push radius").suffix(" m"));
                ui.add(Slider::new(&mut self.push_strength, -2.0..=2.0).text("Push strength").suffix(" m"));
                if ui.button("Reset water").clicked() {
                    self.reset_water();
                }
            });
    }

    /// The "Ripples" group: distortion and normal maps.
    pub(super) fn ripples_section(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Ripples")
            .default_open(true)
            .show(ui, |ui| {
                let p = &mut self.params;
                Self::slider(
                    ui,
                    &mut p.distortion_strength,
                    "distortion_strength",
                    "Distortion strength",
                    " uv",
                );
                Self::slider(ui, &mut p.wave_speed, "wave_speed", "Wave speed", " /s");
                Self::slider(ui, &mut p.dudv_tiling, "dudv_tiling", "DU/DV tiling", " /m");
                Self::slider(ui, &mut p.normal_flatness, "normal_flatness", "Normal flatness", "");
                Self::slider(
                    ui,
                    &mut p.normal_map_strength,
                    "normal_map_strength",
                    "Normal map strength",
                    "",
                );
                Self::slider(ui, &mut p.edge_fade, "edge_fade", "Edge fade", " uv");
                ui.checkbox(&mut p.foreground_rejection, "Foreground rejection");
            });
    }

    /// The "Fresnel and specular" group.
    pub(super) fn fresnel_section(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Fresnel and specular")
            .default_open(true)
            .show(ui, |ui| {
                let p = &mut self.params;
                Self::slider(ui, &mut p.fresnel_power, "fresnel_power", "Fresnel power", " (r)");
                Self::slider(
                    ui,
                    &mut p.specular_strength,
                    "specular_strength",
                    "Specular strength",
                    "",
                );
                Self::slider(
                    ui,
                    &mut p.specular_shininess,
                    "specular_shininess",
                    "Specular shininess",
                    "",
                );
                egui::ComboBox::from_label("Fresnel model")
                    .selected_text(match p.fresnel_model {
                        FresnelModel::Power => "(N·V)^r",
                        FresnelModel::Schlick => "Schlick",
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut p.fresnel_model, FresnelModel::Power, "(N·V)^r");
                        ui.selectable_value(&mut p.fresnel_model, FresnelModel::Schlick, "Schlick");
                    });
                egui::ComboBox::from_label("Specular model")
                    .selected_text(match p.specular_model {
                        SpecularModel::Phong => "Phong",
                        SpecularModel::Blinn => "Blinn-Phong",
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut p.specular_model, SpecularModel::Phong, "Phong");
                        ui.selectable_value(&mut p.specular_model, SpecularModel::Blinn, "Blinn-Phong");
                    });
            });
    }

    /// The "Sun" group: its direction and colour.
    pub(super) fn sun_section(&mut self, ui: &mut egui::Ui) {
        egui::CollapsingHeader::new("Sun").default_open(true).show(ui, |ui| {
            let (mut az, mut el) = sun_angles(self.params.sun_direction);
            let a = ui.add(Slider::new(&mut az, -180.0..=180.0).text("Sun azimuth").suffix("°"));
            let e = ui.add(Slider::new(&mut el, -10.0..=90.0).text("Sun elevation").suffix("°"));
            if a.changed() || e.changed() {
                self.params.sun_direction = sun_vector(az, el);
            }
            Self::color(ui, &mut self.params.sun_color, "Sun colour");
        });
    }

    /// The "Quality" group: pass scales, clipping, detail and the water's extent.
    pub(super) fn quality_section(&mut self, ui: &mut egui::Ui, status: &ViewStatus) {
        egui::CollapsingHeader::new("Quality")
            .default_open(true)
            .show(ui, |ui| {
                let p = &mut self.params;
                Self::slider(ui, &mut p.reflection_scale, "reflection_scale", "Reflection scale", "×");
                Self::slider(ui, &mut p.refraction_scale, "refraction_scale", "Refraction scale", "×");
                Self::slider(ui, &mut p.clip_offset, "clip_offset", "Clip offset", " m");
                let auto_pick = if status.hardware_clip_available {
                    "hardware"
                } else {
                    "discard"
                };
                egui::ComboBox::from_label("Clip mode")
                    .selected_text(match p.clip_mode {
                        ClipMode::Auto => format!("auto ({auto_pick})"),
                        m => m.name().to_string(),
                    })
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut p.clip_mode, ClipMode::Auto, format!("auto ({auto_pick})"));
                        ui.add_enabled_ui(status.hardware_clip_available, |ui| {
                            ui.selectable_value(&mut p.clip_mode, ClipMode::Hardware, "hardware");
                        });
                        ui.selectable_value(&mut p.clip_mode, ClipMode::Discard, "discard");
                        ui.selectable_value(&mut p.clip_mode, ClipMode::Oblique, "oblique");
                    });
                egui::ComboBox::from_label("Offscreen detail")
                    .selected_text(p.offscreen_detail.label())
                    .show_ui(ui, |ui| {
                        for (name, d) in OffscreenDetail::PRESETS {
                            ui.selectable_value(&mut p.offscreen_detail, d, name);
                        }
                    })
                    .response
                    .on_hover_text("Mesh detail of the reflection and refraction passes: the largest error their coarser mesh may make");
                Self::slider(
                    ui,
                    &mut p.offscreen_detail.error_texels,
                    "offscreen_detail",
                    "Offscreen LOD error",
                    " texels",
                );
                Self::slider(ui, &mut p.main_detail, "main_detail", "Main pass LOD error", " px");
                let extent_label = |e: WaterExtent| match e {
                    WaterExtent::Auto => "auto (the scene's choice)".to_string(),
                    WaterExtent::Scene => "the scene's bounds".to_string(),
                    WaterExtent::Horizon => "to the horizon".to_string(),
                    WaterExtent::Rect(r) => format!("rectangle {:.0},{:.0} .. {:.0},{:.0}", r[0], r[1], r[2], r[3]),
                };
                egui::ComboBox::from_label("Water extent")
                    .selected_text(extent_label(p.water_extent))
                    .show_ui(ui, |ui| {
                        for e in [WaterExtent::Auto, WaterExtent::Scene, WaterExtent::Horizon] {
                            ui.selectable_value(&mut p.water_extent, e, extent_label(e));
                        }
                        let b = self.bounds;
                        let rect = WaterExtent::Rect([b.min.x, b.min.z, b.max.x, b.max.z]);
                        if ui
                            .selectable_label(matches!(p.water_extent, WaterExtent::Rect(_)), "rectangle (edit below)")
                            .clicked()
                            && !matches!(p.water_extent, WaterExtent::Rect(_))
                        {
                            p.water_extent = rect;
                        }
                    });
                if let WaterExtent::Rect(r) = &mut p.water_extent {
                    for (i, name) in ["min x", "min z", "max x", "max z"].iter().enumerate() {
                        ui.add(egui::DragValue::new(&mut r[i]).prefix(format!("{name} ")).suffix(" m").speed(0.5));
                    }
                    // Keep the rectangle valid while it is dragged.
                    r[2] = r[2].max(r[0] + 0.01);
                    r[3] = r[3].max(r[1] + 0.01);
                }
            });
    }
}
