//! S2 (thesis Figure 3.3): from the same large initial error on the same plant (S1's model
//! error, the thesis's measurement chain at 20 ms), trajectory tracking (independent-joint
//! PID on inverse-kinematics references, λ̇ = η2_ref/r) cuts across the circle while the
//! robust path follower approaches it without moving away. Figures print under
//! `--nocapture`. Also: the baseline's reference is consistent and its step allocates
//! nothing.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use nalgebra::DVector;
use pathfollow::control::baseline::{CpmPathReference, JointReference, PidSettings, TrajectoryPid};
use pathfollow::path::any::AnyCurve;
use pathfollow::path::file::PathByDimension;
use pathfollow::sim::metrics::{Measures, Stats, cross_track_distances};
use pathfollow::sim::{Controller, Measurement};
use pathfollow::system::{CpmArm, CpmOutput, MechanicalModel};

/// Counts allocations of the thread that asked, so that tests running in parallel do
/// not pollute the count.
struct Counting;
thread_local! {
    static ACTIVE: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ACTIVE.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

mod common;

/// The S2 circle in R⁴ (wrist position and ψ), from the S2 file.
fn circle() -> AnyCurve<4> {
    let s = common::scenario("S2");
    match &common::sim(&s).path.loaded().expect("circle").path {
        PathByDimension::P4(p) => p.curve().clone(),
        _ => panic!("S2's path is in R⁴"),
    }
}

/// A run of S2 or S2-pid: the measures, the wrist position's cross-track error and the
/// distance to the circle at every step.
struct S2Run {
    measures: Measures,
    position_cross_track: Stats,
    distance: Vec<f64>,
}

impl S2Run {
    fn initial_distance(&self) -> f64 {
        self.distance[0]
    }
    fn max_distance(&self) -> f64 {
        self.distance.iter().copied().fold(0.0, f64::max)
    }
}

fn run(name: &str) -> S2Run {
    let o = pathfollow::experiment::run(&common::scenario(name), Default::default()).expect(name);
    S2Run {
        distance: cross_track_distances::<4, _>(&o.log, &circle()),
        measures: o.measures.expect("measures"),
        position_cross_track: o.extras.position_cross_track.expect("wrist position"),
    }
}

fn report(name: &str, r: &S2Run) {
    let m = &r.measures;
    println!(
        "S2 {name}: distance at start {:.1} mm, max {:.1} mm (growth {:+.1} mm); steady RMS after {} s \
         {:.2} mm (R^4), {:.2} mm (wrist position); saturated {:.1} %; joint-limit steps {}",
        r.initial_distance() * 1e3,
        r.max_distance() * 1e3,
        (r.max_distance() - r.initial_distance()) * 1e3,
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        r.position_cross_track.rms_after * 1e3,
        m.saturated_fraction * 100.0,
        m.joint_limit_violations,
    );
}

#[test]
fn trajectory_tracking_cuts_across_while_path_following_does_not() {
    let pf = run("S2");
    let tt = run("S2-pid");
    report("path following (robust)", &pf);
    report("trajectory tracking (PID)", &tt);
    let d0 = pf.initial_distance();
    assert!(d0 > 0.04, "the start must be several cm off the circle: {d0} m");
    assert!(
        (tt.initial_distance() - d0).abs() < 1e-12,
        "both runs start at the same state"
    );
    // Trajectory tracking moves away from the circle before it converges.
    assert!(
        tt.max_distance() > d0 + 0.01,
        "trajectory tracking should cut across: max {:.4} m from {d0:.4} m",
        tt.max_distance()
    );
    // Path following never moves away by more than 1 mm.
    assert!(
        pf.max_distance() <= d0 + 1e-3,
        "path following moved away: max {:.4} m from {d0:.4} m",
        pf.max_distance()
    );
    // Both settle onto the circle (the steady window starts at 6 s).
    for (name, r) in [("PF", &pf), ("TT", &tt)] {
        let rms = r.measures.cross_track.rms_after;
        assert!(rms < 0.02, "{name} does not settle: steady RMS {rms} m");
        assert_eq!(r.measures.joint_limit_violations, 0, "{name}");
    }
    // Path following does not chatter: second-difference RMS of every input after
    // convergence below 0.5 % duty (the former gains K = (1, 100), ρ/μ = 12000: up to 10 %).
    let chatter = &pf.measures.input_chatter_after;
    println!("S2 path following: input chatter after convergence {chatter:.3?} % duty");
    assert!(
        chatter.iter().all(|c| *c < 0.5),
        "inputs chatter: {chatter:?} % duty"
    );
}

fn reference() -> CpmPathReference<AnyCurve<4>> {
    let arm = CpmArm::representative(CpmOutput::WristPose);
    CpmPathReference::new(arm, circle(), 0.3, 1.0, true).expect("reference")
}

#[test]
fn the_reference_velocity_is_the_derivative_of_the_reference() {
    let mut r = reference();
    let (mut q, mut qd) = ([0.0; 4], [0.0; 4]);
    let (mut qp, mut qm) = ([0.0; 4], [0.0; 4]);
    let h = 1e-5;
    for t in [0.0, 0.7, 2.1, 4.4] {
        r.at(t + h, &mut qp, &mut [0.0; 4]).expect("reference");
        r.at(t - h, &mut qm, &mut [0.0; 4]).expect("reference");
        r.at(t, &mut q, &mut qd).expect("reference");
        for i in 0..4 {
            let fd = (qp[i] - qm[i]) / (2.0 * h);
            assert!(
                (fd - qd[i]).abs() < 1e-6,
                "t = {t}, joint {i}: J⁻¹σ' = {} vs {fd}",
                qd[i]
            );
        }
        // x_c^ref is on the circle: h(q_ref) = σ(λ(t)).
        let (y, _) = r.output();
        let y = y.to_vec();
        let arm = CpmArm::representative(CpmOutput::WristPose);
        let mut ws = arm.workspace();
        let mut kin = pathfollow::system::KinematicsTerms::zeros(4, 4);
        arm.kinematics_terms(&mut ws, &q, &[0.0; 4], &mut kin)
            .expect("kinematics");
        for (h, s) in kin.y.iter().zip(&y) {
            assert!((h - s).abs() < 1e-9, "h(q_ref) = {h} ≠ σ = {s} at t = {t}");
        }
    }
}

#[test]
fn the_baseline_step_does_not_allocate() {
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let q0 = [1.5, 0.6, -1.6, 1.0];
    let limits = arm.limits().clone();
    let mut pid = TrajectoryPid::new(
        &PidSettings::cpm(&arm, &q0),
        reference(),
        &limits.u_min,
        &limits.u_max,
    )
    .expect("pid");
    let mut meas = Measurement {
        t: 0.0,
        q: DVector::from_column_slice(&q0),
        qdot: DVector::zeros(4),
    };
    let mut u = [0.0; 4];
    let mut out = vec![0.0; pid.channels().len()];
    pid.step(0.0, &meas, &mut u).expect("first step");
    ACTIVE.with(|a| a.set(true));
    for k in 1..500 {
        let t = k as f64 * 0.02;
        meas.t = t;
        meas.q[0] += 1e-3;
        pid.step(t, &meas, &mut u).expect("step");
        pid.report(&mut out);
    }
    ACTIVE.with(|a| a.set(false));
    assert_eq!(COUNT.with(Cell::get), 0, "the PID step allocated");
    assert!(u.iter().all(|x| x.is_finite()));
}
