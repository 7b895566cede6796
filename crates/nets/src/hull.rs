//! The convex hull of a 2-input net's training inputs: a tighter test of coverage than the box.
//!
//! The confidence box is the span of the training data per input; a few samples at its corners
//! make it look covered where no sample lies (a bench log sweeps mass against pressure along a
//! band, not over the whole rectangle). The hull is the smallest convex polygon holding every
//! training input, in the inputs' own units and order (for Net_C: `[mass_g, pressure_kpa]`).
//!
//! ```
//! use softleg_nets::Hull;
//! let hull = Hull::from_points(&[[0.0, 0.0], [4.0, 0.0], [4.0, 72.0], [2.0, 10.0]])?;
//! assert!(hull.contains(&[3.0, 20.0]));
//! assert!(!hull.contains(&[1.0, 60.0])); // inside the box [0, 4] x [0, 72], outside the hull
//! // (2, 10) lies inside the triangle of the other three. Its chord at y = 36: from the edge
//! // (0, 0)-(4, 72), at x = 2, to the edge x = 4.
//! assert_eq!(hull.chord_at(36.0), Some([2.0, 4.0]));
//! assert_eq!(hull.chord_at(80.0), None);
//! # Ok::<(), softleg_nets::HullError>(())
//! ```

use std::cmp::Ordering;

/// How far outside an edge a point may lie and still count inside, as a fraction of the hull's
/// bounding box (each axis scaled to its own span): the training points on the boundary count
/// inside whatever the rounding of the test.
pub const HULL_TOLERANCE: f64 = 1e-9;

/// A point closer than this to the line through its neighbours, as a fraction of the bounding
/// box, is not made a vertex: every corner the hull keeps turns clear of rounding, so that its
/// vertices still make a convex polygon when read back from a file to within an ulp. Dropping
/// such a point moves the boundary by no more than this, well inside [`HULL_TOLERANCE`].
const MIN_CORNER: f64 = 1e-12;

/// Why a set of points or vertices makes no hull.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HullError {
    /// A coordinate that is NaN or infinite.
    #[error("point {index} ({x}, {y}) is not finite")]
    NotFinite {
        /// Index of the point in the list given.
        index: usize,
        /// Its first coordinate.
        x: f64,
        /// Its second coordinate.
        y: f64,
    },
    /// Fewer than three points off one line: the points span no area.
    #[error(
        "{points} points ({distinct} distinct) span no area: a hull needs 3 points not on one line"
    )]
    Degenerate {
        /// Points given.
        points: usize,
        /// Of those, how many are distinct.
        distinct: usize,
    },
    /// A vertex list with fewer than three vertices.
    #[error("{vertices} vertices: a hull has at least 3")]
    TooFewVertices {
        /// Vertices given.
        vertices: usize,
    },
    /// A vertex list that does not turn left (counter-clockwise) at every vertex.
    #[error(
        "vertex {index} ({x}, {y}) does not turn counter-clockwise: the vertices are not a convex polygon in counter-clockwise order"
    )]
    NotConvex {
        /// Index of the vertex where the turn is not strictly to the left.
        index: usize,
        /// Its first coordinate.
        x: f64,
        /// Its second coordinate.
        y: f64,
    },
    /// A vertex list that turns left everywhere but winds around more than once (a star).
    #[error("the vertices wind around more than once: they are not a simple convex polygon")]
    Winding,
}

/// One edge of the hull in the bounding box's unit square: its start and unit direction.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Edge {
    start: [f64; 2],
    direction: [f64; 2],
}

/// The convex hull of a set of 2-D points, vertices counter-clockwise.
#[derive(Debug, Clone, PartialEq)]
pub struct Hull {
    vertices: Vec<[f64; 2]>,
    /// Lower corner of the bounding box.
    origin: [f64; 2],
    /// Width and height of the bounding box (both positive).
    span: [f64; 2],
    /// Edge `k` runs from vertex `k` to vertex `k + 1` (cyclically), in unit-square coordinates.
    edges: Vec<Edge>,
}

/// Twice the signed area of the triangle `o, a, b`: positive when `o -> a -> b` turns left.
fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// One chain of Andrew's algorithm over points in sorted order, without its last point: a
/// point is kept only where the chain turns left by more than [`MIN_CORNER`] (`unit` maps a
/// point into the bounding box's unit square).
fn monotone_chain<'a>(
    points: impl Iterator<Item = &'a [f64; 2]>,
    unit: impl Fn([f64; 2]) -> [f64; 2],
) -> Vec<[f64; 2]> {
    let mut chain: Vec<[f64; 2]> = Vec::new();
    for &p in points {
        while let [.., a, b] = chain[..] {
            let (a, b, q) = (unit(a), unit(b), unit(p));
            // Twice the triangle's area over its base a-q: b's distance to the left of a-q.
            if cross(a, b, q) > MIN_CORNER * (q[0] - a[0]).hypot(q[1] - a[1]) {
                break;
            }
            chain.pop();
        }
        chain.push(p);
    }
    chain.pop();
    chain
}

/// [`HullError::NotFinite`] for the first point with a coordinate that is NaN or infinite.
fn all_finite(points: &[[f64; 2]]) -> Result<(), HullError> {
    match points
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        Some(index) => Err(HullError::NotFinite {
            index,
            x: points[index][0],
            y: points[index][1],
        }),
        None => Ok(()),
    }
}

/// The lower corner and the size of the points' bounding box.
fn bounding_box(points: &[[f64; 2]]) -> ([f64; 2], [f64; 2]) {
    let fold =
        |k: usize, f: fn(f64, f64) -> f64, start: f64| points.iter().map(|p| p[k]).fold(start, f);
    let origin = [
        fold(0, f64::min, f64::INFINITY),
        fold(1, f64::min, f64::INFINITY),
    ];
    let upper = [
        fold(0, f64::max, f64::NEG_INFINITY),
        fold(1, f64::max, f64::NEG_INFINITY),
    ];
    (origin, [upper[0] - origin[0], upper[1] - origin[1]])
}

impl Hull {
    /// The convex hull of `points` (Andrew's monotone chain). Points on an edge are not
    /// vertices. Refused: a point that is not finite, and points that span no area (fewer than
    /// three distinct points, or all on one line).
    pub fn from_points(points: &[[f64; 2]]) -> Result<Hull, HullError> {
        all_finite(points)?;
        let mut sorted = points.to_vec();
        sorted.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        sorted.dedup();
        let degenerate = HullError::Degenerate {
            points: points.len(),
            distinct: sorted.len(),
        };
        if sorted.len() < 3 {
            return Err(degenerate);
        }
        let (origin, span) = bounding_box(&sorted);
        if span[0] <= 0.0 || span[1] <= 0.0 {
            return Err(degenerate);
        }
        let unit = |p: [f64; 2]| [(p[0] - origin[0]) / span[0], (p[1] - origin[1]) / span[1]];
        // The lower chain left to right, the upper one right to left; each drops the last
        // point, which starts the other.
        let mut chain = monotone_chain(sorted.iter(), unit);
        chain.extend(monotone_chain(sorted.iter().rev(), unit));
        if chain.len() < 3 {
            return Err(degenerate);
        }
        Self::checked(chain).map_err(|_| degenerate)
    }

    /// A hull from its vertices, as a model file stores them: at least three, finite, a convex
    /// polygon in counter-clockwise order (a strict left turn at every vertex, once around).
    pub fn from_vertices(vertices: &[[f64; 2]]) -> Result<Hull, HullError> {
        if vertices.len() < 3 {
            return Err(HullError::TooFewVertices {
                vertices: vertices.len(),
            });
        }
        all_finite(vertices)?;
        Self::checked(vertices.to_vec())
    }

    /// Checks that `vertices` turn strictly left at each vertex and go round once, and builds
    /// the hull's edges.
    fn checked(vertices: Vec<[f64; 2]>) -> Result<Hull, HullError> {
        let n = vertices.len();
        for index in 0..n {
            let (previous, here, next) = (
                vertices[(index + n - 1) % n],
                vertices[index],
                vertices[(index + 1) % n],
            );
            // Written so that an overflow to NaN is refused too.
            if cross(previous, here, next).partial_cmp(&0.0) != Some(Ordering::Greater) {
                return Err(HullError::NotConvex {
                    index,
                    x: here[0],
                    y: here[1],
                });
            }
        }
        // Left turns everywhere and once around: the edge directions' angles add up to one
        // full turn (a star polygon's add up to two or more).
        let turning: f64 = (0..n)
            .map(|k| {
                let (a, b, c) = (vertices[k], vertices[(k + 1) % n], vertices[(k + 2) % n]);
                let (u, v) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
                (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1])
            })
            .sum();
        if turning > 3.0 * std::f64::consts::PI {
            return Err(HullError::Winding);
        }
        let (origin, span) = bounding_box(&vertices);
        let unit = |p: [f64; 2]| [(p[0] - origin[0]) / span[0], (p[1] - origin[1]) / span[1]];
        let edges = (0..n)
            .map(|k| {
                let (a, b) = (unit(vertices[k]), unit(vertices[(k + 1) % n]));
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                let length = dx.hypot(dy);
                Edge {
                    start: a,
                    direction: [dx / length, dy / length],
                }
            })
            .collect();
        Ok(Hull {
            vertices,
            origin,
            span,
            edges,
        })
    }

    /// The vertices, counter-clockwise, in the inputs' units.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// The range of the first coordinate along the line where the second equals `y`: the chord
    /// of the hull at `y`, `[lo, hi]` (a single point at a vertex), or `None` if the line misses
    /// the hull. For a (mass, angle) hull: the masses the data cover at one angle.
    pub fn chord_at(&self, y: f64) -> Option<[f64; 2]> {
        let n = self.vertices.len();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..n {
            let [x0, y0] = self.vertices[k];
            let [x1, y1] = self.vertices[(k + 1) % n];
            if (y0 - y) * (y1 - y) > 0.0 {
                continue;
            }
            let x = if y1 == y0 {
                // A horizontal edge on the line: both its ends.
                lo = lo.min(x0.min(x1));
                hi = hi.max(x0.max(x1));
                continue;
            } else {
                x0 + (x1 - x0) * (y - y0) / (y1 - y0)
            };
            lo = lo.min(x);
            hi = hi.max(x);
        }
        (lo <= hi).then_some([lo, hi])
    }

    /// Whether `point` (two coordinates, in the hull's units and order) lies in the hull or on
    /// its boundary, within [`HULL_TOLERANCE`] of the bounding box. A coordinate that is NaN,
    /// and a point of another width than two, are outside. Allocates nothing.
    pub fn contains(&self, point: &[f64]) -> bool {
        let &[x, y] = point else {
            return false;
        };
        let u = [
            (x - self.origin[0]) / self.span[0],
            (y - self.origin[1]) / self.span[1],
        ];
        self.edges.iter().all(|e| {
            // Signed distance to the left of the edge, in unit-square lengths.
            let left = e.direction[0] * (u[1] - e.start[1]) - e.direction[1] * (u[0] - e.start[0]);
            // Written so that NaN is outside.
            matches!(
                left.partial_cmp(&-HULL_TOLERANCE),
                Some(Ordering::Greater | Ordering::Equal)
            )
        })
    }
}
