//! Building a [`RunRecord`] from the simulator's [`Log`]: the columns of `timeseries.csv`,
//! the path sampled as a polyline, limits per joint and input, and the arm's stick figure
//! per step.

use pathfollow::path::Curve;
use pathfollow::sim::Log;
use pathfollow::system::mobile::MobileSettings;
use pathfollow::system::{ArmModel, Limits, MechanicalModel, OutputComponent, SystemError};

use crate::{BasePose, LimitedChannel, RunRecord, Scene, SceneFrame, TimeSeries};

/// The columns of `timeseries.csv` (the CLI's `timeseries_csv`): `t`, `q{i}`, `qd{i}`,
/// `y{i}`, `u_cmd{i}`, `u{i}` and the controller's channels by their names.
pub fn series_from_log(log: &Log) -> TimeSeries {
    let n = log.len();
    let mut s = TimeSeries::default();
    s.push("t", log.time.clone());
    for i in 0..log.dof {
        s.push(format!("q{i}"), (0..n).map(|k| log.state(k)[i]).collect());
    }
    for i in 0..log.dof {
        s.push(
            format!("qd{i}"),
            (0..n).map(|k| log.state(k)[log.dof + i]).collect(),
        );
    }
    for i in 0..log.output_dim {
        s.push(format!("y{i}"), (0..n).map(|k| log.output(k)[i]).collect());
    }
    for i in 0..log.input_dim {
        s.push(format!("u_cmd{i}"), (0..n).map(|k| log.command(k)[i]).collect());
    }
    for i in 0..log.input_dim {
        s.push(format!("u{i}"), (0..n).map(|k| log.input(k)[i]).collect());
    }
    for (c, name) in log.channels.iter().enumerate() {
        s.push(name.clone(), (0..n).map(|k| log.report(k)[c]).collect());
    }
    s
}

/// The path as a polyline: `per_segment` points per segment at λ = l_k·j/n, plus the end
/// point of an open path; the first three coordinates (a planar path gets z = 0, a P = 4
/// output's angle is dropped). Returns the points and whether the path is closed.
pub fn path_polyline<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    per_segment: usize,
) -> (Vec<[f64; 3]>, bool) {
    let n = per_segment.max(1);
    let to3 = |v: pathfollow::path::Vector<P>| {
        let mut p = [0.0; 3];
        for (a, x) in p.iter_mut().zip(v.iter()) {
            *a = *x;
        }
        p
    };
    let mut out = Vec::with_capacity(curve.segment_count() * n + 1);
    for k in 0..curve.segment_count() {
        let (lo, hi) = curve.domain(k);
        for j in 0..n {
            out.push(to3(curve.point(k, lo + (hi - lo) * j as f64 / n as f64)));
        }
    }
    let closed = curve.is_closed();
    if !closed && curve.segment_count() > 0 {
        let last = curve.segment_count() - 1;
        out.push(to3(curve.point(last, curve.domain(last).1)));
    }
    (out, closed)
}

/// Joint and input channels from [`Limits`]: joint `i` is column `q{i}` labelled
/// `joint_names[i]` (or `q{i+1}`) in `joint_units[i]` (or `rad`); input `i` is `u{i}` in
/// `input_unit`. `preferred` gives (joint, min, max) ranges of the bias (4.18).
pub fn limit_channels(
    limits: &Limits,
    joint_names: &[&str],
    joint_units: &[&str],
    input_unit: &str,
    preferred: &[(usize, f64, f64)],
) -> (Vec<LimitedChannel>, Vec<LimitedChannel>) {
    let joints = (0..limits.q_min.len())
        .map(|i| LimitedChannel {
            column: format!("q{i}"),
            label: joint_names
                .get(i)
                .map_or_else(|| format!("q{}", i + 1), |s| s.to_string()),
            unit: joint_units.get(i).copied().unwrap_or("rad").to_string(),
            min: limits.q_min[i],
            max: limits.q_max[i],
            preferred: preferred.iter().find(|p| p.0 == i).map(|p| (p.1, p.2)),
        })
        .collect();
    let inputs = (0..limits.u_min.len())
        .map(|i| LimitedChannel {
            column: format!("u{i}"),
            label: format!("u{}", i + 1),
            unit: input_unit.to_string(),
            min: limits.u_min[i],
            max: limits.u_max[i],
            preferred: None,
        })
        .collect();
    (joints, inputs)
}

/// The arm's stick figure ([`ArmModel::skeleton`]) at the true q of at most `max_frames`
/// steps of `log`, evenly spaced, first and last included; fixed base.
pub fn arm_scene(model: &ArmModel, log: &Log, max_frames: usize) -> Result<Scene, SystemError> {
    let mut ws = model.workspace();
    // A pose output (p, log R): the tool frame from the plant's own output.
    let pose = matches!(
        model.outputs(),
        [
            OutputComponent::Position { .. },
            OutputComponent::Orientation { .. }
        ]
    );
    let frames = crate::plots::decimate(log.len(), max_frames)
        .into_iter()
        .map(|k| {
            let tool = pose.then(|| {
                let y = log.output(k);
                let r = pathfollow::path::so3::exp(&pathfollow::path::Vector::<3>::new(y[3], y[4], y[5]));
                [0, 1, 2].map(|c| [r[(0, c)], r[(1, c)], r[(2, c)]])
            });
            Ok(SceneFrame {
                t: log.time[k],
                arm: model.joint_points(&mut ws, &log.state(k)[..log.dof])?,
                base: None,
                tool,
            })
        })
        .collect::<Result<Vec<_>, SystemError>>()?;
    Ok(Scene {
        frames,
        footprint: Vec::new(),
    })
}

/// The stick figure of an arm mounted on a mobile base (Chapter 5), in world
/// coordinates, at the base pose (x_b,1, x_b,2, θ): each arm point p (arm base frame) is
/// placed as R(θ)(R(φ) p_xy + p_m) + x_b with z unchanged, the mounting of the output
/// (2.15)/(5.5) (`pathfollow::system::mobile::world_output`).
pub fn mounted_points(settings: &MobileSettings, arm_points: &[[f64; 3]], pose: [f64; 3]) -> Vec<[f64; 3]> {
    let (sp, cp) = settings.mount_yaw.sin_cos();
    let (st, ct) = pose[2].sin_cos();
    arm_points
        .iter()
        .map(|p| {
            let x = cp * p[0] - sp * p[1] + settings.mount_offset[0];
            let y = sp * p[0] + cp * p[1] + settings.mount_offset[1];
            [ct * x - st * y + pose[0], st * x + ct * y + pose[1], p[2]]
        })
        .collect()
}

/// The scene of a mobile-manipulator run: at most `max_frames` steps of `log`, the arm
/// joints q = x[..N] (N = `arm.dof()`) and the base pose x[N..N + 3] (the layout of
/// `pathfollow::system::mobile::MobileLayout`), the arm's stick figure mounted on the
/// base, and the base's `footprint` polygon (body frame, m).
pub fn mobile_scene(
    arm: &ArmModel,
    settings: &MobileSettings,
    log: &Log,
    footprint: Vec<[f64; 2]>,
    max_frames: usize,
) -> Result<Scene, SystemError> {
    let n = arm.dof();
    if log.state_dim < n + 3 {
        return Err(SystemError::DimensionMismatch {
            what: "mobile-manipulator state (arm joints and base pose)",
            found: log.state_dim,
            expected: n + 3,
        });
    }
    let mut ws = arm.workspace();
    let frames = crate::plots::decimate(log.len(), max_frames)
        .into_iter()
        .map(|k| {
            let x = log.state(k);
            let pose = [x[n], x[n + 1], x[n + 2]];
            let local = arm.joint_points(&mut ws, &x[..n])?;
            Ok(SceneFrame {
                t: log.time[k],
                arm: mounted_points(settings, &local, pose),
                tool: None,
                base: Some(BasePose {
                    x: pose[0],
                    y: pose[1],
                    theta: pose[2],
                }),
            })
        })
        .collect::<Result<Vec<_>, SystemError>>()?;
    Ok(Scene { frames, footprint })
}

/// A [`RunRecord`] from a log and what the log does not know.
#[allow(clippy::too_many_arguments)]
pub fn record_from_log(
    scenario: &str,
    description: &str,
    summary: serde_json::Value,
    log: &Log,
    path: (Vec<[f64; 3]>, bool),
    joints: Vec<LimitedChannel>,
    inputs: Vec<LimitedChannel>,
    scene: Option<Scene>,
) -> RunRecord {
    RunRecord {
        scenario: scenario.to_string(),
        description: description.to_string(),
        summary,
        series: series_from_log(log),
        path: path.0,
        path_closed: path.1,
        joints,
        inputs,
        scene,
        held_orientation_components: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pathfollow::system::mobile::world_output;
    use pathfollow::system::{CpmArm, CpmOutput};

    /// The mounted tool point is the world output (2.15)/(5.5) of the library.
    #[test]
    fn mounted_tool_point_is_the_world_output() {
        let arm = CpmArm::representative(CpmOutput::ToolPoint);
        let settings = MobileSettings {
            rho: -10.0,
            p: 3,
            orientation: Vec::new(),
            mount_offset: [0.12, -0.05],
            mount_yaw: 0.3,
            base_input_limit: vec![1.0, 1.0],
        };
        let mut ws = arm.model().workspace();
        for (q, pose) in [
            ([0.2, 0.9, -1.4, 0.3], [1.0, 2.0, 0.7]),
            ([-1.0, 0.5, -0.8, 1.0], [-0.5, 0.1, -2.5]),
        ] {
            let local = arm.model().joint_points(&mut ws, &q).unwrap();
            let world = mounted_points(&settings, &local, pose);
            let h = local.last().unwrap();
            let mut y = [0.0; 3];
            world_output(&settings, h, &pose, &mut y);
            let tool = world.last().unwrap();
            for a in 0..3 {
                assert!(
                    (tool[a] - y[a]).abs() < 1e-12,
                    "axis {a}: {} vs {}",
                    tool[a],
                    y[a]
                );
            }
            // Rigid motion: distances between points are kept.
            let d = |p: &[[f64; 3]], i: usize, j: usize| {
                ((p[i][0] - p[j][0]).powi(2) + (p[i][1] - p[j][1]).powi(2) + (p[i][2] - p[j][2]).powi(2))
                    .sqrt()
            };
            for i in 1..local.len() {
                assert!((d(&local, i - 1, i) - d(&world, i - 1, i)).abs() < 1e-12);
            }
        }
    }
}
