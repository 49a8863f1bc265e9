//! URDF-arm benchmarks: M(q) + bias C(q,q̇)q̇ + G(q) + point Jacobian J(q) + J̇q̇ of the
//! Panda (fingers locked) at the configurations of `tests/data/pinocchio_panda.json`, the
//! same ones `bench/pinocchio/bench.cpp` times with Pinocchio's C++ library
//! (`scripts/bench_vs_pinocchio.sh` runs both and prints the ratio). One iteration
//! evaluates every configuration of the file; the time per configuration is the
//! reported time divided by their number (printed first).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::DVector;
use pathfollow::system::rigid::spatial::Vec3;
use pathfollow::system::urdf::{UrdfOptions, load_urdf_file};
use pathfollow::system::{DynamicsTerms, KinematicsTerms, MechanicalModel};
use serde_json::Value;

/// (q, q̇) pairs.
type Configurations = Vec<(Vec<f64>, Vec<f64>)>;

fn configurations() -> (pathfollow::system::urdf::UrdfArm, Configurations) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("tests/data/pinocchio_panda.json")).expect("reference data");
    let reference: Value = serde_json::from_str(&text).expect("JSON");
    let nums = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let offset = nums(&reference["offset"]);
    let options = UrdfOptions {
        output_link: Some(reference["output_link"].as_str().unwrap().to_string()),
        offset: Vec3::new(offset[0], offset[1], offset[2]),
        locked: reference["locked"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, v)| (k.clone(), v.as_f64().unwrap()))
            .collect(),
        ..UrdfOptions::default()
    };
    let arm = load_urdf_file(root.join("../../robots/panda.urdf"), &options).expect("Panda loads");
    let names: Vec<&str> = reference["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let perm: Vec<usize> = names.iter().map(|n| arm.joint_index(n).unwrap()).collect();
    let configs = reference["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let (qp, vp) = (nums(&s["q"]), nums(&s["v"]));
            let mut q = vec![0.0; qp.len()];
            let mut v = vec![0.0; vp.len()];
            for k in 0..qp.len() {
                q[perm[k]] = qp[k];
                v[perm[k]] = vp[k];
            }
            (q, v)
        })
        .collect();
    (arm, configs)
}

fn panda(c: &mut Criterion) {
    let (arm, configs) = configurations();
    let model = arm.model;
    let n = model.dof();
    println!("panda configurations per iteration: {}", configs.len());
    let mut ws = model.workspace();
    let mut dynamics = DynamicsTerms::zeros(n, model.input_dim());
    let mut kinematics = KinematicsTerms::zeros(3, n);
    let mut gravity = DVector::zeros(n);
    c.bench_function("panda M+bias+J+Jdqd (all configurations)", |b| {
        b.iter(|| {
            for (q, v) in &configs {
                model
                    .dynamics_terms(&mut ws, black_box(q), black_box(v), &mut dynamics)
                    .unwrap();
                model
                    .kinematics_terms(&mut ws, black_box(q), black_box(v), &mut kinematics)
                    .unwrap();
            }
            black_box((&dynamics.mass, &kinematics.jdot_qdot));
        })
    });
    c.bench_function("panda gravity (all configurations)", |b| {
        b.iter(|| {
            for (q, _) in &configs {
                model.gravity(&mut ws, black_box(q), &mut gravity).unwrap();
            }
            black_box(&gravity);
        })
    });
}

criterion_group!(benches, panda);
criterion_main!(benches);
