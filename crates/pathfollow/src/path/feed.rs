//! The feeds of a G-code program along its path (issue 18): each straight move's `F`,
//! carried onto the blended polyline the program becomes, as a speed cap that varies
//! along the path.
//!
//! A move's feed holds on its straight piece. On the blend of a corner it is the smaller
//! of the two moves' feeds, so the tool is already at the slower move's feed when it
//! enters that move and only speeds up once it has left the corner: what a CNC's
//! look-ahead does at a feed change. A closed path whose program does not return to its
//! start has a closing leg that is no move of the program; it keeps the last feed (modal,
//! as the program would run on).

use super::blend::BlendedPolyline;
use super::curve::Curve;
use super::gcode::Toolpath;

/// One feed per leg of the program's polyline (m/s; None before the program's first `F`),
/// with the program line of each leg's move.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgramFeeds {
    feeds: Vec<Option<f64>>,
    lines: Vec<usize>,
}

impl ProgramFeeds {
    /// The feeds of `toolpath`'s moves for a polyline of `legs` legs made of its points
    /// (`legs` is the number of moves, or one more for a closing leg; any other count
    /// keeps the moves there are and repeats the last feed).
    #[must_use]
    pub fn new(toolpath: &Toolpath, legs: usize) -> Self {
        let last = toolpath.feeds.last().copied().flatten();
        let feeds = (0..legs)
            .map(|i| toolpath.feeds.get(i).copied().unwrap_or(last))
            .collect();
        let lines = (0..legs)
            .map(|i| toolpath.lines.get(i + 1).copied().unwrap_or(0))
            .collect();
        Self { feeds, lines }
    }

    /// Each leg's feed (m/s; None before the program's first `F`), in leg order.
    #[must_use]
    pub fn per_leg(&self) -> &[Option<f64>] {
        &self.feeds
    }

    /// Whether the program gives any feed at all.
    #[must_use]
    pub fn any(&self) -> bool {
        self.feeds.iter().any(Option::is_some)
    }

    /// Every leg's feed (m/s), or the program line of the first move without one.
    ///
    /// # Errors
    ///
    /// The line (1-based) of the first move before the program's first `F`.
    pub fn complete(&self) -> Result<Vec<f64>, usize> {
        self.feeds
            .iter()
            .zip(&self.lines)
            .map(|(f, line)| f.ok_or(*line))
            .collect()
    }

    /// The feed cap (m/s) at parameter `lambda` of segment `k` of `curve`, the program's
    /// blended polyline: the move's feed on a straight piece, the smaller of the two
    /// moves' feeds on a corner's blend (module docs); None where no feed is given.
    #[must_use]
    pub fn cap_at<const P: usize>(&self, curve: &BlendedPolyline<P>, k: usize, lambda: f64) -> Option<f64> {
        let legs = self.feeds.len();
        if legs == 0 {
            return None;
        }
        let feed = |leg: usize| self.feeds.get(leg).copied().flatten();
        if let Some(blend) = curve.segment_blend(k) {
            let w = blend.waypoint;
            let incoming = if w == 0 { legs - 1 } else { w - 1 };
            let outgoing = w % legs;
            return match (feed(incoming), feed(outgoing)) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
        }
        let polyline = curve.polyline();
        let total = polyline.length();
        let lambda = if curve.is_closed() {
            lambda.rem_euclid(total)
        } else {
            lambda
        };
        let leg = polyline
            .legs()
            .partition_point(|l| l.lambda_start <= lambda)
            .clamp(1, legs)
            - 1;
        feed(leg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::gcode::parse;
    use crate::path::polyline::Polyline;

    /// A square, 0.1 m a side, its sides at 600, 1200, 600 and 300 mm/min.
    fn square() -> (BlendedPolyline<3>, ProgramFeeds) {
        let program = "G1 X100 F600\nY100 F1200\nX0 F600\nY0 F300\n";
        let toolpath = parse(program).expect("parses");
        let polyline = Polyline::new(&toolpath.points, true).expect("a polyline");
        let legs = polyline.legs().len();
        let curve = BlendedPolyline::new(polyline, 1e-3).expect("blended");
        (curve, ProgramFeeds::new(&toolpath, legs))
    }

    #[test]
    fn each_move_keeps_its_feed_and_a_corner_the_slower_one() {
        let (curve, feeds) = square();
        assert_eq!(feeds.complete(), Ok(vec![0.01, 0.02, 0.01, 0.005]));
        let mut seen = Vec::new();
        for k in 0..curve.segment_count() {
            let (a, b) = curve.domain(k);
            let cap = feeds.cap_at(&curve, k, 0.5 * (a + b)).expect("a feed");
            seen.push((curve.segment_blend(k).map(|b| b.waypoint), cap));
        }
        // Straight pieces at their move's feed; the blends at the smaller neighbour.
        let straight: Vec<f64> = seen.iter().filter(|(b, _)| b.is_none()).map(|x| x.1).collect();
        assert_eq!(straight, vec![0.01, 0.02, 0.01, 0.005]);
        for (blend, cap) in seen.iter().filter_map(|(b, c)| b.map(|b| (b, *c))) {
            let expected = match blend {
                1 => 0.01,  // 600 → 1200
                2 => 0.01,  // 1200 → 600
                3 => 0.005, // 600 → 300
                0 => 0.005, // 300 → 600 (the closing corner)
                _ => unreachable!(),
            };
            assert_eq!(cap, expected, "the blend of waypoint {blend}");
        }
    }

    #[test]
    fn a_move_before_the_first_feed_is_named_by_its_line() {
        let toolpath = parse("G1 X10\nG1 Y10 F100\n").expect("parses");
        let feeds = ProgramFeeds::new(&toolpath, 2);
        assert!(feeds.any());
        assert_eq!(feeds.complete(), Err(1));
        let none = ProgramFeeds::new(&parse("G1 X10\nY10\n").expect("parses"), 2);
        assert!(!none.any());
    }
}
