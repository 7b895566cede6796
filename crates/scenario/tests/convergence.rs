//! The multibody run converges in the physics step: halving it changes the trajectory by less
//! than the bounds (0.1 deg everywhere, 0.5 % peak pressure, time to 95 % within one
//! control period). The final angle alone would prove nothing: integral action pins it.
#![allow(clippy::unwrap_used)]

use softleg_scenario::Scenario;
use softleg_units::Positive;

#[test]
fn halving_the_physics_step_changes_the_squat_to_stand_by_less_than_the_bounds() {
    let run = |dt: f64| {
        let mut s = Scenario::shipped("squat_to_stand_pid_45kg").unwrap();
        s.edit(|f| f.physics.dt_s = Positive::new(dt).unwrap())
            .unwrap();
        s.run().unwrap()
    };
    let (coarse, fine) = (run(0.002), run(0.001));
    assert_eq!(coarse.series.rows().len(), fine.series.rows().len());
    for joint in ["knee", "ankle"] {
        let col = format!("{joint}_angle_deg");
        let (a, b) = (
            coarse.series.column(&col).unwrap(),
            fine.series.column(&col).unwrap(),
        );
        let worst = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        println!("{joint}: largest angle difference {worst:.4} deg");
        assert!(worst < 0.1, "{joint}: {worst} deg");
        let (ca, fa) = (
            &coarse.summary.actuators[joint],
            &fine.summary.actuators[joint],
        );
        let dp = (ca.peak_pressure_kpa - fa.peak_pressure_kpa).abs() / fa.peak_pressure_kpa;
        println!(
            "{joint}: peak pressure {:.3} vs {:.3} kPa",
            ca.peak_pressure_kpa, fa.peak_pressure_kpa
        );
        assert!(
            dp < 0.005,
            "{joint}: peak pressure differs by {:.3} %",
            dp * 100.0
        );
        let (t1, t2) = (ca.time_to_95_s.unwrap(), fa.time_to_95_s.unwrap());
        assert!((t1 - t2).abs() < 0.05, "{joint}: time to 95 % {t1} vs {t2}");
    }
    assert!(coarse.summary.completed && fine.summary.completed);
}
