//! Simple polygons in the x–y plane for 2-D scenes: slopes, weirs, steps
//! and trapezoidal channels as a list of vertices.
//!
//! A polygon is closed (the last vertex joins the first), has at least
//! three vertices, a non-zero area, and no two edges that cross or touch
//! except consecutive edges at their shared vertex; either orientation.
//! A point is inside by the even–odd rule.

/// Why a vertex list is not a simple polygon.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum PolygonProblem {
    TooFewVertices(usize),
    NotFinite(usize),
    ZeroArea,
    SelfIntersecting(usize, usize),
}

impl std::fmt::Display for PolygonProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TooFewVertices(n) => write!(f, "{n} vertices; a polygon needs at least 3"),
            Self::NotFinite(k) => write!(f, "vertex {k} is not finite"),
            Self::ZeroArea => write!(f, "its area is zero (collinear or repeated vertices)"),
            Self::SelfIntersecting(a, b) => {
                write!(
                    f,
                    "edges {a} and {b} intersect (a polygon must not cross itself)"
                )
            }
        }
    }
}

/// A checked simple polygon.
#[derive(Debug, Clone)]
pub(crate) struct Polygon {
    pub v: Vec<[f64; 2]>,
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Whether segments `ab` and `cd` share a point.
fn segments_meet(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let d1 = cross(c, d, a);
    let d2 = cross(c, d, b);
    let d3 = cross(a, b, c);
    let d4 = cross(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

impl Polygon {
    /// Checks `vertices` and returns the polygon.
    pub fn new(vertices: &[[f64; 2]]) -> Result<Self, PolygonProblem> {
        let n = vertices.len();
        if n < 3 {
            return Err(PolygonProblem::TooFewVertices(n));
        }
        if let Some(k) = vertices
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(PolygonProblem::NotFinite(k));
        }
        let p = Polygon {
            v: vertices.to_vec(),
        };
        for i in 0..n {
            for j in i + 1..n {
                // Consecutive edges share a vertex by construction.
                if j == i + 1 || (i == 0 && j == n - 1) {
                    continue;
                }
                let (a, b) = p.edge(i);
                let (c, d) = p.edge(j);
                if segments_meet(a, b, c, d) {
                    return Err(PolygonProblem::SelfIntersecting(i, j));
                }
            }
        }
        let area = p.signed_area();
        if !(area.abs() > 0.0 && area.is_finite()) {
            return Err(PolygonProblem::ZeroArea);
        }
        Ok(p)
    }

    fn edge(&self, i: usize) -> ([f64; 2], [f64; 2]) {
        (self.v[i], self.v[(i + 1) % self.v.len()])
    }

    fn signed_area(&self) -> f64 {
        let n = self.v.len();
        0.5 * (0..n)
            .map(|i| {
                let (a, b) = self.edge(i);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
    }

    /// Lower and upper corners of the bounding box.
    pub fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in &self.v {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        (lo, hi)
    }

    /// Whether `p` is inside (even–odd rule; points on an edge may go
    /// either way, which the callers' distance margins make moot).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let mut inside = false;
        for i in 0..self.v.len() {
            let (a, b) = self.edge(i);
            if (a[1] > p[1]) != (b[1] > p[1]) {
                let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if p[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// The point of the boundary nearest to `p`, and its distance.
    pub fn nearest(&self, p: [f64; 2]) -> ([f64; 2], f64) {
        let mut best = (p, f64::INFINITY);
        for i in 0..self.v.len() {
            let (a, b) = self.edge(i);
            let ab = [b[0] - a[0], b[1] - a[1]];
            let len2 = ab[0] * ab[0] + ab[1] * ab[1];
            let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0);
            let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            if d < best.1 {
                best = (q, d);
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squares_are_simple_and_bow_ties_are_not() {
        let sq = Polygon::new(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]).unwrap();
        assert!(sq.contains([0.5, 0.5]) && !sq.contains([1.5, 0.5]));
        assert_eq!(sq.nearest([0.5, 0.2]).1, 0.2);
        let bow = Polygon::new(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
        assert!(matches!(bow, Err(PolygonProblem::SelfIntersecting(_, _))));
        assert_eq!(
            Polygon::new(&[[0.0, 0.0], [1.0, 0.0]]).unwrap_err(),
            PolygonProblem::TooFewVertices(2)
        );
        assert_eq!(
            Polygon::new(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).unwrap_err(),
            PolygonProblem::ZeroArea
        );
        assert!(matches!(
            Polygon::new(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]]),
            Err(PolygonProblem::NotFinite(1))
        ));
    }
}
