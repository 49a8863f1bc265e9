//! The operational-space tracker's step allocates nothing: a counting global allocator
//! around 2000 steps of the tracker on the torque-driven Panda along a moving state, and
//! around the pushed plant's dynamics.

mod common;
mod counting_alloc;

use pathfollow::control::osc::{OperationalSpaceTracker, OscSettings};
use pathfollow::sim::{Controller, Measurement};
use pathfollow::system::urdf::{ShippedUrdf, UrdfOptions, load_urdf_str};
use pathfollow::system::{DynamicalSystem, Plant, PushSettings, Pushed};

#[test]
fn the_tracker_step_and_the_pushed_plant_do_not_allocate() {
    let panda = common::scenario("Panda");
    let path = common::path3(&panda);
    let x0 = common::sim(&panda).x0.clone();
    let arm = load_urdf_str(
        ShippedUrdf::Panda.text(),
        &UrdfOptions {
            output_link: Some("panda_hand_tcp".into()),
            locked: vec![
                ("panda_finger_joint1".into(), 0.02),
                ("panda_finger_joint2".into(), 0.02),
            ],
            ..Default::default()
        },
    )
    .expect("the torque Panda");
    // States around the start, moving, prepared before counting.
    let states: Vec<[f64; 14]> = (0..2000)
        .map(|i| {
            let w = 0.01 * i as f64;
            let mut x = [0.0; 14];
            for j in 0..7 {
                x[j] = x0[j] + 0.05 * (w + j as f64).sin();
                x[7 + j] = 0.2 * (1.3 * w + j as f64).cos();
            }
            x
        })
        .collect();
    let settings = OscSettings::critically_damped(20.0, 5.0, 0.1, 1.0);
    let mut tracker = OperationalSpaceTracker::new(arm.model.clone(), path, &settings).expect("tracker");
    let mut meas = Measurement::zeros(7);
    let mut u = [0.0; 7];
    let mut report = vec![0.0; tracker.channels().len()];
    let allocations = counting_alloc::allocations_in_steps(&states, |t, x| {
        meas.q.as_mut_slice().copy_from_slice(&x[..7]);
        meas.qdot.as_mut_slice().copy_from_slice(&x[7..]);
        tracker.step(t, &meas, &mut u).expect("step");
        tracker.report(&mut report);
        u[0] + report[0]
    });
    assert_eq!(allocations, 0, "allocations in 2000 tracker steps");

    // The pushed plant: every evaluation inside the push (J(q)ᵀF) and outside it.
    let push = PushSettings {
        force: vec![0.0, 20.0, 0.0],
        start: 0.5,
        duration: 0.2,
    };
    let plant = Pushed::new(Plant::perfect(arm.model), push).expect("pushed");
    let mut ws = plant.workspace();
    let mut x = vec![0.0; 15];
    let mut xdot = vec![0.0; 15];
    let allocations = counting_alloc::allocations_in_steps(&states, |t, s| {
        x[..14].copy_from_slice(s);
        // t = 0.02 i sweeps through the push window [0.5, 0.7).
        x[14] = t;
        plant
            .dynamics(&mut ws, &x, &[1.0; 7], &mut xdot)
            .expect("dynamics");
        xdot[7]
    });
    assert_eq!(allocations, 0, "allocations in 2000 pushed-plant evaluations");
}
