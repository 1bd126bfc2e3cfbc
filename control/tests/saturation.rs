//! Bringing commands inside the rotor limits: the paper's per-rotor clipping and the
//! moment-first projection, against their definitions on a grid of commands.

use quadload_control::schedule::{Saturation, TrackerSettings};
use quadload_physics::Input;

fn settings(saturation: Saturation) -> TrackerSettings {
    TrackerSettings {
        f_min: 0.5,
        f_max: 3.5,
        saturation,
        ..TrackerSettings::default()
    }
}

fn grid() -> impl Iterator<Item = Input> {
    (0..41).flat_map(|a| {
        (0..41).map(move |b| Input::new(-2.0 + 0.2 * a as f64, -2.0 + 0.2 * b as f64))
    })
}

#[test]
fn moment_first_keeps_the_thrust_difference_whenever_the_limits_allow_it() {
    let s = settings(Saturation::KeepMoment);
    let span = s.f_max - s.f_min;
    for u in grid() {
        let v = s.saturate(u);
        assert!(
            v.iter().all(|f| (s.f_min..=s.f_max).contains(f)),
            "{u:?} -> {v:?} outside the limits"
        );
        let (want, got) = (u[1] - u[0], v[1] - v[0]);
        let kept = want.clamp(-span, span);
        assert!(
            (got - kept).abs() < 1e-12,
            "{u:?} -> {v:?}: difference {got}, expected {kept}"
        );
        // The collective thrust is the closest one to the command's that this difference
        // leaves.
        let lo = 2.0 * s.f_min + kept.abs();
        let hi = 2.0 * s.f_max - kept.abs();
        let sum = (u[0] + u[1]).clamp(lo, hi);
        assert!((v[0] + v[1] - sum).abs() < 1e-12, "{u:?} -> {v:?}");
        if u.iter().all(|f| (s.f_min..=s.f_max).contains(f)) {
            assert_eq!(u, v, "a command inside the limits is unchanged");
        }
    }
}

#[test]
fn per_rotor_clipping_loses_the_moment_when_both_rotors_saturate() {
    let paper = settings(Saturation::PerRotor);
    let ours = settings(Saturation::KeepMoment);
    // Both rotors above F_max, rotor 2 more: a pitching moment is asked for.
    let u = Input::new(4.0, 5.0);
    let clipped = paper.saturate(u);
    assert_eq!(clipped, Input::new(3.5, 3.5), "the paper's clipping");
    assert_eq!(clipped[1] - clipped[0], 0.0, "no moment left");
    let kept = ours.saturate(u);
    assert!((kept[1] - kept[0] - 1.0).abs() < 1e-12, "{kept:?}");
    assert_eq!(kept, Input::new(2.5, 3.5));
    for u in grid() {
        let v = paper.saturate(u);
        assert_eq!(v, u.map(|f| f.clamp(paper.f_min, paper.f_max)));
    }
}
