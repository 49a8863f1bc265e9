//! The paths a follower runs one after another: one path, or the legs of a polyline with
//! a stop at each corner ([`crate::path::stops`]).
//!
//! The follower's controller holds the leg it follows; the others wait here. A turn
//! swaps the next leg in (no allocation: [`crate::control::PathFollower::switch_path`]),
//! so the slot of the leg in use holds a spare: the invariant is that every other slot
//! holds its own leg.

use super::{BuildError, Finish};
use crate::path::TubeMap;
use crate::path::file::AnyPath;

/// The legs of a run and where it is along them.
#[derive(Debug, Clone)]
pub(super) struct Legs<const P: usize> {
    /// Leg k in slot k, but for the one in use (a spare there). Empty for one path.
    parked: Vec<AnyPath<P>>,
    lengths: Vec<f64>,
    /// Each leg's own cruise speed (m/s; None: the tangential law's).
    speeds: Vec<Option<f64>>,
    /// The slot of the leg in use.
    active: usize,
    /// Legs finished in this run, and their length.
    taken: usize,
    done: f64,
    /// Legs the run takes (None: for ever).
    count: Option<usize>,
}

/// A path to follow as its legs: the first, the others, whether the last returns to the
/// first's start.
pub struct PathLegs<const P: usize> {
    pub(super) first: AnyPath<P>,
    pub(super) rest: Vec<AnyPath<P>>,
    pub(super) closed: bool,
    /// Per leg, its cruise speed (m/s), if it has its own; empty: none has.
    pub(super) speeds: Vec<Option<f64>>,
}

impl<const P: usize> PathLegs<P> {
    /// One path, followed as it is.
    pub fn single(path: AnyPath<P>) -> Self {
        PathLegs {
            first: path,
            rest: Vec::new(),
            closed: false,
            speeds: Vec::new(),
        }
    }

    /// Legs followed with a stop at each corner (at least one); `closed` when the last
    /// ends where the first starts.
    pub fn corner_stops(legs: Vec<AnyPath<P>>, closed: bool) -> Result<Self, BuildError> {
        let mut legs = legs.into_iter();
        let first = legs.next().ok_or(BuildError::InvalidOption {
            name: "path",
            reason: "a path with corner stops needs at least one leg".into(),
        })?;
        Ok(PathLegs {
            first,
            rest: legs.collect(),
            closed,
            speeds: Vec::new(),
        })
    }

    /// Each leg at its own cruise speed (m/s, finite and > 0; None: the follower's
    /// `speed`), e.g. a G-code move's feed: one per leg.
    pub fn with_speeds(mut self, speeds: Vec<Option<f64>>) -> Result<Self, BuildError> {
        let legs = 1 + self.rest.len();
        if speeds.len() != legs {
            return Err(BuildError::InvalidOption {
                name: "path",
                reason: format!("{} leg speeds for {legs} legs", speeds.len()),
            });
        }
        if let Some((k, v)) = speeds
            .iter()
            .enumerate()
            .find_map(|(k, v)| v.filter(|v| !(v.is_finite() && *v > 0.0)).map(|v| (k, v)))
        {
            return Err(BuildError::InvalidOption {
                name: "path",
                reason: format!("leg {k}'s speed must be finite and > 0 m/s, got {v}"),
            });
        }
        self.speeds = speeds;
        Ok(self)
    }

    /// Whether there is more than one leg, or a closed one that repeats.
    pub fn stops_at_corners(&self) -> bool {
        !self.rest.is_empty() || self.closed
    }
}

impl<const P: usize> Legs<P> {
    /// The legs of `legs` for a run that ends at `finish`; returns them and the first leg,
    /// for the controller. One path: no legs to turn onto, `finish` is the path's own.
    /// Corner stops: an open route ends at the end of its last leg; a closed one goes
    /// round for ever, or for `Laps(n)`, ⌈n · legs⌉ legs (it ends at a corner); a
    /// distance is refused (a stop on a leg would not be a corner).
    pub(super) fn new(legs: PathLegs<P>, finish: Finish) -> Result<(Self, AnyPath<P>), BuildError> {
        let PathLegs {
            first,
            rest,
            closed,
            speeds,
        } = legs;
        let mut lengths = vec![first.length()];
        lengths.extend(rest.iter().map(TubeMap::length));
        let count = lengths.len();
        let single = count == 1 && !closed;
        let count = match finish {
            _ if single => Some(1),
            Finish::PathEnd if closed => None,
            Finish::PathEnd => Some(count),
            Finish::Laps(n) if closed && n.is_finite() && n >= 0.0 => {
                Some(((n * count as f64) - 1e-9).ceil().max(1.0) as usize)
            }
            Finish::Laps(n) => {
                return Err(BuildError::InvalidOption {
                    name: "status.finish",
                    reason: if closed {
                        format!("laps must be finite and ≥ 0, got {n}")
                    } else {
                        "an open path has no laps: finish at its end".into()
                    },
                });
            }
            Finish::Distance(_) => {
                return Err(BuildError::InvalidOption {
                    name: "status.finish",
                    reason:
                        "a path with corner stops ends at a corner: finish at its end (or after laps, closed)"
                            .into(),
                });
            }
        };
        let mut parked = Vec::new();
        if !single {
            parked.push(first.clone());
            parked.extend(rest);
        }
        Ok((
            Legs {
                parked,
                speeds: if speeds.is_empty() {
                    vec![None; lengths.len()]
                } else {
                    speeds
                },
                lengths,
                active: 0,
                taken: 0,
                done: 0.0,
                count,
            },
            first,
        ))
    }

    /// Whether the run stops at corners (more than one leg to follow).
    pub(super) fn stops_at_corners(&self) -> bool {
        !self.parked.is_empty()
    }

    /// Whether the leg in use is the last of the run (its end is the run's end).
    pub(super) fn on_last(&self) -> bool {
        self.count.is_some_and(|c| self.taken + 1 >= c)
    }

    /// The cruise speed of the leg in use (m/s; None: the tangential law's).
    pub(super) fn current_speed(&self) -> Option<f64> {
        self.speeds[self.active]
    }

    /// The length of the leg in use (m).
    pub(super) fn current_length(&self) -> f64 {
        self.lengths[self.active]
    }

    /// The legs finished in this run.
    pub(super) fn taken(&self) -> usize {
        self.taken
    }

    /// Arclength of the legs finished in this run (m).
    pub(super) fn done(&self) -> f64 {
        self.done
    }

    /// Arclength of the legs after the one in use (m; ∞ for ever).
    pub(super) fn after(&self) -> f64 {
        let Some(count) = self.count else {
            return f64::INFINITY;
        };
        let n = self.lengths.len();
        (self.taken + 1..count).map(|k| self.lengths[k % n]).sum()
    }

    /// Turns onto the next leg: `current` (the controller's leg) is handed to `swap`
    /// with the slot of the next one, which it swaps in. None when there is no next leg.
    pub(super) fn turn<E>(
        &mut self,
        swap: impl FnOnce(&mut AnyPath<P>) -> Result<(), E>,
    ) -> Option<Result<(), E>> {
        if !self.stops_at_corners() || self.on_last() {
            return None;
        }
        let next = (self.active + 1) % self.parked.len();
        self.done += self.lengths[self.active];
        self.taken += 1;
        Some(self.swap_in(next, swap))
    }

    /// Back to the first leg, for a new run.
    pub(super) fn rewind<E>(&mut self, swap: impl FnOnce(&mut AnyPath<P>) -> Result<(), E>) -> Result<(), E> {
        self.taken = 0;
        self.done = 0.0;
        if self.active == 0 {
            return Ok(());
        }
        self.swap_in(0, swap)
    }

    /// Swaps leg `next` in: the controller's leg comes back into `next`'s slot, and the
    /// slots of `active` and `next` trade places, so that slot `active` holds its leg
    /// and `next` the spare.
    fn swap_in<E>(
        &mut self,
        next: usize,
        swap: impl FnOnce(&mut AnyPath<P>) -> Result<(), E>,
    ) -> Result<(), E> {
        let result = swap(&mut self.parked[next]);
        self.parked.swap(self.active, next);
        self.active = next;
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::analytic::Line;
    use crate::path::any::AnyCurve;
    use crate::path::frame::FrameChoice;
    use crate::path::projection::ProjectionSettings;
    use crate::path::{FramedPath, Vector};

    /// Straight legs of lengths 1, 2, 3, …: a leg is known by its length.
    fn legs(count: usize) -> Vec<AnyPath<3>> {
        (1..=count)
            .map(|k| {
                let line =
                    Line::new(Vector::<3>::zeros(), Vector::<3>::new(k as f64, 0.0, 0.0)).expect("line");
                FramedPath::new(
                    AnyCurve::Line(line),
                    FrameChoice::Auto,
                    ProjectionSettings::default(),
                )
                .expect("framed")
            })
            .collect()
    }

    /// Turns as a follower does, the controller's leg in `held`: the lengths of the legs
    /// it holds, in order, rounded (the arclength tables are exact to about 1e-15).
    fn run(legs: &mut Legs<3>, held: &mut AnyPath<3>, turns: usize) -> Vec<f64> {
        let mut seen = vec![held.length().round()];
        for _ in 0..turns {
            let Some(r) = legs.turn(|slot| {
                std::mem::swap(held, slot);
                Ok::<(), ()>(())
            }) else {
                break;
            };
            r.expect("swap");
            assert_eq!(
                held.length(),
                legs.current_length(),
                "the controller holds the leg in use"
            );
            seen.push(held.length().round());
        }
        seen
    }

    #[test]
    fn an_open_route_turns_through_its_legs_in_order_and_stops_at_the_last() {
        let route = PathLegs::corner_stops(legs(3), false).expect("route");
        let (mut legs, mut held) = Legs::new(route, Finish::PathEnd).expect("legs");
        assert!(legs.stops_at_corners() && !legs.on_last());
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(legs.after(), 2.0 + 3.0));
        assert_eq!(run(&mut legs, &mut held, 10), [1.0, 2.0, 3.0]);
        assert!(legs.on_last());
        assert_eq!(legs.taken(), 2);
        assert!(close(legs.done(), 3.0) && legs.after() == 0.0);
        // Rewound: the first leg again, the others still in their slots.
        legs.rewind(|slot| {
            std::mem::swap(&mut held, slot);
            Ok::<(), ()>(())
        })
        .expect("rewind");
        assert_eq!((held.length().round(), legs.taken(), legs.done()), (1.0, 0, 0.0));
        assert_eq!(run(&mut legs, &mut held, 10), [1.0, 2.0, 3.0]);
    }

    #[test]
    fn a_closed_route_goes_round_for_ever_or_for_its_laps() {
        let (mut forever, mut held) = Legs::new(
            PathLegs::corner_stops(legs(3), true).expect("route"),
            Finish::PathEnd,
        )
        .expect("legs");
        assert_eq!(forever.after(), f64::INFINITY);
        assert_eq!(
            run(&mut forever, &mut held, 7),
            [1.0, 2.0, 3.0, 1.0, 2.0, 3.0, 1.0, 2.0]
        );
        // 1.5 laps of 3 legs: ⌈4.5⌉ = 5 legs, ending at a corner.
        let (mut laps, mut held) = Legs::new(
            PathLegs::corner_stops(legs(3), true).expect("route"),
            Finish::Laps(1.5),
        )
        .expect("legs");
        assert!((laps.after() - (2.0 + 3.0 + 1.0 + 2.0)).abs() < 1e-12);
        assert_eq!(run(&mut laps, &mut held, 10), [1.0, 2.0, 3.0, 1.0, 2.0]);
        // One lap exactly: 3 legs, not 4 (no rounding up past an integer).
        let (mut one, mut held) = Legs::new(
            PathLegs::corner_stops(legs(3), true).expect("route"),
            Finish::Laps(1.0),
        )
        .expect("legs");
        assert_eq!(run(&mut one, &mut held, 10), [1.0, 2.0, 3.0]);
    }

    #[test]
    fn one_path_has_no_legs_to_turn_onto_and_a_distance_is_refused_with_corner_stops() {
        let single = PathLegs::single(legs(1).remove(0));
        assert!(!single.stops_at_corners());
        let (mut legs1, _) = Legs::new(single, Finish::Distance(0.3)).expect("one path");
        assert!(!legs1.stops_at_corners() && legs1.on_last());
        assert!(legs1.turn(|_| Ok::<(), ()>(())).is_none());
        for (closed, finish, says) in [
            (false, Finish::Distance(0.5), "ends at a corner"),
            (false, Finish::Laps(1.0), "no laps"),
            (true, Finish::Laps(f64::NAN), "finite"),
        ] {
            let route = PathLegs::corner_stops(legs(2), closed).expect("route");
            match Legs::new(route, finish) {
                Err(BuildError::InvalidOption { name, reason }) => {
                    assert_eq!(name, "status.finish");
                    assert!(reason.contains(says), "{reason}");
                }
                other => panic!("{finish:?}: {:?}", other.map(|_| ())),
            }
        }
        assert!(PathLegs::<3>::corner_stops(Vec::new(), false).is_err());
    }
}
