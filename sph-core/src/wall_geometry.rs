//! Wall-face geometry of boundary particles: the ghost node of each wall
//! particle for modified dynamic boundaries (mDBC).
//!
//! The solid is the union of the scene's wall boxes (fixed walls, tanks,
//! moving boxes). For a wall particle at `r_b`, every face of every box that
//! may hold fluid (every face of a wall or moving box; the inner faces and
//! the tops of a tank's walls, not its outside) is a candidate: the point `q` of the face nearest to `r_b` (its projection,
//! clamped to the face, so a face's edge or corner point where the
//! projection falls outside). A candidate counts when the face is *exposed*
//! there: just outside it, `q + ε n` (moved by ε past the edge too where the
//! projection was clamped), is neither inside another solid box nor outside
//! the domain. The nearest exposed candidate is the wall face of
//! the particle, and its ghost node is the mirror image through it,
//! `r_g = 2 q − r_b`: across the face where `q` is a projection, through
//! the corner point where it is clamped (the inner corners of a tank), and
//! through the corner point of two faces at the same distance (the outer
//! corners of a gate). When exposed faces on opposite sides are equally
//! near (the middle layer of a wall with fluid on either side), the one with
//! more fluid particles near its ghost in the initial state wins.
//!
//! A face counts as covered only by a box that moves with it (fixed walls by
//! fixed walls, a moving box by boxes of the same motion): the floor under a
//! gate faces up, and so does the gate's bottom face down, since the gate
//! leaves the floor. The ghost offset `r_g − r_b` is stored, so it moves with
//! a moving wall.

use nalgebra::SVector;

/// An axis-aligned solid box of the scene.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SolidBox<const D: usize> {
    pub lo: SVector<f64, D>,
    pub hi: SVector<f64, D>,
    /// The prescribed motion the box follows (`None` for a fixed wall).
    pub motion: Option<u16>,
    /// Which faces may hold fluid, `[axis][side]` (side 0 the lower): all of
    /// a wall box's; the inner ones (and the tops of side walls) of a tank's.
    pub wet: [[bool; 2]; D],
}

impl<const D: usize> SolidBox<D> {
    /// A box all of whose faces may hold fluid.
    pub fn new(lo: SVector<f64, D>, hi: SVector<f64, D>, motion: Option<u16>) -> Self {
        Self {
            lo,
            hi,
            motion,
            wet: [[true; 2]; D],
        }
    }

    /// Whether `p` lies inside the box by more than `tol` on every axis.
    fn contains(&self, p: &SVector<f64, D>, tol: f64) -> bool {
        (0..D).all(|d| p[d] > self.lo[d] + tol && p[d] < self.hi[d] - tol)
    }
}

/// A candidate wall-face point of a particle.
#[derive(Debug, Clone, Copy)]
struct Candidate<const D: usize> {
    q: SVector<f64, D>,
    dist2: f64,
    axis: usize,
    side: usize,
}

/// Ghost-node offsets `r_g − r_b` of the boundary particles `walls`
/// (positions), given the solid boxes, the domain and a count of fluid
/// particles near a point (used to break ties between opposite faces).
/// A particle without an exposed face gets a zero offset (its ghost is
/// itself).
pub(crate) fn ghost_offsets<const D: usize>(
    walls: &[(SVector<f64, D>, usize)],
    boxes: &[SolidBox<D>],
    domain: (SVector<f64, D>, SVector<f64, D>),
    spacing: f64,
    periodic: [bool; D],
    fluid_near: impl Fn(&SVector<f64, D>) -> usize,
) -> Vec<SVector<f64, D>> {
    let eps = 1e-6 * spacing;
    let tie = 1e-6 * spacing * spacing;
    let (dlo, dhi) = domain;
    let mut cands: Vec<Candidate<D>> = Vec::new();
    walls
        .iter()
        .map(|&(rb, own)| {
            cands.clear();
            let own_motion = boxes[own].motion;
            for bx in boxes {
                for axis in 0..D {
                    for side in 0..2 {
                        if !bx.wet[axis][side] {
                            continue;
                        }
                        let mut q = rb;
                        for d in 0..D {
                            q[d] = q[d].clamp(bx.lo[d], bx.hi[d]);
                        }
                        q[axis] = if side == 0 { bx.lo[axis] } else { bx.hi[axis] };
                        // Along a periodic axis the domain's ends are no
                        // faces: the box goes on past them.
                        if periodic[axis]
                            && ((q[axis] - dlo[axis]).abs() < eps
                                || (q[axis] - dhi[axis]).abs() < eps)
                        {
                            continue;
                        }
                        // Just outside the face, and past the edge where
                        // the projection was clamped (so that a point on a
                        // seam between two boxes counts as covered).
                        let mut out = q;
                        out[axis] += if side == 0 { -eps } else { eps };
                        for d in (0..D).filter(|&d| d != axis) {
                            let off = q[d] - rb[d];
                            if off.abs() > eps {
                                out[d] += eps * off.signum();
                            }
                        }
                        let in_domain =
                            (0..D).all(|d| periodic[d] || (out[d] > dlo[d] && out[d] < dhi[d]));
                        if !in_domain {
                            continue;
                        }
                        // Covered by a solid box that moves with this one
                        // (a gate leaves the floor it stands on, and the
                        // floor the gate).
                        let covered = boxes
                            .iter()
                            .any(|o| o.motion == own_motion && o.contains(&out, 0.5 * eps));
                        if covered {
                            continue;
                        }
                        cands.push(Candidate {
                            q,
                            dist2: (q - rb).norm_squared(),
                            axis,
                            side,
                        });
                    }
                }
            }
            let Some(best) = cands.iter().map(|c| c.dist2).min_by(f64::total_cmp) else {
                return SVector::zeros();
            };
            let mut near: Vec<Candidate<D>> = cands
                .iter()
                .copied()
                .filter(|c| c.dist2 <= best + tie)
                .collect();
            // One candidate per (axis, side): the same face point found
            // through two adjacent boxes counts once.
            near.sort_by_key(|c| (c.axis, c.side));
            near.dedup_by_key(|c| (c.axis, c.side));
            // Opposite sides on one axis: keep the side with more fluid
            // near its ghost (the first on a tie).
            let mut chosen: Vec<Candidate<D>> = Vec::new();
            for axis in 0..D {
                let on: Vec<&Candidate<D>> = near.iter().filter(|c| c.axis == axis).collect();
                match on.len() {
                    0 => {}
                    1 => chosen.push(*on[0]),
                    _ => {
                        let count = |c: &Candidate<D>| fluid_near(&(c.q * 2.0 - rb));
                        let pick = if count(on[1]) > count(on[0]) {
                            on[1]
                        } else {
                            on[0]
                        };
                        chosen.push(*pick);
                    }
                }
            }
            // One face: its point. Several at the same distance (a convex
            // corner of the solid): the corner point, each chosen face's
            // coordinate on its own axis. A clamped projection (a concave
            // corner of the fluid region) is already the corner point.
            let mut q = chosen[0].q;
            if chosen.len() > 1 {
                q = rb;
                for c in &chosen {
                    q[c.axis] = c.q[c.axis];
                }
                for c in &chosen {
                    for d in 0..D {
                        if (c.q[d] - rb[d]).abs() > eps && !chosen.iter().any(|o| o.axis == d) {
                            q[d] = c.q[d];
                        }
                    }
                }
            }
            (q - rb) * 2.0
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn bx(lo: [f64; 2], hi: [f64; 2], moving: bool) -> SolidBox<2> {
        SolidBox::new(Vector2::from(lo), Vector2::from(hi), moving.then_some(0))
    }

    fn only(mut b: SolidBox<2>, wet: &[(usize, usize)]) -> SolidBox<2> {
        b.wet = [[false; 2]; 2];
        for &(axis, side) in wet {
            b.wet[axis][side] = true;
        }
        b
    }

    /// A tank of inner box [0, 1] × [0, 1] with three layers of Δx = 0.1:
    /// floor, left and right walls as the builder makes them.
    fn tank() -> Vec<SolidBox<2>> {
        vec![
            only(bx([-0.3, -0.3], [1.3, 0.0], false), &[(1, 1)]),
            only(bx([-0.3, 0.0], [0.0, 1.0], false), &[(0, 1), (1, 1)]),
            only(bx([1.0, 0.0], [1.3, 1.0], false), &[(0, 0), (1, 1)]),
        ]
    }

    fn ghost(p: [f64; 2], own: usize, boxes: &[SolidBox<2>]) -> Vector2<f64> {
        let domain = (Vector2::new(-0.5, -0.5), Vector2::new(1.5, 1.5));
        let rb = Vector2::from(p);
        rb + ghost_offsets(&[(rb, own)], boxes, domain, 0.1, [false; 2], |_| 0)[0]
    }

    fn close(a: Vector2<f64>, b: [f64; 2]) -> bool {
        (a - Vector2::from(b)).norm() < 1e-12
    }

    #[test]
    fn floor_side_and_corner_ghosts_of_a_tank() {
        let t = tank();
        // Floor under the fluid: mirrored across y = 0.
        assert!(close(ghost([0.45, -0.05], 0, &t), [0.45, 0.05]));
        assert!(close(ghost([0.45, -0.15], 0, &t), [0.45, 0.15]));
        // Side walls: across x = 0 and x = 1.
        assert!(close(ghost([-0.05, 0.35], 1, &t), [0.05, 0.35]));
        assert!(close(ghost([1.15, 0.35], 2, &t), [0.85, 0.35]));
        // Corner blocks (part of the floor): through the corner point.
        assert!(close(ghost([-0.05, -0.05], 0, &t), [0.05, 0.05]));
        assert!(close(ghost([-0.15, -0.05], 0, &t), [0.15, 0.05]));
        assert!(close(ghost([1.25, -0.15], 0, &t), [0.75, 0.15]));
        // Outermost layer: mirrored into the tank too (the outside is dry).
        assert!(close(ghost([-0.25, 0.5], 1, &t), [0.25, 0.5]));
        // Top of a side wall: through its inner corner point.
        assert!(close(ghost([-0.05, 0.95], 1, &t), [0.05, 1.05]));
    }

    #[test]
    fn gate_corners_and_the_floor_under_it() {
        // A gate [0.5, 0.8] × [0, 0.6] standing on the tank floor.
        let mut b = tank();
        b.push(bx([0.5, 0.0], [0.8, 0.6], true));
        // Face towards the water (x < 0.5) and the dry side.
        assert!(close(ghost([0.55, 0.25], 3, &b), [0.45, 0.25]));
        assert!(close(ghost([0.75, 0.25], 3, &b), [0.85, 0.25]));
        // Top corners: through the corner point.
        assert!(close(ghost([0.55, 0.55], 3, &b), [0.45, 0.65]));
        assert!(close(ghost([0.75, 0.55], 3, &b), [0.85, 0.65]));
        // Bottom row: the gate leaves the floor, so its lower face is a face
        // (the corner particle through the corner point, the middle one
        // downwards).
        assert!(close(ghost([0.55, 0.05], 3, &b), [0.45, -0.05]));
        assert!(close(ghost([0.65, 0.05], 3, &b), [0.65, -0.05]));
        // The floor under the gate is mirrored upwards (the gate leaves).
        assert!(close(ghost([0.65, -0.05], 0, &b), [0.65, 0.05]));
    }

    #[test]
    fn middle_layer_prefers_the_wet_side() {
        let b = vec![bx([0.4, 0.0], [0.7, 1.0], false)];
        let domain = (Vector2::new(-0.5, -0.5), Vector2::new(1.5, 1.5));
        let rb = Vector2::new(0.55, 0.5);
        let wet_right = |p: &Vector2<f64>| usize::from(p[0] > 0.55);
        let g = rb + ghost_offsets(&[(rb, 0)], &b, domain, 0.1, [false; 2], wet_right)[0];
        assert!(close(g, [0.85, 0.5]));
        let wet_left = |p: &Vector2<f64>| usize::from(p[0] < 0.55);
        let g = rb + ghost_offsets(&[(rb, 0)], &b, domain, 0.1, [false; 2], wet_left)[0];
        assert!(close(g, [0.25, 0.5]));
    }
}
