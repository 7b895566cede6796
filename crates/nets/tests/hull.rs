//! The convex hull against answers worked out independently: a square and a triangle whose
//! insides are known inequalities, the shoelace area for the orientation, and refusals.

use softleg_nets::{Hull, HullError};

const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

/// Twice the signed area (shoelace): positive for counter-clockwise vertices.
fn twice_area(v: &[[f64; 2]]) -> f64 {
    (0..v.len())
        .map(|k| {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// A small deterministic generator of numbers in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn the_hull_of_a_square_with_points_inside_and_on_its_edges_is_its_four_corners() {
    // Corners in a scrambled order, edge midpoints, the centre, and a repeated corner.
    let points = [
        [0.5, 0.5],
        [1.0, 1.0],
        [0.5, 0.0],
        [0.0, 0.0],
        [1.0, 0.5],
        [0.0, 1.0],
        [0.5, 1.0],
        [1.0, 0.0],
        [0.0, 0.5],
        [1.0, 1.0],
    ];
    let hull = Hull::from_points(&points).unwrap();
    // Counter-clockwise from the lowest-left corner.
    assert_eq!(hull.vertices(), &SQUARE);
    assert_eq!(twice_area(hull.vertices()), 2.0);
    for p in points {
        assert!(hull.contains(&p), "{p:?} is a training point");
    }
    assert!(hull.contains(&[0.25, 0.75]));
    // Just outside each edge, and within the tolerance of one.
    for p in [
        [1.0 + 1e-6, 0.5],
        [0.5, -1e-6],
        [-1e-6, 0.5],
        [0.5, 1.0 + 1e-6],
    ] {
        assert!(!hull.contains(&p), "{p:?} is outside the square");
    }
    assert!(hull.contains(&[1.0 + 1e-12, 0.5]));
    assert!(!hull.contains(&[2.0, 2.0]));
}

#[test]
fn inside_a_triangle_is_its_three_inequalities() {
    // x >= 0, y >= 0, x / 4 + y / 2 <= 1.
    let hull = Hull::from_points(&[[0.0, 2.0], [4.0, 0.0], [0.0, 0.0]]).unwrap();
    assert_eq!(hull.vertices(), &[[0.0, 0.0], [4.0, 0.0], [0.0, 2.0]]);
    assert!(hull.contains(&[2.0, 0.999]));
    assert!(!hull.contains(&[2.0, 1.001]));
    let mut rng = Lcg(7);
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..20_000 {
        let (x, y) = (-1.0 + 6.0 * rng.next(), -1.0 + 4.0 * rng.next());
        let margin = x.min(y).min(1.0 - x / 4.0 - y / 2.0);
        if margin.abs() < 1e-6 {
            continue;
        }
        let truth = margin > 0.0;
        assert_eq!(hull.contains(&[x, y]), truth, "({x}, {y})");
        if truth {
            inside += 1;
        } else {
            outside += 1;
        }
    }
    assert!(inside > 1000 && outside > 1000, "{inside} / {outside}");
}

#[test]
fn every_point_a_hull_is_built_from_lies_in_it_whatever_their_units_and_order() {
    // A band of mass (g) against pressure (kPa), as a bench log sweeps it: scales 20 apart.
    let mut rng = Lcg(3);
    let mut points: Vec<[f64; 2]> = (0..400)
        .map(|_| {
            let m = 4.0 * rng.next();
            [m, 15.0 * m + 8.0 * rng.next()]
        })
        .collect();
    let hull = Hull::from_points(&points).unwrap();
    assert!(twice_area(hull.vertices()) > 0.0, "counter-clockwise");
    assert!(points.iter().all(|p| hull.contains(p)));
    // A corner of the box that no sample is near.
    assert!(!hull.contains(&[0.1, 60.0]));
    points.reverse();
    assert_eq!(Hull::from_points(&points).unwrap(), hull);
}

#[test]
fn nan_infinity_and_other_widths_are_outside() {
    let hull = Hull::from_vertices(&SQUARE).unwrap();
    for p in [
        &[f64::NAN, 0.5][..],
        &[0.5, f64::NAN],
        &[f64::INFINITY, 0.5],
        &[0.5],
        &[0.5, 0.5, 0.5],
    ] {
        assert!(!hull.contains(p), "{p:?}");
    }
}

#[test]
fn points_that_span_no_area_are_refused() {
    assert_eq!(
        Hull::from_points(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]]),
        Err(HullError::Degenerate {
            points: 4,
            distinct: 4
        })
    );
    assert_eq!(
        Hull::from_points(&[[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]),
        Err(HullError::Degenerate {
            points: 3,
            distinct: 2
        })
    );
    assert!(matches!(
        Hull::from_points(&[]),
        Err(HullError::Degenerate { points: 0, .. })
    ));
    assert!(matches!(
        Hull::from_points(&[[0.0, 0.0], [1.0, f64::NAN], [1.0, 1.0]]),
        Err(HullError::NotFinite { index: 1, .. })
    ));
}

#[test]
fn vertices_from_a_file_must_be_a_convex_counter_clockwise_polygon() {
    assert_eq!(
        Hull::from_vertices(&SQUARE).unwrap().vertices(),
        &SQUARE,
        "kept as given"
    );
    // Any starting vertex will do.
    assert!(Hull::from_vertices(&[SQUARE[2], SQUARE[3], SQUARE[0], SQUARE[1]]).is_ok());
    let clockwise: Vec<[f64; 2]> = SQUARE.iter().rev().copied().collect();
    assert!(matches!(
        Hull::from_vertices(&clockwise),
        Err(HullError::NotConvex { .. })
    ));
    // A vertex on an edge, and a dent.
    let collinear = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 1.0]];
    assert!(matches!(
        Hull::from_vertices(&collinear),
        Err(HullError::NotConvex { index: 1, .. })
    ));
    let dent = [[0.0, 0.0], [1.0, 0.0], [0.5, 0.2], [1.0, 1.0], [0.0, 1.0]];
    assert!(matches!(
        Hull::from_vertices(&dent),
        Err(HullError::NotConvex { index: 2, .. })
    ));
    // A pentagram turns left at every point but goes round twice.
    let star: Vec<[f64; 2]> = (0..5)
        .map(|k| {
            let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
            [a.cos(), a.sin()]
        })
        .collect();
    assert_eq!(Hull::from_vertices(&star), Err(HullError::Winding));
    assert_eq!(
        Hull::from_vertices(&SQUARE[..2]),
        Err(HullError::TooFewVertices { vertices: 2 })
    );
    assert!(matches!(
        Hull::from_vertices(&[[0.0, 0.0], [1.0, 0.0], [f64::INFINITY, 1.0]]),
        Err(HullError::NotFinite { index: 2, .. })
    ));
}

#[test]
fn a_built_hull_reads_back_from_its_vertices() {
    let mut rng = Lcg(11);
    let points: Vec<[f64; 2]> = (0..200).map(|_| [rng.next(), rng.next()]).collect();
    let hull = Hull::from_points(&points).unwrap();
    assert_eq!(Hull::from_vertices(hull.vertices()).unwrap(), hull);
}

#[test]
fn points_along_an_edge_up_to_rounding_are_not_corners_and_survive_an_ulp() {
    // Masses 0.1, 0.2, ... (rounded) on two parallel lines, as a bench log's band: in exact
    // arithmetic each line is one edge; in floating point its points wobble by an ulp.
    let points: Vec<[f64; 2]> = (0..40)
        .flat_map(|k| {
            let m = 0.1 + 0.1 * k as f64;
            [[m, 43.0 + 20.0 * m], [m, 37.0 + 20.0 * m]]
        })
        .collect();
    let hull = Hull::from_points(&points).unwrap();
    assert_eq!(hull.vertices().len(), 4, "{:?}", hull.vertices());
    assert!(points.iter().all(|p| hull.contains(p)));
    // A file's decimal text may read back an ulp away: still a convex polygon.
    for shift in [f64::next_up, f64::next_down] {
        let moved: Vec<[f64; 2]> = hull
            .vertices()
            .iter()
            .enumerate()
            .map(|(k, v)| {
                if k % 2 == 0 {
                    [shift(v[0]), v[1]]
                } else {
                    [v[0], shift(v[1])]
                }
            })
            .collect();
        assert!(Hull::from_vertices(&moved).is_ok());
    }
}

#[test]
fn a_chord_spans_the_hull_where_a_line_crosses_it_and_nowhere_else() {
    // A triangle with a horizontal base and its apex off centre.
    let hull = softleg_nets::Hull::from_points(&[[0.0, 0.0], [6.0, 0.0], [2.0, 4.0]]).unwrap();
    // Along the base, its two ends; at the apex, one point; halfway up, x from 1 to 4.
    assert_eq!(hull.chord_at(0.0), Some([0.0, 6.0]));
    assert_eq!(hull.chord_at(4.0), Some([2.0, 2.0]));
    let [lo, hi] = hull.chord_at(2.0).unwrap();
    assert!(
        (lo - 1.0).abs() < 1e-12 && (hi - 4.0).abs() < 1e-12,
        "{lo} {hi}"
    );
    assert_eq!(hull.chord_at(-0.1), None);
    assert_eq!(hull.chord_at(4.1), None);
    // Every point of a chord is inside the hull.
    for y in [0.5, 1.7, 3.3] {
        let [lo, hi] = hull.chord_at(y).unwrap();
        for x in [lo, 0.5 * (lo + hi), hi] {
            assert!(hull.contains(&[x, y]), "({x}, {y})");
        }
    }
}
