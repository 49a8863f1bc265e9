//! A scenario whose path stops at its corners (`corners = "stop"`, Remark 4.2.4): the
//! embedded [`TorqueFollower`] on the legs, in the simulated loop.
//!
//! The follower turns onto the next leg at rest at each corner ([`crate::embed`]); the
//! log's η1 is the arclength along the whole route (the legs done and the leg in use:
//! at a turn it steps by the tool's distance from the corner, at most
//! [`StatusOptions::corner_arrival`]), and the measures project the plant's output onto
//! the polyline itself.

use super::runner::{Outcome, RunHooks, arm_state, finish, simulate_pushed};
use crate::control::ControllerSettings;
use crate::embed::{StatusOptions, TorqueFollower};
use crate::path::any::AnyCurve;
use crate::path::file::{AnyPath, LoadedStops, PathVisitor};
use crate::path::polyline::Polyline;
use crate::path::{Curve, TubeMap, Vector};
use crate::scenario::ScenarioError;
use crate::scenario::built::Simulation;
use crate::system::{ArmModel, MechanicalModel};

/// Runs `sim` on its legs with the path follower of `settings` for `model`.
pub(super) fn run(
    sim: &Simulation,
    model: &ArmModel,
    stops: &LoadedStops,
    settings: &ControllerSettings,
    hooks: RunHooks,
) -> Result<Outcome, ScenarioError> {
    if sim.speed_plan.is_some() {
        return Err(ScenarioError::Unsupported {
            what: "a speed plan along a path with corner stops (each leg runs at its cruise speed or feed)",
        });
    }
    let first = stops.legs.first().ok_or(ScenarioError::Unsupported {
        what: "a path with corner stops and no leg",
    })?;
    first.visit(AtDimension {
        sim,
        model,
        stops,
        settings,
        hooks,
    })
}

/// The run at the legs' dimension P.
struct AtDimension<'a> {
    sim: &'a Simulation,
    model: &'a ArmModel,
    stops: &'a LoadedStops,
    settings: &'a ControllerSettings,
    hooks: RunHooks<'a>,
}

impl PathVisitor for AtDimension<'_> {
    type Output = Result<Outcome, ScenarioError>;

    fn visit<const P: usize>(self, _first: &AnyPath<P>) -> Self::Output {
        let sim = self.sim;
        // An open route ends at rest at its last waypoint and holds it; a closed one
        // goes round for the whole run.
        let follower = TorqueFollower::<P>::with_settings(
            self.model.clone(),
            self.stops,
            self.settings,
            &StatusOptions::default(),
        )
        .map_err(|e| ScenarioError::Follower(Box::new(e)))?;
        let polyline = route::<P>(self.stops)?;
        let length = polyline.length();
        let plant = sim.plant.build(self.model)?;
        let x0 = arm_state(sim, &plant)?;
        let (log, times) = simulate_pushed(sim, plant, &x0, follower, self.hooks)?;
        let mut out = finish(
            sim,
            log,
            Some(&times),
            &AnyCurve::Polyline(polyline),
            length,
            self.model.limits(),
        );
        // The speed comes to rest at every corner: there is no constant speed to hold.
        if let Some(m) = &mut out.measures {
            m.speed_error = None;
        }
        Ok(out)
    }
}

/// The polyline through the legs' ends, for the measures.
fn route<const P: usize>(stops: &LoadedStops) -> Result<Polyline<P>, ScenarioError> {
    let mut points = Vec::with_capacity(stops.legs.len() + 1);
    for leg in &stops.legs {
        let [start, end] = leg.visit(Ends::<P>)?;
        if points.is_empty() {
            points.push(start);
        }
        points.push(end);
    }
    if stops.closed {
        // The closing leg's end is the first point again.
        points.pop();
    }
    Ok(Polyline::new(&points, stops.closed)?)
}

/// A leg's start and end at dimension P.
struct Ends<const P: usize>;

impl<const P: usize> PathVisitor for Ends<P> {
    type Output = Result<[Vector<P>; 2], ScenarioError>;

    fn visit<const Q: usize>(self, leg: &AnyPath<Q>) -> Self::Output {
        if Q != P {
            return Err(ScenarioError::Unsupported {
                what: "legs of different dimensions",
            });
        }
        let curve = leg.curve();
        let (a, b) = curve.domain(0);
        let mut at = [Vector::<Q>::zeros(); 1];
        curve.eval(0, a, &mut at);
        let start = Vector::<P>::from_column_slice(at[0].as_slice());
        curve.eval(0, b, &mut at);
        let end = Vector::<P>::from_column_slice(at[0].as_slice());
        debug_assert!((leg.length() - (end - start).norm()).abs() < 1e-9);
        Ok([start, end])
    }
}
