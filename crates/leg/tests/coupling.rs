//! The paper's ankle-knee coupling (Eq. 25) as one rule: which joint follows, from the names;
//! the follower's angle; its rate, against the angle's own slope.

use softleg_leg::ThetaMap;
use softleg_leg::paper::Coupling;

#[test]
fn the_names_decide_who_follows() {
    assert_eq!(
        Coupling::between("ankle", "knee"),
        Some(Coupling::AnkleFollowsKnee)
    );
    assert_eq!(
        Coupling::between("knee", "ankle"),
        Some(Coupling::KneeFollowsAnkle)
    );
    for (follower, leader) in [("knee", "knee"), ("hip", "knee"), ("ankle", "hip")] {
        assert_eq!(Coupling::between(follower, leader), None);
    }
    assert_eq!(Coupling::AnkleFollowsKnee.leader_map(), ThetaMap::KNEE);
    assert_eq!(Coupling::AnkleFollowsKnee.follower_map(), ThetaMap::ANKLE);
    assert_eq!(Coupling::KneeFollowsAnkle.leader_map(), ThetaMap::ANKLE);
    assert_eq!(Coupling::KneeFollowsAnkle.follower_map(), ThetaMap::KNEE);
}

#[test]
fn eq_25_either_way() {
    // beta = 0.188 (alpha - 40) + 60: the deepest squat (40, 60), straight (180, 86.32).
    for (alpha, beta) in [(40.0, 60.0), (180.0, 86.32)] {
        let ankle = Coupling::AnkleFollowsKnee.follower_deg(alpha);
        let knee = Coupling::KneeFollowsAnkle.follower_deg(beta);
        assert!(
            (ankle - beta).abs() < 1e-12,
            "ankle {ankle} at knee {alpha}"
        );
        assert!((knee - alpha).abs() < 1e-12, "knee {knee} at ankle {beta}");
        let rad = Coupling::AnkleFollowsKnee.follower_rad(f64::to_radians(alpha));
        assert!((rad.to_degrees() - beta).abs() < 1e-12);
    }
}

#[test]
fn the_rate_is_the_slope_of_the_angle() {
    let h = 1e-4;
    for (coupling, at) in [
        (Coupling::AnkleFollowsKnee, 100.0),
        (Coupling::KneeFollowsAnkle, 70.0),
    ] {
        let slope = (coupling.follower_deg(at + h) - coupling.follower_deg(at - h)) / (2.0 * h);
        let rate = coupling.follower_rate(1.0);
        assert!(
            (rate - slope).abs() < 1e-6 * slope.abs(),
            "{coupling:?}: rate {rate} against slope {slope}"
        );
    }
}
