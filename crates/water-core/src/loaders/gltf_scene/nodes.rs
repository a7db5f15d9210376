//! The node hierarchy: scene roots, node transforms and the meshes they place.

use super::{LISTED, Loader};
use crate::error::SceneError;
use glam::{Mat3, Mat4, Quat, Vec3};
use gltf::json;

/// `det(m) * inverse(m)^T` scaled to the sign of the determinant: the
/// inverse transpose up to a positive factor, finite even where `m` is
/// singular (normals are renormalised afterwards).
pub(super) fn normal_matrix(m: &Mat4) -> Mat3 {
    let a = Mat3::from_mat4(*m);
    let (x, y, z) = (a.x_axis, a.y_axis, a.z_axis);
    Mat3::from_cols(y.cross(z), z.cross(x), x.cross(y)) * a.determinant().signum()
}

/// A node's own transform, `None` where it is not finite.
fn local_matrix(node: &json::Node) -> Option<Mat4> {
    let m = match node.matrix {
        Some(m) => Mat4::from_cols_array(&m),
        None => {
            let t = Vec3::from(node.translation.unwrap_or([0.0; 3]));
            let s = Vec3::from(node.scale.unwrap_or([1.0; 3]));
            let r = node.rotation.map_or(Quat::IDENTITY, |q| Quat::from_array(q.0));
            if !r.is_finite() {
                return None;
            }
            let r = if r.length_squared() > 1e-12 {
                r.normalize()
            } else {
                Quat::IDENTITY
            };
            Mat4::from_scale_rotation_translation(s, r, t)
        }
    };
    m.is_finite().then_some(m)
}

impl Loader<'_> {
    /// The nodes to draw from and whether the file named them as a scene.
    fn scene_roots(&mut self) -> Result<Vec<usize>, SceneError> {
        let root = self.root;
        let scene = match root.scene {
            Some(i) => match root.scenes.get(i.value()) {
                Some(s) => Some(s),
                None => return Err(self.err(format!("the default scene {} does not exist", i.value()))),
            },
            None => root.scenes.first(),
        };
        if let Some(scene) = scene {
            return Ok(scene.nodes.iter().map(|n| n.value()).collect());
        }
        if root.nodes.is_empty() {
            return Err(SceneError::NoScene {
                path: self.shown.to_string(),
                message: "the file has no scenes and no nodes, so nothing is placed to be drawn".into(),
            });
        }
        // No scene: draw the nodes that are no node's child.
        let mut is_child = vec![false; root.nodes.len()];
        for node in &root.nodes {
            for c in node.children.iter().flatten() {
                if let Some(slot) = is_child.get_mut(c.value()) {
                    *slot = true;
                }
            }
        }
        let roots: Vec<usize> = (0..root.nodes.len()).filter(|&i| !is_child[i]).collect();
        self.warn(format!(
            "the file has no scenes; drawing its {} root nodes",
            roots.len()
        ));
        Ok(roots)
    }

    /// Every mesh placed by the scene's hierarchy: `(mesh, world matrix)`.
    /// Each node is visited once; a node that is its own ancestor is an
    /// error, one reached through a second parent is drawn once.
    /// Every mesh placed by the scene's nodes: (mesh, world transform, node).
    pub(super) fn instances(&mut self) -> Result<Vec<(usize, Mat4, usize)>, SceneError> {
        enum Step {
            Enter(usize, Mat4, Option<usize>),
            Exit(usize),
        }
        let root = self.root;
        let roots = self.scene_roots()?;
        let mut state = vec![0u8; root.nodes.len()];
        let mut stack: Vec<Step> = roots
            .iter()
            .rev()
            .map(|&n| Step::Enter(n, Mat4::IDENTITY, None))
            .collect();
        let mut instances = Vec::new();
        let (mut shared, mut bad_transforms) = (Vec::new(), Vec::new());
        while let Some(step) = stack.pop() {
            let (n, parent_world, parent) = match step {
                Step::Exit(n) => {
                    state[n] = 2;
                    continue;
                }
                Step::Enter(n, m, p) => (n, m, p),
            };
            let Some(node) = root.nodes.get(n) else {
                return Err(self.err(match parent {
                    Some(p) => format!("node {p} lists child {n}, which does not exist"),
                    None => format!("the scene lists node {n}, which does not exist"),
                }));
            };
            match state[n] {
                1 => {
                    return Err(self.err(format!("the node hierarchy loops: node {n} is its own ancestor")));
                }
                2 => {
                    shared.push(n);
                    continue;
                }
                _ => {}
            }
            state[n] = 1;
            stack.push(Step::Exit(n));
            let Some(local) = local_matrix(node) else {
                bad_transforms.push(n);
                continue;
            };
            let world = parent_world * local;
            if let Some(mesh) = node.mesh {
                if mesh.value() >= root.meshes.len() {
                    return Err(self.err(format!(
                        "node {n} refers to mesh {}, which does not exist",
                        mesh.value()
                    )));
                }
                instances.push((mesh.value(), world, n));
            }
            for c in node.children.iter().flatten().rev() {
                stack.push(Step::Enter(c.value(), world, Some(n)));
            }
        }
        let list = |v: &[usize]| {
            let named: Vec<String> = v.iter().take(LISTED).map(|n| n.to_string()).collect();
            let more = v.len().saturating_sub(LISTED);
            if more > 0 {
                format!("{} and {more} more", named.join(", "))
            } else {
                named.join(", ")
            }
        };
        if !shared.is_empty() {
            let l = list(&shared);
            self.warn(format!(
                "{} nodes reached a second time (a node has one parent) drawn once: {l}",
                shared.len()
            ));
        }
        if !bad_transforms.is_empty() {
            let l = list(&bad_transforms);
            self.warn(format!(
                "{} nodes with a non-finite transform skipped with their children: {l}",
                bad_transforms.len()
            ));
        }
        Ok(instances)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_normal_matrix_is_the_inverse_transpose_up_to_scale() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, -0.5, 3.0),
            Quat::from_rotation_y(0.7) * Quat::from_rotation_x(-0.3),
            Vec3::new(1.0, 2.0, 3.0),
        );
        let expected = Mat3::from_mat4(m).inverse().transpose();
        let got = normal_matrix(&m);
        for n in [Vec3::X, Vec3::Y, Vec3::Z, Vec3::new(1.0, 2.0, -3.0)] {
            let (a, b) = ((expected * n).normalize(), (got * n).normalize());
            assert!(a.distance(b) < 1e-5, "{a} {b}");
        }
    }
}
