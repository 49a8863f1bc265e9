//! Past an open end the tube coordinates go on along the end's tangent (issue 18: the
//! controller must see the tool pass the end of an open path to stop there). Witnessed:
//! η1 = L + ⟨e_1, y − σ_e⟩ and ξ = the end frame's components; the Jacobian against
//! central differences of ŷ(y); the rates are Dŷ·ẏ and the second-order term is 0,
//! against differences of ŷ along a straight motion; and at the end point itself the
//! values meet the curve's from inside.

use pathfollow::path::file::PathByDimension;
use pathfollow::path::{Curve, TubeMap, Vector};

const SPLINE: &str = include_str!("../data/open_spline.toml");

#[test]
fn past_the_end_the_tube_is_the_end_tangent_lines() {
    let loaded = pathfollow::path::file::parse("spline", SPLINE).expect("path");
    let PathByDimension::P3(path) = &loaded.path else {
        panic!("in R^3")
    };
    let curve = path.curve();
    let last = curve.segment_count() - 1;
    let mut tip = [Vector::<3>::zeros(); 2];
    curve.eval(last, curve.domain(last).1, &mut tip);
    let t = tip[1].normalize();
    let length = path.length();
    // A point 3 mm past the end and 1 mm off it, and a velocity.
    let side = t.cross(&Vector::<3>::new(0.0, 0.0, 1.0)).normalize();
    let y = tip[0] + t * 3e-3 + side * 1e-3;
    let ydot = Vector::<3>::new(0.02, -0.05, 0.01);
    let evaluate = |y: &Vector<3>, ydot: &Vector<3>| {
        let mut warm = path.start(y);
        path.evaluate(&mut warm, y, ydot).expect("inside the tube")
    };
    let tube = evaluate(&y, &ydot);
    assert!(tube.projection.at_end, "the projection is clamped at the end");
    assert!(
        (tube.yhat[0] - (length + 3e-3)).abs() < 1e-12,
        "η1 = {} against L + 3 mm",
        tube.yhat[0]
    );
    let cross = (tube.yhat[1].powi(2) + tube.yhat[2].powi(2)).sqrt();
    assert!((cross - 1e-3).abs() < 1e-12, "|ξ| = {cross}");
    // Dŷ against central differences.
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for c in 0..3 {
        let mut e = Vector::<3>::zeros();
        e[c] = h;
        let fd = (evaluate(&(y + e), &ydot).yhat - evaluate(&(y - e), &ydot).yhat) / (2.0 * h);
        worst = worst.max((fd - tube.jacobian.column(c)).amax());
    }
    // Rates and second order along y(τ) = y + ẏτ (ÿ = 0).
    let dt = 1e-4;
    let (ahead, behind) = (
        evaluate(&(y + ydot * dt), &ydot),
        evaluate(&(y - ydot * dt), &ydot),
    );
    let rate = (ahead.yhat - behind.yhat) / (2.0 * dt);
    let second = (ahead.yhat_dot - behind.yhat_dot) / (2.0 * dt);
    println!(
        "past the end: Dŷ against differences {worst:.2e}, rates {:.2e}, second order {:.2e} (is {:.1e})",
        (rate - tube.yhat_dot).amax(),
        (second - tube.second_order).amax(),
        tube.second_order.amax()
    );
    assert!(worst < 1e-9);
    assert!((rate - tube.jacobian * ydot).amax() < 1e-9 && (rate - tube.yhat_dot).amax() < 1e-9);
    assert!(tube.second_order.amax() == 0.0 && second.amax() < 1e-9);
    // At the end point the values meet the curve's: from 1 µm inside, η1 and ξ within
    // what 1 µm of travel changes.
    let inside = evaluate(&(tip[0] - t * 1e-6 + side * 1e-3), &ydot);
    let at = evaluate(&(tip[0] + t * 1e-9 + side * 1e-3), &ydot);
    assert!(!inside.projection.at_end);
    assert!(
        (inside.yhat - at.yhat).amax() < 2e-6,
        "{} against {}",
        inside.yhat,
        at.yhat
    );
}
