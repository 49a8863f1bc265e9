//! The pieces the speed plan adds (issue 18): the sampled joint path the controller
//! holds (quintic Hermite on the grid: the cubic spline it was built from, C², its
//! derivatives those of its values), the smoothed profile (never faster than the
//! time-optimal one, s̈ continuous), and M·w from the kinetic terms' factor.

use pathfollow::control::joint_reference::JointPathReference;
use pathfollow::planning::{Ends, JointPath, Limits, SampledJointPath, plan};
use pathfollow::system::KineticTerms;

fn sampled(points: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let length = 1.3;
    let s: Vec<f64> = (0..points)
        .map(|i| length * i as f64 / (points - 1) as f64)
        .collect();
    let q = s
        .iter()
        .map(|&x| {
            vec![
                0.4 * (3.0 * x).sin() + 0.1 * x,
                0.3 * (5.0 * x + 1.0).cos(),
                0.2 * x * x,
            ]
        })
        .collect();
    (s, q)
}

#[test]
fn the_sampled_joint_path_is_the_cubic_spline_and_its_derivatives() {
    let (s, q) = sampled(201);
    let path = JointPath::from_positions(&s, &q).expect("joint path");
    let held = SampledJointPath::new(&q, &path, false).expect("sampled");
    let (mut a, mut da, mut dda) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    // At the grid points: the samples and the spline's derivatives.
    for (i, &si) in s.iter().enumerate().step_by(7) {
        held.at(si, &mut a, &mut da, &mut dda);
        for j in 0..3 {
            assert!((a[j] - q[i][j]).abs() < 1e-12, "q at grid point {i}");
            assert!((da[j] - path.dq(i)[j]).abs() < 1e-9, "q' at grid point {i}");
            assert!((dda[j] - path.ddq(i)[j]).abs() < 1e-7, "q'' at grid point {i}");
        }
    }
    // Between them: the derivatives are those of the values (central differences).
    let h = 1e-5;
    let mut worst: f64 = 0.0;
    // At the segments' middles (across a grid point the cubic's third derivative jumps,
    // which a central difference of q'' sees).
    let step = s[1] - s[0];
    for k in 0..50 {
        let x = (4 * k) as f64 * step + 0.5 * step;
        let (mut p, mut m) = ([0.0; 3], [0.0; 3]);
        let (mut dp, mut dm, mut ddp, mut ddm) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
        held.at(x, &mut a, &mut da, &mut dda);
        held.at(x + h, &mut p, &mut dp, &mut ddp);
        held.at(x - h, &mut m, &mut dm, &mut ddm);
        for j in 0..3 {
            worst = worst.max(((p[j] - m[j]) / (2.0 * h) - da[j]).abs());
            worst = worst.max(((dp[j] - dm[j]) / (2.0 * h) - dda[j]).abs());
        }
    }
    println!("sampled joint path: worst finite-difference mismatch {worst:.2e}");
    assert!(
        worst < 1e-6,
        "derivatives off their finite differences by {worst:e}"
    );
}

#[test]
fn a_closed_sampled_path_wraps() {
    let points = 101;
    let length = 2.0;
    let s: Vec<f64> = (0..points)
        .map(|i| length * i as f64 / (points - 1) as f64)
        .collect();
    let w = std::f64::consts::TAU / length;
    let q: Vec<Vec<f64>> = s.iter().map(|&x| vec![(w * x).sin(), (w * x).cos()]).collect();
    let path = JointPath::from_positions_periodic(&s, &q).expect("periodic");
    let held = SampledJointPath::new(&q, &path, true).expect("sampled");
    let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
    let (mut da, mut db, mut dda, mut ddb) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    held.at(0.37, &mut a, &mut da, &mut dda);
    held.at(0.37 + 3.0 * length, &mut b, &mut db, &mut ddb);
    for j in 0..2 {
        assert!(
            (a[j] - b[j]).abs() < 1e-12 && (da[j] - db[j]).abs() < 1e-10 && (dda[j] - ddb[j]).abs() < 1e-8
        );
    }
    held.at(-0.2, &mut b, &mut db, &mut ddb);
    held.at(length - 0.2, &mut a, &mut da, &mut dda);
    for j in 0..2 {
        assert!((a[j] - b[j]).abs() < 1e-12);
    }
    // The periodic spline of sin and cos: close to them.
    assert!((a[0] - (w * (length - 0.2)).sin()).abs() < 1e-5);
}

#[test]
fn a_non_uniform_grid_or_wrong_rows_are_refused() {
    let (s, q) = sampled(11);
    let path = JointPath::from_positions(&s, &q).expect("joint path");
    assert!(SampledJointPath::new(&q[..10], &path, false).is_err());
    let mut short = q.clone();
    short[3].pop();
    assert!(SampledJointPath::new(&short, &path, false).is_err());
    let mut bent = s.clone();
    bent[4] += 0.01;
    let path = JointPath::from_positions(&bent, &q).expect("joint path");
    let e = SampledJointPath::new(&q, &path, false).expect_err("non-uniform");
    assert!(e.to_string().contains("grid point 4"), "{e}");
}

#[test]
fn the_smoothed_profile_is_never_faster_and_its_acceleration_does_not_jump() {
    let (s, q) = sampled(801);
    let path = JointPath::from_positions(&s, &q).expect("joint path");
    let limits = Limits::new(vec![2.0; 3], vec![6.0; 3]);
    let optimal = plan(&path, &limits, &[], Ends::Rest).expect("plan");
    let smooth = optimal.smoothed(0.02);
    let (x0, x1) = (optimal.squared_speeds(), smooth.squared_speeds());
    for (i, (a, b)) in x0.iter().zip(x1).enumerate() {
        assert!(
            *b <= *a + 1e-12,
            "faster than the optimum at grid point {i}: {b} > {a}"
        );
    }
    let jump = |u: &[f64]| u.windows(2).fold(0.0_f64, |m, w| m.max((w[1] - w[0]).abs()));
    let (j0, j1) = (jump(optimal.accelerations()), jump(smooth.accelerations()));
    println!(
        "time-optimal {:.4} s, smoothed ±20 mm {:.4} s; largest s̈ jump between segments {j0:.3} → {j1:.3} m/s²",
        optimal.traversal_time(),
        smooth.traversal_time()
    );
    assert!(smooth.traversal_time() >= optimal.traversal_time());
    assert!(j1 < 0.2 * j0, "the smoothed s̈ still jumps by {j1} (optimal {j0})");
    assert_eq!(optimal.smoothed(0.0), optimal);
}

#[test]
fn mass_times_is_l_l_transpose_times_w() {
    let mut k = KineticTerms::zeros(3, 3);
    let l = [[2.0, 0.0, 0.0], [0.5, 1.5, 0.0], [-0.3, 0.2, 1.1]];
    for (i, row) in l.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            k.mass_factor[(i, j)] = *v;
        }
    }
    // Garbage above the diagonal is not read.
    k.mass_factor[(0, 2)] = 99.0;
    let w = [0.7, -1.2, 0.4];
    let mut out = [0.0; 3];
    k.mass_times(&w, &mut out);
    for i in 0..3 {
        let mut m_w = 0.0;
        for j in 0..3 {
            let m_ij: f64 = (0..3).map(|c| l[i][c] * l[j][c]).sum();
            m_w += m_ij * w[j];
        }
        assert!((out[i] - m_w).abs() < 1e-12, "row {i}: {} vs {m_w}", out[i]);
    }
}
