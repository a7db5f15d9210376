//! Which bodies a frame sees and how it draws them: each body's box against
//! the frustum and the occlusion answers, the levels nearest first within
//! the budget, what each body draws from, and the order the renderers are
//! prepared in.

use super::{SAME_LEVEL, WaterBodies};
use crate::bodies::body_map::BodyMap;
use crate::bodies::shape::WaterBody;
use crate::bodies::stats::{BodiesStats, BodyDraw, LevelStats};
use crate::technique::bounds::Aabb;
use crate::technique::culling::Frustum;
use crate::technique::frame::Frame;
use glam::{Vec2, Vec3};

impl WaterBodies {
    /// Which bodies the frame sees: each bounded body's box (its waves and
    /// crests included), in the frustum or not, hidden in the latest
    /// occlusion answer or not, and the boxes asked about again.
    pub(super) fn sight(&mut self, device: &wgpu::Device, frame: &Frame, crests: &[f32]) -> Sight {
        // Which bodies are in view (their box, waves and crests included).
        let (w, h) = self.renderers[0].size();
        let frustum = Frustum::from_clip_from_world(&frame.camera.clip_from_world(w as f32 / h.max(1) as f32));
        let eye = frame.camera.eye;
        let boxes: Vec<Option<(Vec3, Vec3)>> = self
            .bodies
            .iter()
            .zip(crests)
            .map(|(b, &crest)| {
                BodyMap::extent_of(b).map(|e| {
                    (
                        Vec3::new(e[0], b.level - crest - 0.01, e[1]),
                        Vec3::new(e[2], b.level + crest + 0.01, e[3]),
                    )
                })
            })
            .collect();
        let visible: Vec<bool> = boxes
            .iter()
            .map(|b| b.is_none_or(|(lo, hi)| frustum.intersects(&Aabb::new(lo, hi))))
            .collect();
        // Hidden behind the scene in the latest occlusion answer; this
        // frame's boxes are queried again (all bounded bodies in view but a
        // box the near plane may cut: the eye within reach of it).
        let mut hidden = vec![false; self.bodies.len()];
        let mut queried = Vec::new();
        if let Some(o) = &mut self.occlusion {
            o.begin_frame(device);
            let c = &frame.camera;
            let t = (c.fov_y_degrees.to_radians() * 0.5).tan();
            let aspect = w as f32 / h.max(1) as f32;
            let reach = c.near * (1.0 + t * t * (1.0 + aspect * aspect)).sqrt() + 0.01;
            for (i, b) in boxes.iter().enumerate() {
                let far = b.is_some_and(|(lo, hi)| (lo - eye).max(eye - hi).max(Vec3::ZERO).length() > reach);
                if visible[i] && far {
                    queried.push(i);
                    hidden[i] = o.hidden(i);
                }
            }
            o.forget_all_but(&queried);
        }
        Sight {
            boxes,
            visible,
            hidden,
            queried,
        }
    }

    /// The bodies' levels nearest first within the level budget, what each
    /// body draws from, and the order their renderers are prepared in (the
    /// main view's body last).
    pub(super) fn plan(&self, frame: &Frame, sight: &Sight) -> Plan {
        let Sight { visible, hidden, .. } = sight;
        let eye = frame.camera.eye;
        // Distinct visible levels, nearest to the eye first.
        let distance = |b: &WaterBody| match b.bounds() {
            None => (eye.y - b.level).abs(),
            Some(e) => {
                let p = Vec2::new(eye.x, eye.z).clamp(Vec2::new(e[0], e[1]), Vec2::new(e[2], e[3]));
                Vec3::new(p.x - eye.x, b.level - eye.y, p.y - eye.z).length()
            }
        };
        let mut levels: Vec<(f32, f32, Vec<usize>)> = Vec::new();
        for (i, b) in self
            .bodies
            .iter()
            .enumerate()
            .filter(|&(i, _)| visible[i] && !hidden[i])
        {
            let d = distance(b);
            match levels.iter_mut().find(|l| (l.0 - b.level).abs() < SAME_LEVEL) {
                Some(l) => {
                    l.1 = l.1.min(d);
                    l.2.push(i);
                }
                None => levels.push((b.level, d, vec![i])),
            }
        }
        levels.sort_by(|a, b| a.1.total_cmp(&b.1));
        // The body the eye is in (under its surface, over its outline): its
        // renderer draws the scene (its underwater look), so it is prepared
        // last (the scene keeps the last views it prepared for).
        // (Visible or not: looking down from under a pond sees no surface.)
        let inside = (0..self.bodies.len())
            .filter(|&i| eye.y < self.bodies[i].level && self.bodies[i].contains(eye.x, eye.z))
            .min_by(|&a, &b| self.bodies[a].level.total_cmp(&self.bodies[b].level));
        let mut stats = BodiesStats {
            bodies: vec![BodyDraw::Culled; self.bodies.len()],
            levels: Vec::new(),
            offscreen_pairs: 0,
        };
        // (renderer, what it draws from)
        let mut plan: Vec<(usize, Source)> = Vec::new();
        for (rank, (level, _, members)) in levels.iter().enumerate() {
            let own = rank < self.level_budget;
            for (k, &i) in members.iter().enumerate() {
                let from = match (own, k) {
                    (true, 0) => Source::Own,
                    (true, _) => Source::Level(members[0]),
                    (false, _) => Source::Fallback,
                };
                plan.push((i, from));
                stats.bodies[i] = if own { BodyDraw::Passes } else { BodyDraw::Fallback };
            }
            stats.offscreen_pairs += usize::from(own);
            stats.levels.push(LevelStats {
                level: *level,
                bodies: members.clone(),
                passes: own,
            });
        }
        // Hidden bodies: drawn as the fallback, no pass.
        for i in (0..self.bodies.len()).filter(|&i| hidden[i]) {
            plan.push((i, Source::Fallback));
            stats.bodies[i] = BodyDraw::Occluded;
        }
        let main = inside.or_else(|| plan.first().map(|p| p.0)).unwrap_or(0);
        // Culled bodies are prepared too (their simulation keeps time; they
        // record nothing, and keep the targets they have), before the rest;
        // the main view's body last.
        let mut order: Vec<(usize, Source)> = (0..self.bodies.len())
            .filter(|&i| !visible[i] && i != main)
            .map(|i| (i, Source::Keep))
            .collect();
        order.extend(plan.iter().copied().filter(|p| p.0 != main));
        order.push(
            plan.iter()
                .copied()
                .find(|p| p.0 == main)
                .unwrap_or((main, Source::Keep)),
        );
        Plan {
            plan,
            order,
            main,
            stats,
        }
    }
}

/// Which bodies a frame sees (`WaterBodies::sight`).
pub(super) struct Sight {
    /// Each body's box, `None` for open water.
    pub(super) boxes: Vec<Option<(Vec3, Vec3)>>,
    /// In the frustum.
    pub(super) visible: Vec<bool>,
    /// Hidden behind the scene in the latest occlusion answer.
    pub(super) hidden: Vec<bool>,
    /// The bodies whose boxes are asked about this frame.
    pub(super) queried: Vec<usize>,
}

/// How a frame's bodies are drawn (`WaterBodies::plan`).
pub(super) struct Plan {
    /// Each visible body and what it draws from.
    pub(super) plan: Vec<(usize, Source)>,
    /// Every body in the order its renderer is prepared.
    pub(super) order: Vec<(usize, Source)>,
    /// The body whose renderer records the main pass.
    pub(super) main: usize,
    pub(super) stats: BodiesStats,
}

/// What a body's renderer draws its water from this frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Source {
    /// Its own offscreen passes (the first body of its level).
    Own,
    /// Those of the first body at its level.
    Level(usize),
    /// The sky and deep colour's 1x1 targets (beyond the level budget).
    Fallback,
    /// Whatever it had (out of view: nothing is drawn).
    Keep,
}
