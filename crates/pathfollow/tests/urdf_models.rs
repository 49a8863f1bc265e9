//! URDF arms (issue 7): the loader (tree, merged fixed and locked bodies, limits, errors
//! naming the element), the motor models, and the numerical witnesses of the plants
//! issue on the Panda and the UR5: finite differences for J, J̇q̇, G = ∇𝒫 and the
//! Lagrangian bias, energy conservation of the unforced frictionless plant, and energy
//! decrease with motor friction.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector};
use pathfollow::sim::{ConstantInput, IntegratorConfig, SensorConfig, SimConfig, Simulator};
use pathfollow::system::rigid::JointKind;
use pathfollow::system::rigid::spatial::Vec3;
use pathfollow::system::uncertainty::Plant;
use pathfollow::system::urdf::{UrdfArm, UrdfError, UrdfOptions, load_urdf_file, load_urdf_str};
use pathfollow::system::{
    DynamicalSystem, DynamicsTerms, KinematicsTerms, MechanicalModel, MotorDrive, PhysicalPlant,
    Transmission, rigid_terms,
};

fn robot(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name)
}

/// The Panda, output the tcp, fingers locked at 0.02 m unless `options` locks joints.
fn panda(options: UrdfOptions) -> UrdfArm {
    let locked = if options.locked.is_empty() {
        vec![
            ("panda_finger_joint1".into(), 0.02),
            ("panda_finger_joint2".into(), 0.02),
        ]
    } else {
        options.locked.clone()
    };
    let options = UrdfOptions {
        output_link: Some("panda_hand_tcp".into()),
        locked,
        ..options
    };
    load_urdf_file(robot("panda.urdf"), &options).expect("Panda loads")
}

fn ur5(options: UrdfOptions) -> UrdfArm {
    let options = UrdfOptions {
        output_link: Some("ee_link".into()),
        ..options
    };
    load_urdf_file(robot("ur5.urdf"), &options).expect("UR5 loads")
}

/// Deterministic pseudo-random numbers in [−1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn random_state(arm: &UrdfArm, rng: &mut Lcg) -> (Vec<f64>, Vec<f64>) {
    let q = arm
        .joints
        .iter()
        .map(|j| {
            let (lo, hi) = (j.lower.max(-3.0), j.upper.min(3.0));
            lo + (hi - lo) * 0.5 * (rng.next() + 1.0)
        })
        .collect();
    let qd = arm.joints.iter().map(|_| rng.next()).collect();
    (q, qd)
}

#[test]
fn the_panda_loads_with_its_fingers_locked() {
    let arm = panda(UrdfOptions::default());
    assert_eq!(arm.model.dof(), 7);
    let names: Vec<&str> = arm.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "panda_joint1",
            "panda_joint2",
            "panda_joint3",
            "panda_joint4",
            "panda_joint5",
            "panda_joint6",
            "panda_joint7"
        ]
    );
    // Limits from the URDF: position, velocity, effort (the input bound of a torque drive).
    let j4 = &arm.joints[3];
    assert_eq!(
        (j4.lower, j4.upper, j4.velocity, j4.effort),
        (-3.0718, -0.0698, 2.175, 87.0)
    );
    let limits = arm.model.limits();
    assert_eq!((limits.q_min[5], limits.q_max[5]), (-0.0175, 3.7525));
    assert_eq!((limits.u_min[6], limits.u_max[6]), (-12.0, 12.0));
    // Every link but the base is in the moving bodies: link1–7, link8, hand, tcp, fingers.
    let link_mass: f64 = [
        4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522, 0.73, 0.015, 0.015,
    ]
    .iter()
    .sum();
    let total = arm.model.chain().total_mass();
    println!("Panda moving mass {total} kg");
    assert!(
        (total - link_mass).abs() < 1e-9,
        "merged mass {total} vs links {link_mass}"
    );
    // The tcp sits on body 7 (link7) at 0.107 + 0.1034 along its z axis.
    assert_eq!(arm.output_body, 6);
    assert!((arm.output_offset - Vec3::new(0.0, 0.0, 0.2104)).norm() < 1e-12);
    // Meshes (package://… files absent here) are not needed.
    assert!(std::fs::metadata("/example-robot-data").is_err());
}

#[test]
fn the_ur5_loads() {
    let arm = ur5(UrdfOptions::default());
    assert_eq!(arm.model.dof(), 6);
    assert!(arm.joints.iter().all(|j| j.kind == JointKind::Revolute));
    assert_eq!(
        arm.model.limits().u_max,
        vec![150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
    );
}

const TINY: &str = r#"<robot name="tiny">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0 0 0.1" rpy="0.3 0.2 0.1"/><mass value="1"/>
    <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
    <visual><geometry><mesh filename="/nonexistent/meshes/a.stl"/></geometry></visual></link>
  <link name="b"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"><inertial><origin xyz="0.05 0 0"/><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><origin xyz="0 0 0.2" rpy="0 0 0.5"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0" rpy="0.1 0 0"/><axis xyz="1 1 0"/>
    <limit lower="-0.1" upper="0.2" effort="50" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="b"/><child link="tool"/><origin xyz="0 0.1 0" rpy="0 1.5707963267948966 0"/></joint>
</robot>"#;

#[test]
fn continuous_prismatic_and_fixed_joints() {
    let arm = load_urdf_str(
        TINY,
        &UrdfOptions {
            output_link: Some("tool".into()),
            offset: Vec3::new(0.0, 0.0, 0.1),
            ..UrdfOptions::default()
        },
    )
    .expect("tiny loads");
    assert_eq!(arm.model.dof(), 2);
    assert_eq!(arm.joints[0].kind, JointKind::Revolute);
    assert!(arm.joints[0].continuous && arm.joints[0].lower == f64::NEG_INFINITY);
    assert_eq!(arm.joints[1].kind, JointKind::Prismatic);
    assert_eq!((arm.joints[1].lower, arm.joints[1].upper), (-0.1, 0.2));
    // The fixed tool is merged into body b: 0.5 + 0.2 kg.
    let b = &arm.model.chain().bodies()[1].inertial;
    assert!((b.mass - 0.7).abs() < 1e-15);
    // The output point: tool frame (0, 0.1, 0) rotated +90° about y; its z offset maps to +x.
    assert!((arm.output_offset - Vec3::new(0.1, 0.1, 0.0)).norm() < 1e-12);
    // Witness: the point at q = 0 from the URDF placements composed by hand.
    let mut ws = arm.model.workspace();
    let mut kin = KinematicsTerms::zeros(3, 2);
    arm.model
        .kinematics_terms(&mut ws, &[0.0, 0.0], &[0.0, 0.0], &mut kin)
        .unwrap();
    let rz = nalgebra::Rotation3::from_euler_angles(0.0, 0.0, 0.5);
    let rx = nalgebra::Rotation3::from_euler_angles(0.1, 0.0, 0.0);
    let expected = Vec3::new(0.0, 0.0, 0.2) + rz * (Vec3::new(0.3, 0.0, 0.0) + rx * Vec3::new(0.1, 0.1, 0.0));
    assert!((Vec3::new(kin.y[0], kin.y[1], kin.y[2]) - expected).norm() < 1e-12);
}

fn error_of(urdf: &str, options: &UrdfOptions) -> String {
    match load_urdf_str(urdf, options) {
        Ok(_) => panic!("should fail:\n{urdf}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn an_unexpected_xml_structure_is_said_in_words() {
    // Two shapes in one <geometry>: urdf-rs's XML reader reports Rust debug text
    // ("Expected token XmlEvent::EndElement { name, .. }, found StartElement(mesh, …)").
    let text = std::fs::read_to_string(robot("panda.urdf")).expect("panda.urdf");
    let twice = text.replacen("<geometry>", "<geometry>\n<box size=\"1 1 1\"/>", 1);
    let e = error_of(&twice, &UrdfOptions::default());
    assert!(
        e.starts_with("malformed URDF: an element <")
            && e.contains("where the URDF's structure does not allow it")
            && !e.contains("XmlEvent")
            && !e.contains("::"),
        "{e}"
    );
}

#[test]
fn malformed_urdfs_name_the_element() {
    let o = UrdfOptions::default();
    // Missing <mass>: urdf-rs's parser names the field.
    let e = error_of(&TINY.replace(r#"<mass value="0.5"/>"#, ""), &o);
    assert!(e.contains("malformed URDF") && e.contains("mass"), "{e}");
    let e = error_of(
        &TINY.replace(r#"<parent link="a"/>"#, r#"<parent link="nowhere"/>"#),
        &o,
    );
    assert!(e.contains("`j2`") && e.contains("`nowhere`"), "{e}");
    let e = error_of(&TINY.replace(r#"type="prismatic""#, r#"type="floating""#), &o);
    assert!(e.contains("`j2`") && e.contains("floating"), "{e}");
    let e = error_of(
        &TINY.replace(r#"lower="-0.1" upper="0.2""#, r#"lower="0.3" upper="0.2""#),
        &o,
    );
    assert!(e.contains("`j2`") && e.contains("lower 0.3 > upper 0.2"), "{e}");
    let e = error_of(&TINY.replace(r#"rpy="0.1 0 0""#, r#"rpy="NaN 0 0""#), &o);
    assert!(e.contains("joint `j2` origin") && e.contains("rpy"), "{e}");
    let e = error_of(&TINY.replace(r#"<mass value="1"/>"#, r#"<mass value="-1"/>"#), &o);
    assert!(e.contains("link `a` inertial") && e.contains("mass"), "{e}");
    let e = error_of(&TINY.replace(r#"ixx="0.02""#, r#"ixx="-5""#), &o);
    assert!(e.contains("inertia of body `a`"), "{e}");
    let e = error_of(
        &TINY.replace(r#"<child link="tool"/>"#, r#"<child link="b"/>"#),
        &o,
    );
    assert!(e.contains("link `b`") && e.contains("two joints"), "{e}");
    let e = error_of(
        &TINY.replace(r#"<parent link="base"/>"#, r#"<parent link="tool"/>"#),
        &o,
    );
    assert!(e.contains("root"), "{e}");
    let e = error_of(
        &TINY.replace(r#"<axis xyz="1 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#),
        &o,
    );
    assert!(e.contains("joint `j2` axis"), "{e}");
    let e = error_of(
        TINY,
        &UrdfOptions {
            output_link: Some("base".into()),
            ..UrdfOptions::default()
        },
    );
    assert!(e.contains("output link `base`"), "{e}");
    let e = error_of(
        TINY,
        &UrdfOptions {
            locked: vec![("jx".into(), 0.0)],
            ..UrdfOptions::default()
        },
    );
    assert!(e.contains("locked joint `jx`"), "{e}");
    let e = error_of(
        TINY,
        &UrdfOptions {
            locked: vec![("fix".into(), 0.0)],
            ..UrdfOptions::default()
        },
    );
    assert!(e.contains("`fix`") && e.contains("fixed"), "{e}");
    let e = error_of("<robot name='x'><link name='a'/>", &o);
    assert!(e.contains("malformed URDF"), "{e}");
    // An unlocked mimic joint (the Panda's second finger) is refused, naming both joints.
    let text = std::fs::read_to_string(robot("panda.urdf")).unwrap();
    match load_urdf_str(&text, &o) {
        Err(UrdfError::Mimic { joint, leader }) => {
            assert_eq!(
                (joint.as_str(), leader.as_str()),
                ("panda_finger_joint2", "panda_finger_joint1")
            )
        }
        other => panic!("expected a mimic error, got {other:?}"),
    }
    let e = load_urdf_file("/nonexistent/robot.urdf", &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/robot.urdf"), "{e}");
}

/// Nonsense that parses: refused where it cannot be meant, warned about where URDFs
/// commonly write it for "unknown".
#[test]
fn nonsense_limits_and_masses_are_refused_or_warned_about() {
    let o = UrdfOptions::default();
    // lower = upper ≠ 0 on a moving joint: it cannot move.
    let e = error_of(
        &TINY.replace(r#"lower="-0.1" upper="0.2""#, r#"lower="0.1" upper="0.1""#),
        &o,
    );
    assert!(
        e.contains("`j2`") && e.contains("cannot move") && !e.contains("Urdf"),
        "{e}"
    );
    // No mass on any link that moves (only inertias): refused.
    let massless = TINY
        .replace(r#"<mass value="1"/>"#, r#"<mass value="0"/>"#)
        .replace(r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#)
        .replace(r#"<mass value="0.2"/>"#, r#"<mass value="0"/>"#);
    assert!(!massless.contains(r#"<mass value="0.5"/>"#));
    let e = error_of(&massless, &o);
    assert!(e.contains("zero mass"), "{e}");
    // Effort and velocity limits of 0, bounds of 0: unbounded, each in a warning.
    let arm = load_urdf_str(
        &TINY.replace(
            r#"lower="-0.1" upper="0.2" effort="50" velocity="1""#,
            r#"lower="0" upper="0" effort="0" velocity="0""#,
        ),
        &o,
    )
    .expect("loads with warnings");
    assert_eq!(arm.warnings.len(), 3, "{:?}", arm.warnings);
    assert!(
        arm.warnings.iter().all(|w| w.contains("`j2`")),
        "{:?}",
        arm.warnings
    );
    assert!(arm.joints[1].effort.is_infinite() && arm.joints[1].upper.is_infinite());
    // The shipped arms load without a warning.
    assert!(panda(UrdfOptions::default()).warnings.is_empty());
    assert!(ur5(UrdfOptions::default()).warnings.is_empty());
    // A joint locked outside its limits (the Panda's finger opens to 0.04 m).
    let text = std::fs::read_to_string(robot("panda.urdf")).unwrap();
    let e = error_of(
        &text,
        &UrdfOptions {
            locked: vec![
                ("panda_finger_joint1".into(), 0.02),
                ("panda_finger_joint2".into(), 9.0),
            ],
            ..UrdfOptions::default()
        },
    );
    assert!(
        e.contains("`panda_finger_joint2`") && e.contains("outside its limits [0, 0.04]"),
        "{e}"
    );
    // The mimic refusal names the scenario key, not a Rust type.
    let text = std::fs::read_to_string(robot("panda.urdf")).unwrap();
    let e = error_of(&text, &o);
    assert!(e.contains("locked = {") && !e.contains("UrdfOptions"), "{e}");
}

#[test]
fn locking_a_joint_equals_freezing_it() {
    // The Panda with joint 4 locked at −1.5 has the same M, bias, h as the full model at
    // q4 = −1.5, q̇4 = 0 (rows and columns of joint 4 removed).
    let full = panda(UrdfOptions::default());
    let locked = panda(UrdfOptions {
        locked: vec![
            ("panda_finger_joint1".into(), 0.02),
            ("panda_finger_joint2".into(), 0.02),
            ("panda_joint4".into(), -1.5),
        ],
        ..UrdfOptions::default()
    });
    assert_eq!(locked.model.dof(), 6);
    let q6 = [0.3, -0.2, 0.5, 0.7, 1.2, -0.4];
    let qd6 = [0.5, -0.3, 0.2, 0.9, -0.6, 0.4];
    let q7: Vec<f64> = [&q6[..3], &[-1.5], &q6[3..]].concat();
    let qd7: Vec<f64> = [&qd6[..3], &[0.0], &qd6[3..]].concat();
    let (mut ws7, mut ws6) = (full.model.workspace(), locked.model.workspace());
    let (mut m7, mut b7) = (DMatrix::zeros(7, 7), DVector::zeros(7));
    let (mut m6, mut b6) = (DMatrix::zeros(6, 6), DVector::zeros(6));
    rigid_terms(&full.model, &mut ws7, &q7, &qd7, true, &mut m7, &mut b7).unwrap();
    rigid_terms(&locked.model, &mut ws6, &q6, &qd6, true, &mut m6, &mut b6).unwrap();
    let keep = [0, 1, 2, 4, 5, 6];
    let mut worst: f64 = 0.0;
    for (a, &i) in keep.iter().enumerate() {
        worst = worst.max((b6[a] - b7[i]).abs());
        for (b, &j) in keep.iter().enumerate() {
            worst = worst.max((m6[(a, b)] - m7[(i, j)]).abs());
        }
    }
    let (mut k7, mut k6) = (KinematicsTerms::zeros(3, 7), KinematicsTerms::zeros(3, 6));
    full.model.kinematics_terms(&mut ws7, &q7, &qd7, &mut k7).unwrap();
    locked
        .model
        .kinematics_terms(&mut ws6, &q6, &qd6, &mut k6)
        .unwrap();
    worst = worst
        .max((&k7.y - &k6.y).amax())
        .max((&k7.jdot_qdot - &k6.jdot_qdot).amax());
    println!("locked vs frozen joint: max difference {worst:.2e}");
    assert!(worst < 1e-12);
}

/// J by central differences of h, J̇q̇ by central differences of J(q + t q̇) q̇, G by
/// central differences of 𝒫, and the Lagrangian bias C q̇ = Ṁ q̇ − ½ ∂(q̇ᵀMq̇)/∂q.
fn finite_difference_witnesses(arm: &UrdfArm, seed: u64) -> [f64; 4] {
    let model = &arm.model;
    let n = model.dof();
    let mut rng = Lcg(seed);
    let mut ws = model.workspace();
    let zeros = vec![0.0; n];
    let mut worst = [0.0_f64; 4];
    let h = 1e-6;
    for _ in 0..5 {
        let (q, qd) = random_state(arm, &mut rng);
        let mut kin = KinematicsTerms::zeros(3, n);
        model.kinematics_terms(&mut ws, &q, &qd, &mut kin).unwrap();
        let (mut kp, mut km) = (KinematicsTerms::zeros(3, n), KinematicsTerms::zeros(3, n));
        let mut g = DVector::zeros(n);
        model.gravity(&mut ws, &q, &mut g).unwrap();
        let (mut m, mut bias) = (DMatrix::zeros(n, n), DVector::zeros(n));
        rigid_terms(model, &mut ws, &q, &qd, false, &mut m, &mut bias).unwrap();
        let shift = |dir: &[f64], t: f64| -> Vec<f64> { q.iter().zip(dir).map(|(a, d)| a + t * d).collect() };
        // J̇q̇.
        model
            .kinematics_terms(&mut ws, &shift(&qd, h), &zeros, &mut kp)
            .unwrap();
        model
            .kinematics_terms(&mut ws, &shift(&qd, -h), &zeros, &mut km)
            .unwrap();
        let jdq_fd = (&kp.jacobian * DVector::from_column_slice(&qd)
            - &km.jacobian * DVector::from_column_slice(&qd))
            / (2.0 * h);
        worst[1] = worst[1].max((&jdq_fd - &kin.jdot_qdot).amax() / kin.jdot_qdot.amax().max(1e-3));
        // Ṁ along q̇.
        let (mut mp, mut mm, mut scratch) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n), DVector::zeros(n));
        rigid_terms(
            model,
            &mut ws,
            &shift(&qd, h),
            &zeros,
            false,
            &mut mp,
            &mut scratch,
        )
        .unwrap();
        rigid_terms(
            model,
            &mut ws,
            &shift(&qd, -h),
            &zeros,
            false,
            &mut mm,
            &mut scratch,
        )
        .unwrap();
        let mdot = (&mp - &mm) / (2.0 * h);
        let v = DVector::from_column_slice(&qd);
        let mut lagrange = &mdot * &v;
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            // J column k, ∂𝒫/∂q_k, ∂(q̇ᵀMq̇)/∂q_k.
            model
                .kinematics_terms(&mut ws, &shift(&e, h), &zeros, &mut kp)
                .unwrap();
            model
                .kinematics_terms(&mut ws, &shift(&e, -h), &zeros, &mut km)
                .unwrap();
            for r in 0..3 {
                let fd = (kp.y[r] - km.y[r]) / (2.0 * h);
                worst[0] = worst[0].max((fd - kin.jacobian[(r, k)]).abs() / kin.jacobian.amax());
            }
            let pp = model.potential_energy(&mut ws, &shift(&e, h)).unwrap();
            let pm = model.potential_energy(&mut ws, &shift(&e, -h)).unwrap();
            worst[2] = worst[2].max(((pp - pm) / (2.0 * h) - g[k]).abs() / g.amax());
            rigid_terms(
                model,
                &mut ws,
                &shift(&e, h),
                &zeros,
                false,
                &mut mp,
                &mut scratch,
            )
            .unwrap();
            rigid_terms(
                model,
                &mut ws,
                &shift(&e, -h),
                &zeros,
                false,
                &mut mm,
                &mut scratch,
            )
            .unwrap();
            let dk = (v.dot(&(&mp * &v)) - v.dot(&(&mm * &v))) / (2.0 * h);
            lagrange[k] -= 0.5 * dk;
        }
        worst[3] = worst[3].max((&lagrange - &bias).amax() / bias.amax().max(1e-3));
    }
    worst
}

#[test]
fn finite_difference_witnesses_on_the_urdf_arms() {
    for (name, arm) in [
        ("Panda", panda(UrdfOptions::default())),
        ("UR5", ur5(UrdfOptions::default())),
    ] {
        let w = finite_difference_witnesses(&arm, 7);
        println!(
            "{name}: FD relative errors J {:.1e}, J̇q̇ {:.1e}, G = ∇𝒫 {:.1e}, Cq̇ = Ṁq̇ − ½∇(q̇ᵀMq̇) {:.1e}",
            w[0], w[1], w[2], w[3]
        );
        assert!(
            w[0] < 1e-7 && w[1] < 1e-6 && w[2] < 1e-7 && w[3] < 1e-6,
            "{name}: {w:?}"
        );
    }
}

fn energy_drift(arm: &UrdfArm, x0: &[f64], duration: f64) -> (f64, f64) {
    let plant = Plant::perfect(arm.model.clone());
    let n = plant.dof();
    let m = plant.input_dim();
    let mut sim = Simulator::new(
        plant,
        SensorConfig::exact(n),
        SimConfig {
            control_period: 0.02,
            integrator: IntegratorConfig::DormandPrince {
                rtol: 1e-12,
                atol: 1e-12,
                max_step: f64::INFINITY,
            },
            saturate: true,
        },
    )
    .unwrap();
    let log = sim
        .run(&mut ConstantInput { u: vec![0.0; m] }, x0, duration)
        .unwrap();
    let plant = sim.plant();
    let mut ws = plant.workspace();
    let mut e: Vec<f64> = (0..log.len())
        .map(|k| plant.mechanical_energy(&mut ws, log.state(k)).unwrap())
        .collect();
    e.push(plant.mechanical_energy(&mut ws, &log.final_state).unwrap());
    let scale = e.iter().fold(0.0_f64, |a, v| a.max(v.abs())).max(1e-12);
    let drift = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max) / scale;
    let increase = e
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::NEG_INFINITY, f64::max);
    (drift, increase)
}

#[test]
fn unforced_frictionless_urdf_arms_conserve_energy() {
    for (name, arm) in [
        ("Panda", panda(UrdfOptions::default())),
        ("UR5", ur5(UrdfOptions::default())),
    ] {
        let n = arm.model.dof();
        let q0 = arm.mid_configuration();
        let qd0: Vec<f64> = (0..n)
            .map(|i| 0.8 * if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let x0: Vec<f64> = q0.iter().chain(&qd0).copied().collect();
        let (drift, _) = energy_drift(&arm, &x0, 2.0);
        println!("{name}: unforced frictionless, 2 s: relative energy drift {drift:.2e}");
        assert!(drift < 1e-8, "{name}: energy drift {drift:e}");
    }
}

#[test]
fn motor_models_add_armature_friction_and_gain() {
    let drive = MotorDrive {
        gear_ratio: 80.0,
        rotor_inertia: 2e-5,
        viscous: 3.0,
        coulomb: 1.5,
        coulomb_smoothing: 0.01,
        motor_constant: 0.07,
        input_limit: f64::INFINITY,
    };
    let plain = panda(UrdfOptions::default());
    let driven = panda(UrdfOptions {
        drives: vec![("panda_joint2".into(), drive)],
        ..UrdfOptions::default()
    });
    assert_eq!(driven.model.transmissions()[1], Transmission::Motor(drive));
    // Input bound from the effort limit: 87 N·m / (r K).
    assert!((driven.model.limits().u_max[1] - 87.0 / (80.0 * 0.07)).abs() < 1e-12);
    let (q, qd) = (
        [0.1, -0.4, 0.3, -1.6, 0.2, 1.5, 0.3],
        [0.2, 0.5, -0.3, 0.1, 0.0, 0.4, -0.2],
    );
    let (mut w1, mut w2) = (plain.model.workspace(), driven.model.workspace());
    let (mut t1, mut t2) = (DynamicsTerms::zeros(7, 7), DynamicsTerms::zeros(7, 7));
    plain.model.dynamics_terms(&mut w1, &q, &qd, &mut t1).unwrap();
    driven.model.dynamics_terms(&mut w2, &q, &qd, &mut t2).unwrap();
    let dm = &t2.mass - &t1.mass;
    let db = &t2.bias - &t1.bias;
    assert!((dm[(1, 1)] - 80.0 * 80.0 * 2e-5).abs() < 1e-12);
    assert!((db[1] - (3.0 * 0.5 + 1.5 * (0.5_f64 / 0.01).tanh())).abs() < 1e-12);
    assert!(dm.iter().enumerate().all(|(k, v)| k == 8 || *v == 0.0));
    assert!(db.iter().enumerate().all(|(k, v)| k == 1 || *v == 0.0));
    assert_eq!(t2.input[(1, 1)], 80.0 * 0.07);
    assert_eq!(t1.input[(1, 1)], 1.0);
    // The voltage form: K = K_t/R, back-EMF damping r² K_t K_b / R.
    let v = MotorDrive::voltage(100.0, 5e-5, 0.05, 0.04, 2.0, 0.5, 0.2, 24.0);
    assert!((v.gain() - 100.0 * 0.05 / 2.0).abs() < 1e-15);
    assert!((v.viscous - (0.5 + 1e4 * 0.05 * 0.04 / 2.0)).abs() < 1e-12);
    assert!((v.armature() - 0.5).abs() < 1e-15);
    assert_eq!(v.input_limit, 24.0);
    // Invalid drives are refused, naming the joint.
    let bad = MotorDrive {
        gear_ratio: -1.0,
        ..drive
    };
    let e = load_urdf_file(
        robot("panda.urdf"),
        &UrdfOptions {
            locked: vec![
                ("panda_finger_joint1".into(), 0.0),
                ("panda_finger_joint2".into(), 0.0),
            ],
            drives: vec![("panda_joint3".into(), bad)],
            ..UrdfOptions::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("panda_joint3") && e.contains("gear_ratio"), "{e}");
}

#[test]
fn motor_friction_never_increases_the_energy_and_armature_conserves_it() {
    let drives = |coulomb: f64, viscous: f64| -> Vec<(String, MotorDrive)> {
        (1..=7)
            .map(|i| {
                (
                    format!("panda_joint{i}"),
                    MotorDrive {
                        gear_ratio: 50.0,
                        rotor_inertia: 1e-4,
                        viscous,
                        coulomb,
                        coulomb_smoothing: 0.05,
                        motor_constant: 0.1,
                        input_limit: f64::INFINITY,
                    },
                )
            })
            .collect()
    };
    let q0 = [0.1, -0.4, 0.3, -1.6, 0.2, 1.5, 0.3];
    let x0: Vec<f64> = q0
        .iter()
        .copied()
        .chain([0.5, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5])
        .collect();
    let frictionless = panda(UrdfOptions {
        drives: drives(0.0, 0.0),
        ..UrdfOptions::default()
    });
    let (drift, _) = energy_drift(&frictionless, &x0, 1.0);
    println!("Panda with armature, unforced: relative energy drift {drift:.2e}");
    assert!(drift < 1e-8);
    let rubbing = panda(UrdfOptions {
        drives: drives(0.5, 0.3),
        ..UrdfOptions::default()
    });
    let (drift, increase) = energy_drift(&rubbing, &x0, 1.0);
    println!(
        "Panda with motor friction: energy lost {drift:.2} (relative), largest step increase {increase:.2e} J"
    );
    assert!(drift > 0.01, "friction must dissipate");
    assert!(
        increase < 1e-9,
        "energy increased by {increase:e} J in a control period"
    );
}
