//! Things that float: rigid bodies that the water carries, moved in fixed
//! steps by buoyancy (the weight of the water their submerged volume
//! displaces, at its centre), gravity and drag against the water's motion
//! (a river's flow, the waves' rise and fall). Deterministic in time: the
//! same inputs give the same pose at time `t`, however many frames reached
//! it.
//!
//! The surface they float on is the level, the Gerstner waves and the flow
//! ([`FloatSurface`]); the simulation's ripples, which live on the GPU, do
//! not move them (they are read back a frame or two late, which would make
//! a pose depend on the frame rate), but floaters make ripples
//! ([`Floaters::wake_pushes`]).

use crate::bodies::shape::WaterBody;
use crate::error::FloaterError;
use crate::interact::surface::{SurfaceSample, wave_surface};
use crate::simulation::Disturbance;
use crate::technique::params::WaterParams;
use glam::{Mat3, Quat, Vec2, Vec3};

/// Density of water, kg/m³.
pub const WATER_DENSITY: f32 = 1000.0;
/// Gravity, m/s².
pub const GRAVITY: f32 = 9.81;
/// The floaters' fixed steps per second.
pub const FLOAT_STEPS_PER_SECOND: u32 = 120;
/// The floaters' fixed step, seconds.
pub const FLOAT_STEP: f32 = 1.0 / FLOAT_STEPS_PER_SECOND as f32;

/// The time of step `n` (s), from whole steps (no drift of summed f32s).
fn step_time(n: u64) -> f32 {
    (n as f64 / f64::from(FLOAT_STEPS_PER_SECOND)) as f32
}
/// Most floaters one [`Floaters`] moves.
pub const MAX_FLOATERS: usize = 256;
/// Most probe points of one hull.
pub const MAX_PROBES: usize = 256;

/// The shape whose submerged volume holds a floater up, in its own frame
/// (centred on its centre of mass).
#[derive(Clone, Debug, PartialEq)]
pub enum Hull {
    /// A box of these half extents (m).
    Box {
        /// Half its size along x, y, z.
        half_extents: Vec3,
    },
    /// A ball.
    Sphere {
        /// Metres.
        radius: f32,
    },
    /// Balls of one radius at points (a hull of any shape: a boat's keel
    /// line, a raft's corners), of equal mass: the floater's centre of mass
    /// (its pose's position) is their mean.
    Probes {
        /// Centres, in the floater's frame (taken about their mean).
        points: Vec<Vec3>,
        /// Radius of each (m).
        radius: f32,
    },
}

/// What a floater is.
#[derive(Clone, Debug, PartialEq)]
pub struct FloaterDesc {
    /// Its hull.
    pub hull: Hull,
    /// Its mean density over water's (0.5: half as dense; above 1 it sinks).
    pub density: f32,
    /// Drag against the water's motion, per second, where it is submerged
    /// (the velocity relative to the water falls by `exp(-drag t)` when
    /// fully under).
    pub linear_drag: f32,
    /// Drag against its spin, per second.
    pub angular_drag: f32,
    /// How much water it pushes aside as its volume under the surface
    /// changes (1: that volume, as physics has it; 0: no wake).
    pub wake: f32,
}

impl FloaterDesc {
    /// A box (despite the name, of any size: `size` is its full width,
    /// height and depth in metres, not one side) of `density` relative to
    /// water's 1000 kg/m³ (0.5 floats half under, above 1 sinks), with drags
    /// that settle it in a few seconds.
    pub fn cube(size: Vec3, density: f32) -> Self {
        Self {
            hull: Hull::Box {
                half_extents: size * 0.5,
            },
            density,
            linear_drag: 4.0,
            angular_drag: 4.0,
            wake: 1.0,
        }
    }

    /// Why it cannot float, if it cannot.
    pub fn validate(&self) -> Result<(), FloaterError> {
        let bad = |field: &'static str, problem: String| Err(FloaterError { field, problem });
        let positive = |v: f32| v.is_finite() && v > 0.0;
        match &self.hull {
            Hull::Box { half_extents } => {
                if !half_extents.to_array().into_iter().all(positive) {
                    return bad(
                        "hull.half_extents",
                        format!("{half_extents} must be finite and above 0"),
                    );
                }
            }
            Hull::Sphere { radius } => {
                if !positive(*radius) {
                    return bad("hull.radius", format!("{radius} must be finite and above 0"));
                }
            }
            Hull::Probes { points, radius } => {
                if points.is_empty() || points.len() > MAX_PROBES {
                    return bad(
                        "hull.points",
                        format!("{} points; 1 to {MAX_PROBES} float", points.len()),
                    );
                }
                if let Some(p) = points.iter().find(|p| !p.is_finite()) {
                    return bad("hull.points", format!("{p} is not finite"));
                }
                if !positive(*radius) {
                    return bad("hull.radius", format!("{radius} must be finite and above 0"));
                }
            }
        }
        if !(self.density.is_finite() && (0.01..=100.0).contains(&self.density)) {
            return bad("density", format!("{} is out of range 0.01..=100", self.density));
        }
        for (field, v) in [
            ("linear_drag", self.linear_drag),
            ("angular_drag", self.angular_drag),
            ("wake", self.wake),
        ] {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return bad(field, format!("{v} is out of range 0..=100"));
            }
        }
        Ok(())
    }
}

/// Where a floater is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Its centre of mass, world metres.
    pub position: Vec3,
    /// Its rotation from its own frame to the world's.
    pub orientation: Quat,
}

impl Pose {
    /// At `position`, unrotated.
    pub fn at(position: Vec3) -> Self {
        Self {
            position,
            orientation: Quat::IDENTITY,
        }
    }
}

/// The water a floater floats on at a point and time: its surface and the
/// horizontal velocity of its flow.
pub trait FloatSurface {
    /// The surface over `xz` at `t` (`None`: no water there) and the flow (m/s).
    fn surface(&self, xz: Vec2, t: f32) -> Option<(SurfaceSample, Vec2)>;
}

/// One plane of water of these parameters (its level and waves), still.
impl FloatSurface for WaterParams {
    fn surface(&self, xz: Vec2, t: f32) -> Option<(SurfaceSample, Vec2)> {
        Some((wave_surface(self, xz, t), Vec2::ZERO))
    }
}

/// Bodies of water in a frame of these parameters: at each point the highest
/// body over it, with its look's waves and its river's flow; no water
/// outside every outline.
pub struct BodiesSurface<'a> {
    /// The bodies.
    pub bodies: &'a [WaterBody],
    /// The frame's parameters (their looks are laid over these).
    pub frame: &'a WaterParams,
}

impl FloatSurface for BodiesSurface<'_> {
    fn surface(&self, xz: Vec2, t: f32) -> Option<(SurfaceSample, Vec2)> {
        if self.bodies.is_empty() {
            return self.frame.surface(xz, t);
        }
        let b = self
            .bodies
            .iter()
            .filter(|b| b.contains(xz.x, xz.y))
            .max_by(|a, b| a.level.total_cmp(&b.level))?;
        let p = crate::bodies::look::body_params(self.frame, b);
        Some((wave_surface(&p, xz, t), b.flow(xz)))
    }
}

/// A volume element of a hull: its centre in the floater's frame, its
/// volume, and its half size along each axis (for the part under water).
#[derive(Clone, Copy, Debug)]
struct Element {
    centre: Vec3,
    volume: f32,
    half: Vec3,
}

/// A path in time for an object the app moves ([`Floaters::add_moving`]).
#[derive(Clone)]
pub struct Path(pub std::sync::Arc<dyn Fn(f32) -> Pose + Send + Sync>);

impl std::fmt::Debug for Path {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Path(..)")
    }
}

/// A floater and its state.
#[derive(Clone, Debug)]
pub struct Floater {
    desc: FloaterDesc,
    /// Moved by the app along this, not by the water (its wake only).
    path: Option<Path>,
    /// Where its wake was pushed last: the centre (x, z) and the volume under water then.
    last_wake: Option<(Vec2, f32)>,
    /// The centre (x, z) its submerged volume was last measured at.
    pub(crate) wet_at: Vec2,
    /// Held where it starts until this time (s): dropped then.
    release: f32,
    /// Steps done since time 0.
    steps: u64,
    start: Pose,
    pose: Pose,
    velocity: Vec3,
    angular_velocity: Vec3,
    elements: Vec<Element>,
    volume: f32,
    mass: f32,
    /// Diagonal of the inertia tensor in its own frame.
    inertia: Vec3,
    submerged: f32,
}

/// Elements per side of a box, and across a ball.
const CELLS: usize = 6;

fn elements(hull: &Hull) -> (Vec<Element>, f32, Vec3) {
    match hull {
        Hull::Box { half_extents: h } => {
            let size = *h * 2.0;
            let cell = size / CELLS as f32;
            let mut out = Vec::with_capacity(CELLS * CELLS * CELLS);
            for i in 0..CELLS {
                for j in 0..CELLS {
                    for k in 0..CELLS {
                        let c = -*h + cell * (Vec3::new(i as f32, j as f32, k as f32) + 0.5);
                        out.push(Element {
                            centre: c,
                            volume: cell.x * cell.y * cell.z,
                            half: cell * 0.5,
                        });
                    }
                }
            }
            let volume = size.x * size.y * size.z;
            // m / 12 (b² + c²) per unit mass.
            let inertia = Vec3::new(
                size.y * size.y + size.z * size.z,
                size.x * size.x + size.z * size.z,
                size.x * size.x + size.y * size.y,
            ) / 12.0;
            (out, volume, inertia)
        }
        Hull::Sphere { radius } => ball(Vec3::ZERO, *radius),
        Hull::Probes { points, radius } => {
            let mut out = Vec::new();
            let mut inertia = Vec3::ZERO;
            let (ball_elements, ball_volume, ball_inertia) = ball(Vec3::ZERO, *radius);
            let centre = points.iter().copied().sum::<Vec3>() / points.len() as f32;
            for &p in points {
                let p = p - centre;
                out.extend(ball_elements.iter().map(|e| Element {
                    centre: e.centre + p,
                    ..*e
                }));
                inertia +=
                    ball_inertia + Vec3::new(p.y * p.y + p.z * p.z, p.x * p.x + p.z * p.z, p.x * p.x + p.y * p.y);
            }
            let n = points.len() as f32;
            (out, ball_volume * n, inertia / n)
        }
    }
}

/// A ball's elements (cells of a cube over it whose centres lie inside,
/// scaled to its exact volume), its volume and its inertia per unit mass.
fn ball(centre: Vec3, r: f32) -> (Vec<Element>, f32, Vec3) {
    let n = 8;
    let cell = 2.0 * r / n as f32;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let c = Vec3::splat(-r) + cell * (Vec3::new(i as f32, j as f32, k as f32) + 0.5);
                if c.length() <= r {
                    out.push(Element {
                        centre: centre + c,
                        volume: cell * cell * cell,
                        half: Vec3::splat(cell * 0.5),
                    });
                }
            }
        }
    }
    let volume = 4.0 / 3.0 * std::f32::consts::PI * r * r * r;
    let scale = volume / out.iter().map(|e| e.volume).sum::<f32>();
    for e in &mut out {
        e.volume *= scale;
    }
    (out, volume, Vec3::splat(0.4 * r * r))
}

impl Floater {
    fn new(desc: FloaterDesc, pose: Pose) -> Self {
        let (elements, volume, inertia) = elements(&desc.hull);
        let mass = desc.density * WATER_DENSITY * volume;
        Self {
            desc,
            path: None,
            last_wake: None,
            wet_at: Vec2::new(pose.position.x, pose.position.z),
            release: 0.0,
            steps: 0,
            start: pose,
            pose,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            elements,
            volume,
            mass,
            inertia: inertia * mass,
            submerged: 0.0,
        }
    }

    /// Where it is now.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Its velocity (m/s) and angular velocity (rad/s, world axes).
    pub fn velocity(&self) -> (Vec3, Vec3) {
        (self.velocity, self.angular_velocity)
    }

    /// Its hull's volume (m³) and mass (kg).
    pub fn volume_and_mass(&self) -> (f32, f32) {
        (self.volume, self.mass)
    }

    /// The volume under water at the last step (m³).
    pub fn submerged_volume(&self) -> f32 {
        self.submerged
    }

    /// What it is.
    pub fn desc(&self) -> &FloaterDesc {
        &self.desc
    }

    /// Its volume under the surface over each element's point at `t`, and
    /// the forces on it; the submerged volume's centre.
    fn step(&mut self, water: &dyn FloatSurface, t: f32, dt: f32) {
        if t + dt <= self.release {
            // Held, as it was placed.
            self.submerged = self.volume_under(water, t + dt);
            return;
        }
        if let Some(path) = &self.path {
            // Moved by the app: its pose at the step's end, and what lies under water.
            let before = self.pose.position;
            self.pose = path.0(t + dt);
            self.velocity = (self.pose.position - before) / dt;
            self.submerged = self.volume_under(water, t + dt);
            self.wet_at = Vec2::new(self.pose.position.x, self.pose.position.z);
            return;
        }
        let rot = Mat3::from_quat(self.pose.orientation);
        let abs = Mat3::from_cols(rot.x_axis.abs(), rot.y_axis.abs(), rot.z_axis.abs());
        let mut force = Vec3::new(0.0, -GRAVITY * self.mass, 0.0);
        let mut torque = Vec3::ZERO;
        let mut submerged = 0.0;
        let density = self.mass / self.volume;
        for e in &self.elements {
            let r = rot * e.centre;
            let p = self.pose.position + r;
            let Some((s, flow)) = water.surface(Vec2::new(p.x, p.z), t) else {
                continue;
            };
            // The element's vertical half size in the world.
            let half_y = (abs * e.half).y.max(1e-6);
            let under = ((s.height - (p.y - half_y)) / (2.0 * half_y)).clamp(0.0, 1.0);
            if under <= 0.0 {
                continue;
            }
            let v = under * e.volume;
            submerged += v;
            let point_velocity = self.velocity + self.angular_velocity.cross(r);
            let water_velocity = Vec3::new(flow.x, s.vertical_velocity, flow.y);
            // Buoyancy, and drag on the displaced water's share of the mass.
            let f = Vec3::new(0.0, WATER_DENSITY * GRAVITY * v, 0.0)
                - (point_velocity - water_velocity) * (self.desc.linear_drag * density * v);
            force += f;
            torque += r.cross(f);
        }
        self.submerged = submerged;
        self.wet_at = Vec2::new(self.pose.position.x, self.pose.position.z);
        let wet = (submerged / self.volume).min(1.0);
        // Semi-implicit Euler: velocities first, then the pose.
        self.velocity += force / self.mass * dt;
        let inertia_world = rot * Mat3::from_diagonal(self.inertia) * rot.transpose();
        let inverse = rot * Mat3::from_diagonal(self.inertia.recip()) * rot.transpose();
        let momentum = inertia_world * self.angular_velocity + torque * dt;
        self.angular_velocity = inverse * momentum;
        self.angular_velocity *= (-self.desc.angular_drag * wet * dt).exp();
        self.pose.position += self.velocity * dt;
        let w = self.angular_velocity * dt;
        let spin = if w.length_squared() > 0.0 {
            Quat::from_scaled_axis(w)
        } else {
            Quat::IDENTITY
        };
        self.pose.orientation = (spin * self.pose.orientation).normalize();
    }

    /// Its volume under the surface at `t` where it is now.
    fn volume_under(&self, water: &dyn FloatSurface, t: f32) -> f32 {
        let rot = Mat3::from_quat(self.pose.orientation);
        let abs = Mat3::from_cols(rot.x_axis.abs(), rot.y_axis.abs(), rot.z_axis.abs());
        self.elements
            .iter()
            .filter_map(|e| {
                let p = self.pose.position + rot * e.centre;
                let (s, _) = water.surface(Vec2::new(p.x, p.z), t)?;
                let half_y = (abs * e.half).y.max(1e-6);
                Some(((s.height - (p.y - half_y)) / (2.0 * half_y)).clamp(0.0, 1.0) * e.volume)
            })
            .sum()
    }

    pub(crate) fn last_wake_state(&self) -> Option<(Vec2, f32)> {
        self.last_wake
    }

    pub(crate) fn set_last_wake(&mut self, at: Vec2, volume: f32) {
        self.last_wake = Some((at, volume));
    }

    /// Its horizontal reach from its centre: the radius its wake is pushed over.
    pub fn reach(&self) -> f32 {
        self.elements
            .iter()
            .map(|e| Vec2::new(e.centre.x, e.centre.z).length() + Vec2::new(e.half.x, e.half.z).length())
            .fold(0.0, f32::max)
    }

    fn reset(&mut self) {
        self.last_wake = None;
        self.steps = 0;
        if let Some(path) = &self.path {
            self.start = path.0(0.0);
        }
        self.pose = self.start;
        self.velocity = Vec3::ZERO;
        self.angular_velocity = Vec3::ZERO;
        self.submerged = 0.0;
    }
}

/// The floaters of a scene, stepped together in [`FLOAT_STEP`]s.
#[derive(Clone, Debug, Default)]
pub struct Floaters {
    floaters: Vec<Floater>,
    /// Steps done since time 0.
    steps: u64,
    /// Wake pushes made since [`Floaters::push_wakes`] last ran.
    pub(crate) wakes_new: Vec<Disturbance>,
    /// Wake pushes handed over, for time going back to take away.
    pub(crate) wakes_sent: Vec<Disturbance>,
    /// Wake pushes to take away at the next [`Floaters::push_wakes`].
    pub(crate) wakes_undone: Vec<Disturbance>,
    /// `wakes_sent` holds none from before this time (the target forgot them).
    pub(crate) wakes_forgotten_before: f32,
}

impl Floaters {
    /// None yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a floater released at `pose` at time 0; its index. Refused by
    /// field when it cannot float, or when there are [`MAX_FLOATERS`].
    /// It is stepped from time 0 up to the others at the next
    /// [`Floaters::advance_to`]; they keep their poses.
    pub fn add(&mut self, desc: FloaterDesc, pose: Pose) -> Result<usize, FloaterError> {
        desc.validate()?;
        if !pose.position.is_finite() || !pose.orientation.is_finite() || pose.orientation.length() < 1e-6 {
            return Err(FloaterError {
                field: "pose",
                problem: format!("{pose:?} is not finite"),
            });
        }
        if self.floaters.len() >= MAX_FLOATERS {
            return Err(FloaterError {
                field: "(list)",
                problem: format!("would be floater {}; at most {MAX_FLOATERS} float", MAX_FLOATERS + 1),
            });
        }
        let pose = Pose {
            orientation: pose.orientation.normalize(),
            ..pose
        };
        // It starts at time 0 too, and catches up with the others at the
        // next `advance_to` (the others keep their poses).
        self.floaters.push(Floater::new(desc, pose));
        Ok(self.floaters.len() - 1)
    }

    /// Adds a floater held at `pose` until `release_seconds`, then let go (a
    /// crate dropped at that time).
    pub fn add_released(&mut self, desc: FloaterDesc, pose: Pose, release_seconds: f32) -> Result<usize, FloaterError> {
        if !(release_seconds.is_finite() && release_seconds >= 0.0) {
            return Err(FloaterError {
                field: "release",
                problem: format!("{release_seconds} s must be finite and not negative"),
            });
        }
        let i = self.add(desc, pose)?;
        self.floaters[i].release = release_seconds;
        Ok(i)
    }

    /// Adds an object the app moves along `path` (its pose at each time):
    /// the water does not move it, but it pushes the water as a floater
    /// does (a hull along a course, a paddle, a swimmer). Its density is
    /// not used.
    pub fn add_moving(
        &mut self,
        desc: FloaterDesc,
        path: impl Fn(f32) -> Pose + Send + Sync + 'static,
    ) -> Result<usize, FloaterError> {
        let path = Path(std::sync::Arc::new(path));
        let start = path.0(0.0);
        let i = self.add(desc, start)?;
        self.floaters[i].path = Some(path);
        Ok(i)
    }

    /// Removes every floater.
    pub fn clear(&mut self) {
        self.floaters.clear();
        self.restart();
    }

    /// The floaters, in the order added.
    pub fn list(&self) -> &[Floater] {
        &self.floaters
    }

    /// The time the poses are at (a whole number of steps).
    pub fn time_seconds(&self) -> f64 {
        self.steps as f64 / f64::from(FLOAT_STEPS_PER_SECOND)
    }

    /// Every floater back at its start, at time 0.
    pub fn restart(&mut self) {
        for f in &mut self.floaters {
            f.reset();
        }
        self.steps = 0;
        // Their wakes are made again as they step again.
        self.wakes_undone.append(&mut self.wakes_sent);
        self.wakes_new.clear();
    }

    /// Steps every floater on `water` to `time_seconds` (the last whole
    /// step at or before it). Time going back starts over from 0 (the
    /// poses are then those of every step from 0 again). Calls
    /// `on_step(step time, floaters)` after each step.
    pub fn advance_to(
        &mut self,
        water: &dyn FloatSurface,
        time_seconds: f32,
        mut on_step: impl FnMut(f32, &[Floater]),
    ) {
        // Whole steps, from the time in f64 (1.0 s is 120 steps, not 119).
        let target = (f64::from(time_seconds.max(0.0)) * f64::from(FLOAT_STEPS_PER_SECOND) + 1e-6).floor() as u64;
        if target < self.steps {
            self.restart();
        }
        // Floaters added since: stepped from 0 up to the others first.
        let now = self.steps.min(target);
        for f in &mut self.floaters {
            while f.steps < now {
                f.step(water, step_time(f.steps), FLOAT_STEP);
                f.steps += 1;
                wake_of_step(f, step_time(f.steps), &mut self.wakes_new);
            }
        }
        while self.steps < target {
            let (t, end) = (step_time(self.steps), step_time(self.steps + 1));
            for f in &mut self.floaters {
                f.step(water, t, FLOAT_STEP);
                f.steps += 1;
                wake_of_step(f, end, &mut self.wakes_new);
            }
            self.steps += 1;
            on_step(end, &self.floaters);
        }
    }
}
// ---- A floater's wake: the pushes of its steps (`interact::wake` sends them).

/// The volume of a push of 1 m strength and 1 m radius (m³): the integral
/// of `(1 + cos(pi r)) / 2` over the unit disc, `pi (1/2 - 2/pi^2)`.
pub const BUMP_VOLUME: f32 = std::f32::consts::PI * (0.5 - 2.0 / (std::f32::consts::PI * std::f32::consts::PI));

/// A change of volume whose push would be shallower than this (m) waits
/// for more: the simulation sums pushes per cell in whole micrometres.
const SHALLOWEST_PUSH: f32 = 1e-5;

/// The pushes of one floater's step, ending at `t`, into `out`.
pub(crate) fn wake_of_step(f: &mut Floater, t: f32, out: &mut Vec<Disturbance>) {
    let wake = f.desc().wake;
    if wake <= 0.0 {
        return;
    }
    let (here, volume) = (f.wet_at, f.submerged_volume());
    let r = f.reach().max(0.05);
    let push = |xz: Vec2, v: f32| Disturbance {
        x: xz.x,
        z: xz.y,
        radius: r,
        strength: (wake * v / (BUMP_VOLUME * r * r)).clamp(-100.0, 100.0),
        time_seconds: t,
    };
    let Some((was_at, was)) = f.last_wake_state() else {
        // Its first step: what it holds under water then was displaced
        // already (placed in the water, as a scene has it); only changes
        // make waves from here on (a crate dropped from above holds none).
        f.set_last_wake(here, volume);
        return;
    };
    if (here - was_at).length() < 0.05 * r {
        // In place (within a twentieth of its reach of where its volume was
        // pushed): the change alone (a bob), kept until it is worth a push.
        let change = volume - was;
        if (change / (BUMP_VOLUME * r * r)).abs() < SHALLOWEST_PUSH {
            return;
        }
        out.push(push(was_at, change));
        // Where the volume under water was pushed stays its place.
        f.set_last_wake(was_at, volume);
        return;
    } else {
        // Moved: the water comes back where it was, and goes where it is.
        if was > 0.0 {
            out.push(push(was_at, -was));
        }
        if volume > 0.0 {
            out.push(push(here, volume));
        }
    }
    f.set_last_wake(here, volume);
}
