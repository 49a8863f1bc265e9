//! `Panda-glue` and `UR5-glue` (issue 17): a torque-driven arm's tool frame on the figure-eight bead
//! over the cylinder (±20 % inertia error, friction and a torque lag the model lacks).
//! From the plant's time series: the steady cross-track RMS within 0.05 mm; the tool axis
//! within 1 mrad RMS of the commanded axis after convergence (`measures.orientation_error`)
//! and, at every step after convergence, within 5 mrad of the cylinder's exact inward
//! normal at the nearest path point (which includes the keyframes' interpolation); no
//! joint-limit violation; torques within the URDF's efforts; the spin about the nozzle
//! left free. The same for the UR5 (six joints, one redundant: the spin).

mod common;

use nalgebra::Vector3;
use pathfollow::path::Curve;
use pathfollow::path::Vector;
use pathfollow::path::file::PathByDimension;
use pathfollow::path::projection::global_search;
use pathfollow::path::so3::exp;
use pathfollow::scenario::built::SimPath;
use pathfollow::system::MechanicalModel;

/// The cylinder's axis: the line y = 0, z = 0.20 (scripts/glue_path.py).
const AXIS_HEIGHT: f64 = 0.20;

#[test]
fn panda_glue_holds_the_bead_and_the_nozzle_axis() {
    holds_the_bead("Panda-glue");
}

/// The UR5 on the same bead: six joints, five held components.
#[test]
fn ur5_glue_holds_the_bead_and_the_tool_axis() {
    holds_the_bead("UR5-glue");
}

fn holds_the_bead(name: &str) {
    let s = common::scenario(name);
    let sim = common::sim(&s);
    let SimPath::Frame(loaded) = &sim.path else {
        panic!("a framed path")
    };
    let PathByDimension::P3(path) = &loaded.path else {
        panic!("a path in R³")
    };
    let limits = common::urdf(&s).model.limits().clone();
    let o =
        pathfollow::experiment::run(&s, Default::default()).unwrap_or_else(|e| panic!("{name} runs: {e}"));
    let m = o.measures.as_ref().expect("measures");
    let orientation = m.orientation_error.expect("the orientation error is measured");
    let log = &o.log;
    // Against the cylinder's exact normal at the nearest path point.
    let mut worst_normal = 0.0_f64;
    let mut worst_effort = 0.0_f64;
    let (mut spin_min, mut spin_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let spin = log.channel("xi1_5").expect("the free rotation is logged");
    for (k, &a) in spin.iter().enumerate() {
        for (i, u) in log.input(k).iter().enumerate() {
            worst_effort = worst_effort.max(u.abs() / limits.u_max[i]);
        }
        if log.time[k] < m.settle_time {
            continue;
        }
        let y = log.output(k);
        let p = Vector::<3>::new(y[0], y[1], y[2]);
        let near = global_search(path.curve(), &p, 64);
        let mut d = [Vector::<3>::zeros(); 1];
        path.curve().eval(near.segment, near.lambda, &mut d);
        let inward = -Vector3::new(0.0, d[0][1], d[0][2] - AXIS_HEIGHT).normalize();
        let tool_axis = exp(&Vector3::new(y[3], y[4], y[5])).column(2).into_owned();
        worst_normal = worst_normal.max(tool_axis.cross(&inward).norm().atan2(tool_axis.dot(&inward)));
        spin_min = spin_min.min(a);
        spin_max = spin_max.max(a);
    }
    println!(
        "{name}: cross-track RMS after {} s = {:.4} mm (max {:.4} mm); tool axis vs commanded RMS {:.4} mrad \
         (max {:.4}); vs the cylinder's normal, max {:.4} mrad; largest |τ|/effort {:.3}; the free spin ranged \
         over [{:.3}, {:.3}] rad; joint-limit steps {}",
        m.settle_time,
        1e3 * m.cross_track.rms_after,
        1e3 * m.cross_track.max_after,
        1e3 * orientation.rms_after,
        1e3 * orientation.max_after,
        1e3 * worst_normal,
        worst_effort,
        spin_min,
        spin_max,
        m.joint_limit_violations
    );
    assert!(
        m.cross_track.rms_after <= 0.05e-3,
        "steady cross-track RMS {} m",
        m.cross_track.rms_after
    );
    assert!(
        orientation.rms_after <= 1e-3,
        "tool axis RMS {} rad from the commanded one",
        orientation.rms_after
    );
    assert!(
        worst_normal <= 5e-3,
        "the tool axis {worst_normal} rad from the cylinder's normal"
    );
    assert_eq!(m.joint_limit_violations, 0);
    assert!(
        worst_effort <= 1.0,
        "a torque above its effort limit ({worst_effort})"
    );
    assert!(m.laps > 0.5, "it must go on along the bead ({} laps)", m.laps);
}
