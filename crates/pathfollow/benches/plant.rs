//! Plant benchmarks: one derivative evaluation of the CPM-like arm (model and plant with
//! every effect), one output split, and 60 s of simulation under a fixed input with RK4
//! at 1 ms substeps (and with the adaptive integrator for comparison).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pathfollow::sim::{ConstantInput, IntegratorConfig, SensorConfig, SimConfig, Simulator};
use pathfollow::system::uncertainty::{Plant, PlantEffects};
use pathfollow::system::{ControlAffineSystem, CpmArm, CpmOutput, DynamicalSystem, EulerLagrange};

fn derivative(c: &mut Criterion) {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let q = arm.params().home();
    let x: Vec<f64> = q.iter().copied().chain([0.1, -0.2, 0.3, -0.4]).collect();
    let u = [10.0, -5.0, 3.0, 1.0];
    let sys = EulerLagrange::new(arm.clone());
    let mut ws = sys.workspace();
    let mut xdot = vec![0.0; 8];
    c.bench_function("cpm derivative (model)", |b| {
        b.iter(|| {
            sys.dynamics(&mut ws, black_box(&x), black_box(&u), &mut xdot)
                .unwrap()
        })
    });
    let mut split = sys.new_split();
    c.bench_function("cpm output split", |b| {
        b.iter(|| sys.output_split(&mut ws, black_box(&x), &mut split).unwrap())
    });
    let mut effects = PlantEffects::none(4, 4);
    effects.coulomb = vec![1.0; 4];
    effects.viscous = vec![0.5; 4];
    effects.deadband = vec![1.0; 4];
    effects.lag = Some(vec![0.01; 4]);
    let plant = Plant::new(arm, effects).unwrap();
    let xp = plant.initial_state(&q, &[0.1, -0.2, 0.3, -0.4]).unwrap();
    let mut pws = plant.workspace();
    let mut pdot = vec![0.0; plant.state_dim()];
    c.bench_function("cpm derivative (plant, all effects)", |b| {
        b.iter(|| {
            plant
                .dynamics(&mut pws, black_box(xp.as_slice()), black_box(&u), &mut pdot)
                .unwrap()
        })
    });
}

fn simulate(c: &mut Criterion) {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let q = arm.params().home();
    let x0: Vec<f64> = q.iter().copied().chain([0.0; 4]).collect();
    let mut group = c.benchmark_group("cpm 60 s fixed input");
    group.sample_size(10);
    for (name, integrator) in [
        ("rk4 1 ms", IntegratorConfig::Rk4 { max_step: 1e-3 }),
        (
            "dopri5 1e-8",
            IntegratorConfig::DormandPrince {
                rtol: 1e-8,
                atol: 1e-8,
                max_step: 0.02,
            },
        ),
    ] {
        let mut sim = Simulator::new(
            EulerLagrange::new(arm.clone()),
            SensorConfig::exact(4),
            SimConfig {
                integrator,
                ..SimConfig::default()
            },
        )
        .unwrap();
        let mut u = ConstantInput {
            u: vec![5.0, 10.0, -8.0, 4.0],
        };
        group.bench_function(name, |b| {
            b.iter(|| sim.run(&mut u, black_box(&x0), 60.0).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, derivative, simulate);
criterion_main!(benches);
