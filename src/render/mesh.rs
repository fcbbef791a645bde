//! Low-poly meshes generated in code: the multirotor UAV, the target marker and the base station.
//! Unit-sized (about 1 across), centred on the origin, z up; instances scale and place them.

use bytemuck::{Pod, Zeroable};

/// A mesh vertex: position and normal.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct MeshVertex {
    /// Position in mesh units.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
}

/// An indexed triangle mesh with flat normals.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertices (each face has its own, for flat shading).
    pub vertices: Vec<MeshVertex>,
    /// Triangle indices, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Adds a flat quad `a b c d` (counter-clockwise seen from outside).
    fn quad(&mut self, a: [f32; 3], b: [f32; 3], c: [f32; 3], d: [f32; 3]) {
        let n = normal(a, b, c);
        let i = self.vertices.len() as u32;
        for p in [a, b, c, d] {
            self.vertices.push(MeshVertex {
                position: p,
                normal: n,
            });
        }
        self.indices
            .extend_from_slice(&[i, i + 1, i + 2, i, i + 2, i + 3]);
    }

    /// Adds a flat triangle.
    fn tri(&mut self, a: [f32; 3], b: [f32; 3], c: [f32; 3]) {
        let n = normal(a, b, c);
        let i = self.vertices.len() as u32;
        for p in [a, b, c] {
            self.vertices.push(MeshVertex {
                position: p,
                normal: n,
            });
        }
        self.indices.extend_from_slice(&[i, i + 1, i + 2]);
    }

    /// Adds an axis-aligned box from `lo` to `hi`.
    fn cuboid(&mut self, lo: [f32; 3], hi: [f32; 3]) {
        let [x0, y0, z0] = lo;
        let [x1, y1, z1] = hi;
        self.quad([x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]); // top
        self.quad([x0, y1, z0], [x1, y1, z0], [x1, y0, z0], [x0, y0, z0]); // bottom
        self.quad([x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]); // -y
        self.quad([x1, y1, z0], [x0, y1, z0], [x0, y1, z1], [x1, y1, z1]); // +y
        self.quad([x0, y1, z0], [x0, y0, z0], [x0, y0, z1], [x0, y1, z1]); // -x
        self.quad([x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]); // +x
    }

    /// Adds a vertical `sides`-gon prism of radius `r` centred at `(cx, cy)` from `z0` to `z1`.
    fn prism(&mut self, c: [f32; 2], r: f32, z0: f32, z1: f32, sides: usize) {
        let p = |k: usize| {
            let a = k as f32 / sides as f32 * std::f32::consts::TAU;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        };
        for k in 0..sides {
            let (a, b) = (p(k), p(k + 1));
            self.tri([c[0], c[1], z1], [a[0], a[1], z1], [b[0], b[1], z1]);
            self.tri([c[0], c[1], z0], [b[0], b[1], z0], [a[0], a[1], z0]);
            self.quad(
                [a[0], a[1], z0],
                [b[0], b[1], z0],
                [b[0], b[1], z1],
                [a[0], a[1], z1],
            );
        }
    }

    /// Adds a cone of radius `r` from `z0` with its apex at `z1`.
    fn cone(&mut self, r: f32, z0: f32, z1: f32, sides: usize) {
        let p = |k: usize| {
            let a = k as f32 / sides as f32 * std::f32::consts::TAU;
            [r * a.cos(), r * a.sin(), z0]
        };
        for k in 0..sides {
            self.tri(p(k), p(k + 1), [0.0, 0.0, z1]);
            self.tri(p(k + 1), p(k), [0.0, 0.0, z0]);
        }
    }

    /// Number of triangles.
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }
}

fn normal(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [f32; 3] {
    let a = glam::Vec3::from(a);
    let n = (glam::Vec3::from(b) - a)
        .cross(glam::Vec3::from(c) - a)
        .normalize_or_zero();
    n.into()
}

/// A quadcopter: a body, two crossed arms and four hexagonal rotor discs; 1 across rotor tips.
pub fn multirotor() -> Mesh {
    let mut m = Mesh::default();
    m.cuboid([-0.12, -0.12, -0.06], [0.12, 0.12, 0.08]);
    // Arms along the diagonals, approximated by two thin boxes rotated 45° (built as quads).
    let arm = |m: &mut Mesh, dir: [f32; 2]| {
        let (dx, dy) = (dir[0], dir[1]);
        let (px, py) = (-dy * 0.03, dx * 0.03);
        let l = 0.36;
        let (z0, z1) = (0.0, 0.04);
        let a = [-dx * l - px, -dy * l - py];
        let b = [dx * l - px, dy * l - py];
        let c = [dx * l + px, dy * l + py];
        let d = [-dx * l + px, -dy * l + py];
        m.quad(
            [a[0], a[1], z1],
            [b[0], b[1], z1],
            [c[0], c[1], z1],
            [d[0], d[1], z1],
        );
        m.quad(
            [d[0], d[1], z0],
            [c[0], c[1], z0],
            [b[0], b[1], z0],
            [a[0], a[1], z0],
        );
        m.quad(
            [a[0], a[1], z0],
            [b[0], b[1], z0],
            [b[0], b[1], z1],
            [a[0], a[1], z1],
        );
        m.quad(
            [c[0], c[1], z0],
            [d[0], d[1], z0],
            [d[0], d[1], z1],
            [c[0], c[1], z1],
        );
    };
    let s = std::f32::consts::FRAC_1_SQRT_2;
    arm(&mut m, [s, s]);
    arm(&mut m, [s, -s]);
    for (x, y) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        let c = [x * 0.36 * s, y * 0.36 * s];
        m.prism(c, 0.14, 0.05, 0.08, 6);
    }
    m
}

/// A target marker: a cone standing on the ground, 1 across and 1 tall.
pub fn target() -> Mesh {
    let mut m = Mesh::default();
    m.cone(0.5, 0.0, 1.0, 8);
    m
}

/// The base station: a square mast with a dish-like cap, 1 across at the foot, 2 tall.
pub fn base_station() -> Mesh {
    let mut m = Mesh::default();
    m.cuboid([-0.5, -0.5, 0.0], [0.5, 0.5, 0.3]);
    m.cuboid([-0.12, -0.12, 0.3], [0.12, 0.12, 1.7]);
    m.prism([0.0, 0.0], 0.45, 1.7, 1.85, 8);
    m.cone(0.1, 1.85, 2.2, 4);
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meshes_are_low_poly_and_well_formed() {
        for (name, m, max) in [
            ("multirotor", multirotor(), 200),
            ("target", target(), 40),
            ("base", base_station(), 120),
        ] {
            assert!(
                m.triangles() > 0 && m.triangles() <= max,
                "{name}: {}",
                m.triangles()
            );
            assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
            for v in &m.vertices {
                let n = glam::Vec3::from(v.normal);
                assert!((n.length() - 1.0).abs() < 1e-4, "{name}: normal {n}");
            }
        }
    }
}
