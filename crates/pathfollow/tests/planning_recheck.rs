//! The re-check of a smoothed profile (`pathfollow::planning::recheck`, issue 18): on a
//! two-joint path whose q'' changes within the smoothing window, the plain smoothed
//! profile uses more than an acceleration limit allows; the re-checked one is within
//! every limit at every grid point, never faster than the plain one, and the per-point
//! limit scale is validated.

use pathfollow::planning::{Ends, JointPath, Limits, PlanError, plan, row_use, smoothed_within_limits};

/// q = (s + 0.3 sin 4s, 0.02 cos 5s) over s ∈ [0, 2] on a uniform grid: joint 1's q'
/// swings between 0.2 and 2.2 along the path, so the acceleration row that binds changes
/// within a smoothing window; joint 2's velocity caps the speed where its q' peaks.
fn wavy(points: usize) -> JointPath {
    let length = 2.0;
    let s: Vec<f64> = (0..points)
        .map(|i| length * i as f64 / (points - 1) as f64)
        .collect();
    let q: Vec<[f64; 2]> = s
        .iter()
        .map(|&s| [s + 0.3 * (4.0 * s).sin(), 0.02 * (5.0 * s).cos()])
        .collect();
    JointPath::from_positions(&s, &q).expect("a joint path")
}

#[test]
fn the_rechecked_profile_is_within_the_limits_where_the_plain_one_is_not() {
    let path = wavy(801);
    let limits = Limits::new(vec![2.0, 0.05], vec![3.0, 3.0]);
    let width = 0.05;
    let plain = plan(&path, &limits, &[], Ends::Rest)
        .expect("a plan")
        .smoothed(width);
    let plain_use = row_use(&path, &limits, &[], &plain)
        .into_iter()
        .fold(0.0, f64::max);
    let checked = smoothed_within_limits(&path, &limits, &[], Ends::Rest, width, 12).expect("re-checked");
    let used = row_use(&path, &limits, &[], &checked.profile);
    let worst = used.iter().copied().fold(0.0, f64::max);
    println!(
        "plain smoothed: largest row use {plain_use:.4}, time {:.4} s; re-checked in {} plans: {worst:.6}, \
         time {:.4} s; time-optimal {:.4} s",
        plain.traversal_time(),
        checked.plans,
        checked.profile.traversal_time(),
        checked.optimal.traversal_time()
    );
    assert!(
        plain_use > 1.01,
        "the plain smoothing stays within the limits here ({plain_use})"
    );
    assert!(
        worst <= 1.0 + pathfollow::planning::recheck::RECHECK_TOLERANCE,
        "{worst}"
    );
    assert!((worst - checked.worst).abs() < 1e-12);
    assert!(checked.plans > 1 && checked.plans < 12, "{} plans", checked.plans);
    // Never faster than the plain smoothed profile, which is never faster than the plan.
    for (a, b) in checked
        .profile
        .squared_speeds()
        .iter()
        .zip(plain.squared_speeds())
    {
        assert!(*a <= b * (1.0 + 1e-12), "{a} above {b}");
    }
    assert!(checked.profile.traversal_time() >= plain.traversal_time());
    // Velocity limits, by construction of both: |q'| v ≤ v_j.
    for (i, x) in checked.profile.squared_speeds().iter().enumerate() {
        for (d, v) in path.dq(i).iter().zip(&limits.velocity) {
            assert!(d.abs() * x.max(0.0).sqrt() <= v * (1.0 + 1e-9));
        }
    }
    // One plan when nothing is smoothed.
    let none = smoothed_within_limits(&path, &limits, &[], Ends::Rest, 0.0, 12).expect("unsmoothed");
    assert_eq!(none.plans, 1);
}

#[test]
fn a_limit_scale_must_have_one_factor_in_0_1_per_grid_point() {
    let path = wavy(101);
    let mut limits = Limits::new(vec![2.0, 2.0], vec![3.0, 3.0]);
    limits.limit_scale = Some(vec![1.0; 100]);
    assert!(matches!(
        plan(&path, &limits, &[], Ends::Rest),
        Err(PlanError::DimensionMismatch {
            expected: 101,
            found: 100,
            ..
        })
    ));
    let mut scale = vec![1.0; 101];
    scale[7] = 1.5;
    limits.limit_scale = Some(scale);
    let e = plan(&path, &limits, &[], Ends::Rest).expect_err("1.5 is no scale");
    assert!(e.to_string().contains("(0, 1]"), "{e}");
    // A uniform scale of 1/4 is the limits divided by 4: the time-optimal time doubles
    // where the accelerations bind and never shrinks.
    limits.limit_scale = Some(vec![0.25; 101]);
    let quarter = plan(&path, &limits, &[], Ends::Rest).expect("a plan");
    let full = plan(
        &path,
        &Limits::new(vec![2.0, 2.0], vec![3.0, 3.0]),
        &[],
        Ends::Rest,
    )
    .expect("a plan");
    let slower = Limits::new(vec![2.0, 2.0], vec![0.75, 0.75]);
    let reference = plan(&path, &slower, &[], Ends::Rest).expect("a plan");
    assert!(
        (quarter.traversal_time() - reference.traversal_time()).abs() <= 1e-12 * reference.traversal_time()
    );
    assert!(quarter.traversal_time() > full.traversal_time());
}
