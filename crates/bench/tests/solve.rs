//! The root finder against analytic roots, its treatment of the bracket's ends, and the bits of
//! the three hand-written finders it replaced (so that no caller's result moved).

use std::cell::Cell;
use std::convert::Infallible;

use softleg_bench::solve::{Ends, Method, SolveError, increasing_root};

fn cube_minus_two(x: f64) -> Result<f64, Infallible> {
    Ok(x * x * x - 2.0)
}

fn cube_slope(x: f64) -> f64 {
    3.0 * x * x
}

/// `f`, counting its evaluations in `n`.
fn counted<'a>(
    n: &'a Cell<u32>,
    f: impl Fn(f64) -> f64 + 'a,
) -> impl FnMut(f64) -> Result<f64, Infallible> + 'a {
    move |x| {
        n.set(n.get() + 1);
        Ok(f(x))
    }
}

#[test]
fn cube_root_of_two_by_both_methods() -> Result<(), SolveError<Infallible>> {
    let newton = Method::newton(cube_slope, 1e-12, 200);
    let x = increasing_root(cube_minus_two, [0.0, 2.0], Ends::Refuse, newton)?;
    assert_eq!(x, 2f64.cbrt());
    // From a midpoint where the slope is zero, the first step is a halving.
    let x = increasing_root(cube_minus_two, [-3.0, 3.0], Ends::Refuse, newton)?;
    assert_eq!(x, 2f64.cbrt());
    let x = increasing_root(
        cube_minus_two,
        [0.0, 2.0],
        Ends::Refuse,
        Method::bisection(60),
    )?;
    assert!((x - 2f64.cbrt()).abs() <= 2.0 * f64::EPSILON);
    Ok(())
}

/// The bits the pre-refactor finders gave (the surrogate's Newton solve, and the plant's two
/// 60-halving bisections): a change of midpoint formula, stopping rule or count shows here.
#[test]
fn iterates_are_those_of_the_finders_it_replaced() -> Result<(), SolveError<Infallible>> {
    let ln = |x: f64| Ok::<f64, Infallible>(x.exp() - 5.0);
    let cases = [
        (
            increasing_root(
                cube_minus_two,
                [0.0, 2.0],
                Ends::Refuse,
                Method::bisection(60),
            )?,
            0x3ff4_28a2_f98d_728c_u64,
        ),
        (
            increasing_root(ln, [-1.0, 4.0], Ends::Refuse, Method::bisection(60))?,
            0x3ff9_c041_f7ed_8d34,
        ),
        (
            increasing_root(
                ln,
                [-1.0, 4.0],
                Ends::Refuse,
                Method::newton(f64::exp, 1e-12, 200),
            )?,
            0x3ff9_c041_f7ed_8d34,
        ),
    ];
    for (k, (x, bits)) in cases.into_iter().enumerate() {
        assert_eq!(x.to_bits(), bits, "case {k}: {x}");
    }
    Ok(())
}

#[test]
fn bisection_evaluates_the_ends_then_exactly_its_halvings() -> Result<(), SolveError<Infallible>> {
    let n = Cell::new(0);
    increasing_root(
        counted(&n, |x| x - 0.3),
        [0.0, 1.0],
        Ends::Clamp,
        Method::bisection(60),
    )?;
    assert_eq!(n.get(), 62);
    Ok(())
}

#[test]
fn newton_stops_at_an_exact_root_and_falls_back_to_halving() -> Result<(), SolveError<Infallible>> {
    let n = Cell::new(0);
    let x = increasing_root(
        counted(&n, |x| x - 1.0),
        [0.0, 2.0],
        Ends::Refuse,
        Method::newton(|_| 1.0, 1e-12, 200),
    )?;
    assert_eq!((x, n.get()), (1.0, 3));
    // With no usable slope every step halves; it still meets the tolerance.
    let x = increasing_root(
        cube_minus_two,
        [0.0, 2.0],
        Ends::Refuse,
        Method::newton(|_| 0.0, 1e-12, 200),
    )?;
    assert!((x - 2f64.cbrt()).abs() <= 1e-12 * (1.0 + x));
    Ok(())
}

#[test]
fn clamp_returns_the_end_at_or_beyond_the_root() -> Result<(), SolveError<Infallible>> {
    let n = Cell::new(0);
    let clamp = |f: fn(f64) -> f64, n: &Cell<u32>| {
        increasing_root(
            counted(n, f),
            [0.0, 2.0],
            Ends::Clamp,
            Method::bisection(60),
        )
    };
    assert_eq!(clamp(|x| x - 5.0, &n)?, 2.0);
    assert_eq!(clamp(|x| x + 1.0, &n)?, 0.0);
    // A root exactly at an end is that end.
    assert_eq!(clamp(|x| x, &n)?, 0.0);
    assert_eq!(clamp(|x| x - 2.0, &n)?, 2.0);
    assert_eq!(n.get(), 8, "only the ends are evaluated");
    Ok(())
}

#[test]
fn refuse_says_where_the_root_is_not() {
    let refuse = |f: fn(f64) -> f64| {
        increasing_root(
            |x| Ok::<f64, Infallible>(f(x)),
            [0.0, 2.0],
            Ends::Refuse,
            Method::bisection(60),
        )
    };
    assert_eq!(
        refuse(|x| x - 5.0),
        Err(SolveError::RootAbove {
            hi: 2.0,
            f_hi: -3.0
        })
    );
    assert_eq!(
        refuse(|x| x + 1.0),
        Err(SolveError::RootBelow { lo: 0.0, f_lo: 1.0 })
    );
    assert_eq!(
        refuse(|x| 1.0 - x),
        Err(SolveError::Decreasing {
            lo: 0.0,
            f_lo: 1.0,
            hi: 2.0,
            f_hi: -1.0
        })
    );
    // A root exactly at an end is inside the bracket.
    assert!(refuse(|x| x).is_ok_and(|x| x.abs() < 1e-17));
}

#[test]
fn newton_out_of_iterations_reports_the_bracket_it_reached() {
    let e = increasing_root(
        cube_minus_two,
        [0.0, 2.0],
        Ends::Refuse,
        Method::newton(|_| 0.0, 1e-12, 3),
    );
    // Three halvings from [0, 2]: [1, 2], [1, 1.5], [1.25, 1.5].
    assert_eq!(
        e,
        Err(SolveError::NoConvergence {
            lo: 1.25,
            hi: 1.5,
            iterations: 3
        })
    );
}

#[test]
fn the_functions_own_error_is_passed_on() {
    let f = |x: f64| if x > 1.5 { Err("too far") } else { Ok(x - 1.0) };
    let bisect = increasing_root(f, [0.0, 1.9], Ends::Refuse, Method::bisection(60));
    assert_eq!(bisect, Err(SolveError::Function("too far")));
}

#[test]
fn illinois_finds_analytic_roots_in_a_few_evaluations() -> Result<(), SolveError<Infallible>> {
    // x^3 = 2, a tanh step (the nets' shape) and a nearly flat end: each root to 1e-12, in
    // far fewer evaluations than the 40 halvings that reach the same width.
    type Case = (fn(f64) -> f64, [f64; 2], f64);
    let cases: [Case; 3] = [
        (|x| x * x * x - 2.0, [0.0, 2.0], 2f64.cbrt()),
        (
            |x| (3.0 * (x - 0.7)).tanh() - 0.25,
            [0.0, 8.0],
            0.7 + 0.25f64.atanh() / 3.0,
        ),
        (|x| x.powi(9) - 1e-3, [0.0, 1.0], 1e-3f64.powf(1.0 / 9.0)),
    ];
    for (f, bracket, root) in cases {
        let n = Cell::new(0);
        let x = increasing_root(
            counted(&n, f),
            bracket,
            Ends::Refuse,
            Method::illinois(1e-12, 100),
        )?;
        assert!((x - root).abs() < 1e-11, "{x} against {root}");
        assert!(n.get() < 30, "{} evaluations for root {root}", n.get());
    }
    // An exact root is returned at once; an end beyond the root is clamped as for the others.
    let method = Method::illinois(1e-12, 100);
    let line = |x: f64| Ok::<f64, Infallible>(x - 1.0);
    assert_eq!(
        increasing_root(line, [0.0, 2.0], Ends::Refuse, method)?,
        1.0
    );
    assert_eq!(
        increasing_root(cube_minus_two, [2.0, 3.0], Ends::Clamp, method)?,
        2.0
    );
    // Out of evaluations: the bracket it reached.
    let err = increasing_root(
        cube_minus_two,
        [0.0, 2.0],
        Ends::Refuse,
        Method::illinois(1e-300, 3),
    )
    .unwrap_err();
    assert!(
        matches!(err, SolveError::NoConvergence { iterations: 3, .. }),
        "{err:?}"
    );
    Ok(())
}
