//! The motions against their own definitions: velocities are the time
//! derivatives of the positions, stepping composes to the pose, rotations
//! are rigid, and the wave-maker theory meets its limits.

use super::*;
use nalgebra::{Vector2, Vector3};
use std::sync::Arc;

/// The largest gap between the velocity the pose gives at `x0`'s image and
/// the central difference of the image over ±1e-6 s, over `times`.
fn velocity_gap<const D: usize>(m: &dyn Motion<D>, x0: SVector<f64, D>, times: &[f64]) -> f64 {
    let e = 1e-6;
    times
        .iter()
        .map(|&t| {
            let p = m.pose(t);
            let fd = (m.pose(t + e).apply(&x0) - m.pose(t - e).apply(&x0)) / (2.0 * e);
            (p.velocity_at(&p.apply(&x0)) - fd).norm()
        })
        .fold(0.0, f64::max)
}

/// The position after stepping `x0` from 0 to `t_end` in `n` steps of the
/// solver's rigid map, against the pose's image.
fn stepping_gap<const D: usize>(
    m: &dyn Motion<D>,
    x0: SVector<f64, D>,
    t_end: f64,
    n: usize,
) -> f64 {
    let mut x = x0;
    for k in 0..n {
        let (t0, t1) = (
            t_end * k as f64 / n as f64,
            t_end * (k + 1) as f64 / n as f64,
        );
        x = RigidStep::of(m, t0, t1).advance(&x).0;
    }
    (x - m.pose(t_end).apply(&x0)).norm()
}

const TIMES: [f64; 6] = [0.13, 0.4, 0.77, 1.1, 1.9, 2.6];

#[test]
fn linear_motion_keeps_its_displacement_and_velocity() {
    let m = LinearMotion::new(0.5, Vector2::new(0.3, -0.2)).until(1.5);
    for t in [0.0, 0.7, 1.2, 2.0] {
        let p = Motion::<2>::pose(&m, t);
        assert_eq!(p.offset, m.displacement_at(t));
        assert_eq!(p.velocity, m.velocity_at(t));
        assert!(p.rotation.is_none() && p.spin.is_none());
    }
}

#[test]
fn sinusoidal_velocity_is_the_rate_of_its_displacement() {
    let m = SinusoidalMotion::new(Vector2::new(0.05, 0.02), 0.8)
        .with_phase(0.3)
        .between(0.1, Some(2.2));
    assert!(velocity_gap(&m, Vector2::new(1.0, 2.0), &TIMES) < 1e-7);
    assert_eq!(m.pose(0.05).offset, Vector2::zeros());
    // Frozen after the window, at rest.
    let (a, b) = (m.pose(2.3), m.pose(5.0));
    assert_eq!(a.offset, b.offset);
    assert_eq!(a.velocity, Vector2::zeros());
}

#[test]
fn a_rotation_is_rigid_and_its_velocity_is_the_rate_of_its_position() {
    let m2 = RotationMotion::new(
        Vector2::new(0.4, 0.1),
        [0.0, 0.0, 1.0],
        AngleLaw::Constant { rate: 1.7 },
    );
    let x0 = Vector2::new(1.0, 0.5);
    assert!(velocity_gap(&m2, x0, &TIMES) < 1e-7);
    // A quarter turn at 1.7 rad/s takes the point to the centre plus the
    // arm turned anticlockwise.
    let t = 0.5 * std::f64::consts::PI / 1.7;
    let arm = x0 - Vector2::new(0.4, 0.1);
    let x = m2.pose(t).apply(&x0);
    assert!((x - (Vector2::new(0.4, 0.1) + Vector2::new(-arm.y, arm.x))).norm() < 1e-12);

    let m3 = RotationMotion::new(
        Vector3::new(0.2, -0.3, 0.5),
        [1.0, 2.0, 2.0],
        AngleLaw::Sinusoidal {
            amplitude: 0.4,
            frequency: 0.6,
            phase: 0.2,
        },
    );
    m3.check().unwrap();
    let x0 = Vector3::new(1.0, 0.5, -0.7);
    assert!(velocity_gap(&m3, x0, &TIMES) < 1e-7);
    for t in TIMES {
        let r = m3.pose(t).rotation.unwrap();
        assert!((r.transpose() * r - nalgebra::Matrix3::identity()).norm() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        // Points on the axis stay.
        let on_axis = Vector3::new(0.2, -0.3, 0.5) + Vector3::new(1.0, 2.0, 2.0) * 0.7;
        assert!((m3.pose(t).apply(&on_axis) - on_axis).norm() < 1e-14);
    }
}

#[test]
fn stepping_a_rotation_composes_to_its_pose() {
    let m = RotationMotion::new(
        Vector3::new(0.5, 0.5, 0.0),
        [0.0, 0.0, 1.0],
        AngleLaw::Constant { rate: 2.0 },
    );
    // 10⁴ steps of the rigid map: rounding only.
    assert!(stepping_gap(&m, Vector3::new(1.0, 0.0, 0.3), 3.0, 10_000) < 1e-11);
    let t = SinusoidalMotion::new(Vector2::new(0.1, 0.0), 1.0);
    assert!(stepping_gap(&t, Vector2::new(1.0, 0.0), 3.0, 10_000) < 1e-12);
}

#[test]
fn a_table_interpolates_linearly_relative_to_its_first_row() {
    let m = TabulatedMotion::new(
        vec![0.5, 1.0, 2.0],
        vec![
            Vector2::new(3.0, 1.0),
            Vector2::new(3.5, 1.0),
            Vector2::new(3.5, 2.0),
        ],
    )
    .unwrap();
    assert_eq!(m.pose(0.2).offset, Vector2::zeros());
    let p = m.pose(0.75);
    assert!((p.offset - Vector2::new(0.25, 0.0)).norm() < 1e-15);
    assert_eq!(p.velocity, Vector2::new(1.0, 0.0));
    assert_eq!(m.pose(1.5).velocity, Vector2::new(0.0, 1.0));
    assert_eq!(m.pose(3.0).offset, Vector2::new(0.5, 1.0));
    assert_eq!(m.pose(3.0).velocity, Vector2::zeros());
    // Refused: times not increasing, one row.
    let bad = TabulatedMotion::new(vec![0.0, 0.0], vec![Vector2::zeros(); 2]);
    assert!(bad.unwrap_err().to_string().contains("strictly increasing"));
    assert!(TabulatedMotion::<2>::new(vec![0.0], vec![Vector2::zeros()]).is_err());
}

#[test]
fn a_sequence_moves_on_from_where_the_motion_before_left() {
    let slide = LinearMotion::new(0.0, Vector2::new(1.0, 0.0)).until(1.0);
    // Then a half turn about the point the slid corner reached.
    let turn = RotationMotion::new(
        Vector2::new(1.0, 0.0),
        [0.0, 0.0, 1.0],
        AngleLaw::Constant {
            rate: std::f64::consts::PI,
        },
    )
    .between(1.0, Some(2.0));
    let seq = MotionSequence::new(vec![Arc::new(slide), Arc::new(turn)]);
    seq.check().unwrap();
    assert!(seq.rotates());
    let x0 = Vector2::new(0.0, 1.0);
    assert!((seq.pose(1.0).apply(&x0) - Vector2::new(1.0, 1.0)).norm() < 1e-14);
    assert!((seq.pose(3.0).apply(&x0) - Vector2::new(1.0, -1.0)).norm() < 1e-14);
    assert!(velocity_gap(&seq, x0, &[0.5, 1.5]) < 1e-7);
    assert_eq!(seq.pose(2.5).velocity_at(&x0), Vector2::zeros());
    // Overlapping windows are refused.
    let a = LinearMotion::new(0.0, Vector2::new(1.0, 0.0)).until(1.0);
    let b = LinearMotion::new(0.5, Vector2::new(1.0, 0.0));
    let e = MotionSequence::<2>::new(vec![Arc::new(a), Arc::new(b)]).check();
    assert!(e.unwrap_err().to_string().contains("motion.sequence start"));
}

#[test]
fn an_accelerated_motion_ramps_smoothly_to_its_acceleration() {
    let m = AcceleratedMotion::new(Vector2::new(2.0, 0.0), 0.5);
    assert!(velocity_gap(&m, Vector2::zeros(), &[0.1, 0.3, 0.5, 0.8, 2.0]) < 1e-7);
    // After the ramp the speed grows at a; at the ramp's end it is a T_r/2.
    let v = |t: f64| Motion::<2>::pose(&m, t).velocity.x;
    assert!((v(0.5) - 0.5).abs() < 1e-14);
    assert!(((v(2.0) - v(1.0)) - 2.0).abs() < 1e-12);
}

#[test]
fn the_dispersion_relation_and_biesel_limits_hold() {
    let g = 9.81;
    for (h, period) in [(0.3, 1.0), (0.5, 2.0), (1.0, 0.8), (0.2, 4.0)] {
        let w = WaveMakerTheory::new(0.02, period, h, g);
        let (k, om) = (w.wavenumber(), w.angular_frequency());
        assert!((g * k * (k * h).tanh() - om * om).abs() < 1e-12 * om * om);
    }
    // Shallow water: piston H/S → kh, flap → kh/2; deep: both → 2, the
    // flap as 2 (1 − 1/kh).
    let shallow = WaveMakerTheory::new(0.001, 60.0, 0.1, g);
    let kh = shallow.wavenumber() * 0.1;
    assert!((shallow.piston_ratio() / kh - 1.0).abs() < 1e-3);
    assert!((shallow.flap_ratio() / (0.5 * kh) - 1.0).abs() < 1e-3);
    let deep = WaveMakerTheory::new(0.01, 0.5, 5.0, g);
    assert!((deep.piston_ratio() - 2.0).abs() < 1e-9);
    let kh = deep.wavenumber() * 5.0;
    assert!((deep.flap_ratio() / (2.0 * (1.0 - 1.0 / kh)) - 1.0).abs() < 1e-3);
    // Too steep a wave is refused by name.
    let steep = WaveMakerTheory::new(0.5, 1.0, 0.5, g);
    assert!(Motion::<2>::check(&PistonWaveMaker::new(steep))
        .unwrap_err()
        .to_string()
        .contains("wave_maker.height"));
}

#[test]
fn the_paddles_follow_their_signal() {
    let theory = WaveMakerTheory::new(0.05, 1.2, 0.4, 9.81);
    let mut piston = PistonWaveMaker::new(theory);
    piston.order = WaveOrder::Second;
    assert!(velocity_gap::<2>(&piston, Vector2::zeros(), &TIMES) < 1e-7);
    // After the ramp the first harmonic's amplitude is S/2.
    let s = piston.stroke();
    assert!((s - 0.05 / theory.piston_ratio()).abs() < 1e-15);
    let flap = FlapWaveMaker::new(theory, Vector2::new(0.0, 0.0));
    let top = Vector2::new(0.0, 0.4);
    assert!(velocity_gap(&flap, top, &TIMES) < 1e-7);
    // The face at the still-water level follows X(t): h tan θ = X.
    let t = 3.0 * 1.2 + 0.25 * 1.2; // a crest of the signal, after the ramp
    let (theta, _) = flap.angle(t);
    assert!((0.4 * theta.tan() - 0.5 * flap.stroke()).abs() < 1e-12);
    // The top of the flap moved towards +x, on the circle of radius h.
    let x = flap.pose(t).apply(&top);
    assert!(x.x > 0.0 && (x.norm() - 0.4).abs() < 1e-14);
    let flap3 = FlapWaveMaker::new(theory, Vector3::new(0.0, 0.0, 0.0));
    let x3 = flap3.pose(t).apply(&Vector3::new(0.0, 0.3, 0.4));
    assert!((x3 - Vector3::new(x.x, 0.3, x.y)).norm() < 1e-14);
}
