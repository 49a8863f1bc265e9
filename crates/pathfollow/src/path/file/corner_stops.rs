//! A path file with `corners = "stop"` read as its legs ([`crate::path::stops`]).

use std::path::Path;

use super::{AnyCurve, CurveKind, PathByDimension, PathSpec, Prepared, Program, issue};
use crate::path::PathError;
use crate::path::feed::ProgramFeeds;
use crate::path::stops::CornerStops;
use crate::source::{Issue, Source, SpecError};

/// The legs of a polyline or G-code path with `corners = "stop"`, each a framed line of
/// the path's dimension, in the order they are followed.
#[derive(Debug, Clone)]
pub struct LoadedStops {
    /// The legs.
    pub legs: Vec<PathByDimension>,
    /// Whether the last leg returns to the first waypoint.
    pub closed: bool,
    /// A G-code program's feeds, one per leg (m/s; None for a move before the first
    /// `F`): each leg's cruise speed. Empty for a polyline.
    pub feeds: Vec<Option<f64>>,
}

impl PathSpec {
    /// The legs to follow with a stop at each corner, when this is a polyline or G-code
    /// path with `corners = "stop"` (None otherwise: [`PathSpec::build_in`] builds it);
    /// a G-code `program` is relative to `base`. Errors name the key as `build_in`'s do.
    pub fn corner_stops_in(&self, base: Option<&Path>) -> Result<Option<LoadedStops>, Issue> {
        let prepared = self.prepare(base)?;
        if !self.stops_at_corners(prepared.kind) {
            return Ok(None);
        }
        self.stops_of(&prepared, base).map(Some)
    }

    /// The legs of a path with corner stops, whose checks `prepared` holds.
    pub(super) fn stops_of(&self, prepared: &Prepared, base: Option<&Path>) -> Result<LoadedStops, Issue> {
        let Prepared {
            kind,
            key,
            dimension,
            program,
        } = prepared;
        let program = program.as_ref();
        let (kind, key) = (*kind, *key);
        let legs = match *dimension {
            2 => self.legs::<2>(kind, key, base, program, PathByDimension::P2)?,
            3 => self.legs::<3>(kind, key, base, program, PathByDimension::P3)?,
            4 => self.legs::<4>(kind, key, base, program, PathByDimension::P4)?,
            5 => self.legs::<5>(kind, key, base, program, PathByDimension::P5)?,
            6 => self.legs::<6>(kind, key, base, program, PathByDimension::P6)?,
            d => {
                let first = if key == "waypoints" { "waypoints[0]" } else { key };
                return Err(issue(
                    format!("path.{first}"),
                    PathError::UnsupportedDimension { dimension: d }.to_string(),
                ));
            }
        };
        let feeds = program.map_or_else(Vec::new, |p| {
            let feeds = ProgramFeeds::new(&p.toolpath, legs.len());
            if feeds.any() {
                feeds.per_leg().to_vec()
            } else {
                Vec::new()
            }
        });
        Ok(LoadedStops {
            closed: self.closed.unwrap_or(false) || self.program_returns(program),
            legs,
            feeds,
        })
    }

    /// Whether a G-code program closes the path (its `closed` default).
    fn program_returns(&self, program: Option<&Program>) -> bool {
        self.closed.is_none() && program.is_some_and(|p| p.toolpath.returns_to_start())
    }

    fn legs<const P: usize>(
        &self,
        kind: CurveKind,
        key: &str,
        base: Option<&Path>,
        program: Option<&Program>,
        wrap: fn(crate::path::file::AnyPath<P>) -> PathByDimension,
    ) -> Result<Vec<PathByDimension>, Issue> {
        let AnyCurve::Polyline(polyline) = self.curve::<P>(kind, base, program)? else {
            return Err(issue(
                "path.corners",
                "corner stops need a polyline or G-code path",
            ));
        };
        let stops = CornerStops::new(&polyline, self.frame.unwrap_or_default())
            .map_err(|e| issue(format!("path.{key}"), e.to_string()))?;
        Ok(stops.into_legs().into_iter().map(wrap).collect())
    }
}

/// Reads the path file `file` as corner-stop legs: None when its path does not stop at
/// corners (then [`super::load`] reads it).
pub fn load_corner_stops(file: &Path) -> Result<Option<LoadedStops>, SpecError> {
    let name = file.display().to_string();
    let src = std::fs::read_to_string(file).map_err(|e| SpecError::unreadable(&name, &e))?;
    parse_corner_stops_in(&name, &src, file.parent())
}

/// [`load_corner_stops`] on path-file text (`file` names it in errors), a G-code
/// `program` relative to `base`.
pub fn parse_corner_stops_in(
    file: &str,
    src: &str,
    base: Option<&Path>,
) -> Result<Option<LoadedStops>, SpecError> {
    let source = Source::parse(file, src)?;
    let parsed: super::PathFile = source.deserialize()?;
    parsed.path.corner_stops_in(base).map_err(|i| source.error(i))
}
