//! The static obstacles as drawn (MODEL.md §8b): each box and cylinder as flat-shaded faces lit
//! on the CPU (one light from above and to the side), opaque, except those of an obstacle that
//! stands between the eye and a coalition, semi-transparent so it shows through; and the dashes
//! of a link an obstacle blocks. Plain data for `geometry` to put in its lists.

use crate::physics::{Obstacle, Obstacles};
use glam::{DVec3, Vec3};

/// The light's direction (towards it), world frame.
const LIGHT: Vec3 = Vec3::new(0.45, 0.3, 0.84);

/// Alpha of a building that hides a coalition.
const SEE_THROUGH: f32 = 0.28;

/// Sides of a drawn cylinder.
const CYLINDER_SIDES: usize = 20;

/// One lit face of an obstacle, counter-clockwise seen from outside.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Face {
    /// Its corners, world frame.
    pub corners: [Vec3; 4],
    /// Its colour, shaded by the light, with the obstacle's alpha.
    pub color: [f32; 4],
    /// Whether its obstacle stands between the eye and a coalition (drawn blended, after the
    /// opaque scene).
    pub see_through: bool,
}

/// The faces of every obstacle in `colour` (the theme's building colour), lit; those of an
/// obstacle that stands between `eye` and any of `watched` (coalition members and their
/// targets) see-through.
pub(super) fn faces_of(
    obstacles: &Obstacles,
    eye: DVec3,
    watched: &[DVec3],
    colour: [f32; 3],
) -> Vec<Face> {
    let mut hides = vec![false; obstacles.len()];
    for &p in watched {
        for k in obstacles.all_blocking(eye, p) {
            hides[k] = true;
        }
    }
    let mut out = Vec::new();
    for (k, o) in obstacles.list().iter().enumerate() {
        let alpha = if hides[k] { SEE_THROUGH } else { 1.0 };
        for corners in faces(o) {
            let [a, b, c, _] = corners;
            let n = (b - a).cross(c - a).normalize_or_zero();
            let shade = 0.55 + 0.45 * n.dot(LIGHT.normalize()).max(0.0);
            out.push(Face {
                corners,
                color: [
                    colour[0] * shade,
                    colour[1] * shade,
                    colour[2] * shade,
                    alpha,
                ],
                see_through: hides[k],
            });
        }
    }
    out
}

/// The quads of an obstacle's surface (roof and walls; the floor is never seen), each
/// counter-clockwise seen from outside.
fn faces(o: &Obstacle) -> Vec<[Vec3; 4]> {
    let c = o.centre();
    let (cx, cy, h) = (c[0] as f32, c[1] as f32, o.height_m() as f32);
    let ring: Vec<Vec3> = match *o {
        Obstacle::Box { size, yaw_deg, .. } => {
            let (s, co) = (yaw_deg as f32).to_radians().sin_cos();
            let (hx, hy) = (0.5 * size[0] as f32, 0.5 * size[1] as f32);
            [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
                .iter()
                .map(|&(x, y)| Vec3::new(cx + co * x - s * y, cy + s * x + co * y, 0.0))
                .collect()
        }
        Obstacle::Cylinder { radius_m, .. } => (0..CYLINDER_SIDES)
            .map(|k| {
                let a = k as f32 / CYLINDER_SIDES as f32 * std::f32::consts::TAU;
                Vec3::new(
                    cx + radius_m as f32 * a.cos(),
                    cy + radius_m as f32 * a.sin(),
                    0.0,
                )
            })
            .collect(),
    };
    let up = Vec3::Z * h;
    let n = ring.len();
    let mut out: Vec<[Vec3; 4]> = (0..n)
        .map(|k| {
            let (a, b) = (ring[k], ring[(k + 1) % n]);
            [a, b, b + up, a + up]
        })
        .collect();
    // The roof as a fan of quads from its centre (a quad per side, its last two corners equal).
    let top = Vec3::new(cx, cy, h);
    out.extend((0..n).map(|k| [top, ring[k] + up, ring[(k + 1) % n] + up, top]));
    out
}

/// The dashes of a blocked link from `a` to `b`: about 14 on, each 60 % of its period.
pub(super) fn dashes(a: Vec3, b: Vec3) -> impl Iterator<Item = (Vec3, Vec3)> {
    const N: usize = 14;
    (0..N).map(move |k| {
        let t0 = k as f32 / N as f32;
        let t1 = t0 + 0.6 / N as f32;
        (a.lerp(b, t0), a.lerp(b, t1))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block between the eye and a coalition is drawn see-through, with the beams; one aside
    /// opaque, with the ground; both lit (their faces' shades differ).
    #[test]
    fn a_block_that_hides_a_coalition_is_see_through() {
        let o = Obstacles::new(&[
            Obstacle::Box {
                centre: [0.0, 0.0],
                size: [20.0, 20.0, 40.0],
                yaw_deg: 0.0,
            },
            Obstacle::Cylinder {
                centre: [0.0, 200.0],
                radius_m: 5.0,
                height_m: 30.0,
            },
        ]);
        let eye = DVec3::new(-100.0, 0.0, 10.0);
        let faces = faces_of(&o, eye, &[DVec3::new(100.0, 0.0, 10.0)], [0.5; 3]);
        // The box: 4 walls and 4 roof quads; the cylinder 20 + 20.
        let (through, solid): (Vec<Face>, Vec<Face>) = faces.iter().partition(|f| f.see_through);
        assert_eq!((through.len(), solid.len()), (8, 40));
        assert!(through.iter().all(|f| f.color[3] == SEE_THROUGH));
        assert!(solid.iter().all(|f| f.color[3] == 1.0));
        let shades: std::collections::BTreeSet<u32> =
            through.iter().map(|f| f.color[0].to_bits()).collect();
        assert!(
            shades.len() >= 3,
            "walls and roof lit differently: {shades:?}"
        );
        assert_eq!(dashes(Vec3::ZERO, Vec3::X * 14.0).count(), 14);
    }
}
