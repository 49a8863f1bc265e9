//! A G-code-like program as a path source: the straight cutting moves of a program, read
//! into a [`Toolpath`] and then a [`Polyline`] in R³ (metres), whose corners can be
//! blended ([`super::blend`]).
//!
//! # What is read
//!
//! One block per line; words are a letter and a number (`X12.5`, `G01`), letters in
//! either case, spaces between words optional.
//!
//! * `G0`/`G00` (rapid) and `G1`/`G01` (cutting move), modal: a block with axis words and
//!   no motion word repeats the last one.
//! * `X`, `Y`, `Z`: the end point, modal per axis (a missing axis keeps its value);
//!   absolute (`G90`, the default) or incremental (`G91`).
//! * `G21` (millimetres, the default) and `G20` (inches); the output is in metres.
//! * `F`: the feed in units per minute (mm/min, or in/min after `G20`), modal, stored per
//!   cutting move in m/s; it must be positive.
//! * `G17` (the XY plane) and `G94` (feed per minute) are accepted and change nothing:
//!   they are the only plane and feed mode there are.
//! * `N` line numbers, `M` words (spindle, coolant, program end), `S` (spindle speed) and
//!   `T` (tool) are ignored: they do not move the tool. A line holding only `%` (a
//!   program's start/end mark) is ignored.
//! * Comments in parentheses (within a line) and from `;` to the end of the line; blank
//!   lines.
//!
//! Everything else is an error [`GcodeError`] with the line and the column (1-based, in
//! characters) of the offending word: arcs (`G2`, `G3` and their `I J K R` words) — "arcs
//! are not supported" —, any other G-code, other letters (`A`, `B`, `C`, `P`, `Q`, …),
//! malformed numbers (`X1.2.3`), a letter without a number (`X`), characters that do not
//! start a word (`#`, `=`), an axis twice in one block, two motion words in one block.
//!
//! # The toolpath
//!
//! The tool starts at the program origin (0, 0, 0); rapids before the first cutting move
//! only move the start point. [`Toolpath::points`] is that start point followed by the end
//! of every cutting move, [`Toolpath::feeds`] the feed of each move. A move that does not
//! move the tool is dropped. Rapids after the last cutting move (a retract) are ignored;
//! a rapid that moves the tool between two cutting moves is an error — "a rapid (G0)
//! between cutting moves splits the path; one path per file" — since the path follower
//! follows one path.

use super::curve::Vector;
use super::error::PathError;
use super::polyline::Polyline;

/// Metres per millimetre and per inch.
const MM: f64 = 1e-3;
const INCH: f64 = 25.4e-3;

/// A problem in a G-code program, at a line and column (both 1-based; the column of the
/// offending word's letter, in characters).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {message}")]
pub struct GcodeError {
    /// Line number (1-based).
    pub line: usize,
    /// Column of the offending word (1-based, in characters).
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

/// The cutting moves of a program.
#[derive(Debug, Clone, PartialEq)]
pub struct Toolpath {
    /// The start point, then the end of every cutting move (m); no two consecutive
    /// points are equal.
    pub points: Vec<Vector<3>>,
    /// The feed of the move into `points[i + 1]` (m/s), `None` before any `F` word;
    /// one per move, so one fewer than the points.
    pub feeds: Vec<Option<f64>>,
    /// The program line each point comes from (the start point: the line of the rapid
    /// that placed it, or of the first cutting move).
    pub lines: Vec<usize>,
}

impl Toolpath {
    /// Whether the last point is the first (within 1 nm): the program returns to its start.
    pub fn returns_to_start(&self) -> bool {
        match (self.points.first(), self.points.last()) {
            (Some(a), Some(b)) => self.points.len() > 2 && (a - b).norm() <= 1e-9,
            _ => false,
        }
    }

    /// The polyline through the points (closed when asked; a last point equal to the
    /// first is then dropped).
    ///
    /// # Errors
    ///
    /// What [`Polyline::new`] reports; its waypoint indices are those of
    /// [`Toolpath::points`] (and of [`Toolpath::lines`]).
    pub fn polyline(&self, closed: bool) -> Result<Polyline<3>, PathError> {
        Polyline::new(&self.points, closed)
    }
}

/// One word: its letter (upper case), its number as written, its value, its column.
#[derive(Debug, Clone, Copy)]
struct Word<'a> {
    letter: char,
    text: &'a str,
    value: f64,
    column: usize,
}

/// The strict number syntax: optional sign, digits, optional point and digits, at least
/// one digit.
fn number(text: &str) -> Option<f64> {
    let body = text.strip_prefix(['+', '-']).unwrap_or(text);
    let (int, frac) = body.split_once('.').unwrap_or((body, ""));
    let digits = |s: &str| s.chars().all(|c| c.is_ascii_digit());
    if (int.is_empty() && frac.is_empty()) || !digits(int) || !digits(frac) {
        return None;
    }
    text.parse().ok()
}

/// The words of one line, comments removed.
fn words(line: usize, text: &str) -> Result<Vec<Word<'_>>, GcodeError> {
    let err = |column: usize, message: String| GcodeError {
        line,
        column,
        message,
    };
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let (at, c) = chars[i];
        let column = i + 1;
        if c.is_whitespace() {
            i += 1;
        } else if c == ';' {
            break;
        } else if c == '(' {
            match chars[i..].iter().position(|&(_, c)| c == ')') {
                Some(close) => i += close + 1,
                None => {
                    return Err(err(
                        column,
                        "a comment opened with `(` is not closed on this line".into(),
                    ));
                }
            }
        } else if c == ')' {
            return Err(err(column, "`)` without an opening `(`".into()));
        } else if c.is_ascii_alphabetic() {
            let start = i + 1;
            let mut end = start;
            while end < chars.len() && matches!(chars[end].1, '0'..='9' | '.' | '+' | '-') {
                end += 1;
            }
            let from = chars.get(start).map_or(text.len(), |&(b, _)| b);
            let to = chars.get(end).map_or(text.len(), |&(b, _)| b);
            let digits = &text[from..to];
            let letter = c.to_ascii_uppercase();
            if digits.is_empty() {
                return Err(err(
                    column,
                    format!("`{c}` has no number: a word is a letter and a number, e.g. `{letter}10`"),
                ));
            }
            let Some(value) = number(digits) else {
                return Err(err(column, format!("`{c}{digits}`: `{digits}` is not a number")));
            };
            out.push(Word {
                letter,
                text: &text[at..to],
                value,
                column,
            });
            i = end;
        } else {
            return Err(err(
                column,
                format!("`{c}` does not start a word (a letter and a number, e.g. `X10`)"),
            ));
        }
    }
    Ok(out)
}

/// The motion mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Motion {
    Rapid,
    Cut,
}

/// Parses a program (see the module docs).
///
/// # Errors
///
/// The first problem, with its line and column; a program without a cutting move is an
/// error at its last line.
pub fn parse(program: &str) -> Result<Toolpath, GcodeError> {
    let mut unit = MM;
    let mut incremental = false;
    let mut motion: Option<Motion> = None;
    let mut feed: Option<f64> = None;
    let mut position = Vector::<3>::zeros();
    let mut start_line: Option<usize> = None;
    let mut path = Toolpath {
        points: Vec::new(),
        feeds: Vec::new(),
        lines: Vec::new(),
    };
    // A rapid that moved the tool after cutting began: an error if another cut follows.
    let mut pending_rapid: Option<(usize, usize)> = None;
    let mut last_line = 0;
    for (index, text) in program.lines().enumerate() {
        let line = index + 1;
        last_line = line;
        if text.trim() == "%" {
            continue;
        }
        let err = |column: usize, message: String| GcodeError {
            line,
            column,
            message,
        };
        let mut block_motion: Option<(Motion, usize)> = None;
        let mut axes: [Option<(f64, usize)>; 3] = [None; 3];
        let mut block_feed: Option<(f64, usize)> = None;
        for w in words(line, text)? {
            match w.letter {
                'G' => {
                    let code = (w.value.fract() == 0.0 && w.value >= 0.0).then_some(w.value as u32);
                    let set_motion = |m: Motion, block: &mut Option<(Motion, usize)>| match block {
                        Some((_, c)) => Err(err(
                            w.column,
                            format!(
                                "a second motion word `{}` in the block (the first at column {c})",
                                w.text
                            ),
                        )),
                        None => {
                            *block = Some((m, w.column));
                            Ok(())
                        }
                    };
                    match code {
                        Some(0) => set_motion(Motion::Rapid, &mut block_motion)?,
                        Some(1) => set_motion(Motion::Cut, &mut block_motion)?,
                        Some(2 | 3) => {
                            return Err(err(
                                w.column,
                                format!(
                                    "`{}`: arcs are not supported; approximate the arc by G1 moves (straight segments)",
                                    w.text
                                ),
                            ));
                        }
                        Some(20) => unit = INCH,
                        Some(21) => unit = MM,
                        Some(90) => incremental = false,
                        Some(91) => incremental = true,
                        Some(17 | 94) => {}
                        _ => {
                            return Err(err(
                                w.column,
                                format!(
                                    "`{}` is not supported (supported: G0, G1, G17, G20, G21, G90, G91, G94)",
                                    w.text
                                ),
                            ));
                        }
                    }
                }
                'X' | 'Y' | 'Z' => {
                    let i = (w.letter as u8 - b'X') as usize;
                    if let Some((_, c)) = axes[i] {
                        return Err(err(
                            w.column,
                            format!("{} is given twice in the block (first at column {c})", w.letter),
                        ));
                    }
                    axes[i] = Some((w.value, w.column));
                }
                'F' => block_feed = Some((w.value, w.column)),
                'N' | 'M' | 'S' | 'T' => {}
                'I' | 'J' | 'K' | 'R' => {
                    return Err(err(
                        w.column,
                        format!(
                            "`{}`: arcs are not supported (an arc's centre or radius word)",
                            w.text
                        ),
                    ));
                }
                _ => {
                    return Err(err(
                        w.column,
                        format!(
                            "`{}`: the word {} is not supported (words: G, X, Y, Z, F; N, M, S, T are ignored)",
                            w.text, w.letter
                        ),
                    ));
                }
            }
        }
        // Units and distance mode of the block are in force for its numbers.
        if let Some((f, column)) = block_feed {
            if !(f > 0.0 && f.is_finite()) {
                return Err(err(column, format!("the feed must be positive, got F{f}")));
            }
            feed = Some(f * unit / 60.0);
        }
        if let Some((m, _)) = block_motion {
            motion = Some(m);
        }
        let Some(first_axis) = axes.iter().flatten().map(|&(_, c)| c).min() else {
            continue;
        };
        let Some(mode) = motion else {
            return Err(err(
                first_axis,
                "axis words without a motion mode: give G0 or G1 first".into(),
            ));
        };
        let mut target = position;
        for (i, a) in axes.iter().enumerate() {
            if let Some((v, column)) = *a {
                let v = v * unit;
                target[i] = if incremental { target[i] + v } else { v };
                if !target[i].is_finite() {
                    return Err(err(column, "the coordinate is not a finite number".into()));
                }
            }
        }
        let column = block_motion.map_or(first_axis, |(_, c)| c);
        match mode {
            Motion::Rapid => {
                if path.points.is_empty() {
                    start_line = Some(line);
                } else if target != position {
                    pending_rapid.get_or_insert((line, column));
                }
            }
            Motion::Cut => {
                if let Some((line, column)) = pending_rapid {
                    return Err(GcodeError {
                        line,
                        column,
                        message: "a rapid (G0) between cutting moves splits the path; one path per file"
                            .into(),
                    });
                }
                if path.points.is_empty() {
                    path.points.push(position);
                    path.lines.push(start_line.unwrap_or(line));
                }
                if target != position {
                    path.points.push(target);
                    path.lines.push(line);
                    path.feeds.push(feed);
                }
            }
        }
        position = target;
    }
    if path.points.len() < 2 {
        return Err(GcodeError {
            line: last_line.max(1),
            column: 1,
            message: "the program has no cutting move (G1) that moves the tool".into(),
        });
    }
    Ok(path)
}
