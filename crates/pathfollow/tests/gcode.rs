//! The G-code-like path source (`path::gcode`) and `kind = "gcode"` path tables: the
//! sample program data/square.nc, modal axes and feeds, inch units, incremental moves, and
//! errors with their exact line and column.

use std::path::{Path, PathBuf};

use pathfollow::path::file::PathByDimension;
use pathfollow::path::gcode::{GcodeError, Toolpath, parse};
use pathfollow::path::{Curve, TubeMap};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
}

fn close(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
}

fn points(t: &Toolpath) -> Vec<[f64; 3]> {
    t.points.iter().map(|p| [p.x, p.y, p.z]).collect()
}

fn error(program: &str) -> GcodeError {
    parse(program).expect_err("an error")
}

#[test]
fn the_square_program_is_read_in_metres_with_its_feeds() {
    let text = std::fs::read_to_string(data().join("square.nc")).expect("square.nc");
    let t = parse(&text).expect("square");
    let want = [
        [0.45, -0.02, 0.2],
        [0.49, -0.02, 0.2],
        [0.49, 0.02, 0.2],
        [0.45, 0.02, 0.2],
        [0.45, -0.02, 0.2],
    ];
    let got = points(&t);
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!(close(g, w), "{got:?}");
    }
    // F600 mm/min = 0.01 m/s (modal), then F1200 = 0.02 m/s.
    let feeds: Vec<f64> = t.feeds.iter().map(|f| f.expect("a feed")).collect();
    assert!(close(&feeds, &[0.01, 0.01, 0.01, 0.02]), "{feeds:?}");
    // The start point from the rapid on line 5; the moves on lines 7, 8, 10, 11.
    assert_eq!(t.lines, [5, 7, 8, 10, 11]);
    assert!(t.returns_to_start());
    let closed = t.polyline(true).expect("polyline");
    assert_eq!(closed.segment_count(), 4);
    assert_eq!(closed.corners().len(), 4);
}

#[test]
fn axes_and_feed_are_modal_and_units_convert() {
    let t = parse("G1 X1 Y2 Z3\nX4\nY5 F100\nG1 Z3\nZ6").expect("modal");
    assert_eq!(
        points(&t),
        [
            [0.0, 0.0, 0.0],
            [1e-3, 2e-3, 3e-3],
            [4e-3, 2e-3, 3e-3],
            [4e-3, 5e-3, 3e-3],
            [4e-3, 5e-3, 6e-3]
        ]
    );
    // A move that does not move (G1 Z3) is dropped with its feed.
    assert_eq!(t.feeds.len(), 4);
    assert_eq!(t.feeds[..2], [None, None]);
    assert!((t.feeds[3].unwrap() - 100e-3 / 60.0).abs() < 1e-15);
    // Inches: G20 X1 = 25.4 mm; F10 in/min.
    let t = parse("g20 g0 x0 y0\ng1 x1 f10\nG21 Y10").expect("inch");
    assert!(close(&points(&t)[1], &[0.0254, 0.0, 0.0]));
    assert!(close(&points(&t)[2], &[0.0254, 0.01, 0.0]));
    assert!((t.feeds[0].unwrap() - 10.0 * 0.0254 / 60.0).abs() < 1e-15);
    // Incremental, comments, N numbers, words without spaces, a trailing retract.
    let t = parse("N1 G0 X10 Y10 (start)\nN2 G91 G1X5Y-5 ; move\n\nN3 X-5 (back) Y5\nG0 Z50\nM30")
        .expect("incremental");
    assert!(close(&points(&t)[1], &[0.015, 0.005, 0.0]), "{:?}", points(&t));
    assert!(close(&points(&t)[2], &[0.01, 0.01, 0.0]));
    assert_eq!(t.points.len(), 3);
}

#[test]
fn errors_give_the_line_and_the_column_of_the_word() {
    let cases: [(&str, usize, usize, &str); 12] = [
        ("G0 X0\nG1 X1.2.3 Y0", 2, 4, "`1.2.3` is not a number"),
        (
            "G0 X0 Y0\n(arc)\n  G2 X1 Y1 I1 J0",
            3,
            3,
            "arcs are not supported",
        ),
        ("G1 X Y2", 1, 4, "`X` has no number"),
        ("G1 X1 #5", 1, 7, "`#` does not start a word"),
        ("G1 X1\nG1 A5", 2, 4, "the word A is not supported"),
        ("G1 X1 G40", 1, 7, "`G40` is not supported"),
        ("X1 Y1", 1, 1, "without a motion mode"),
        ("G1 X1 X2", 1, 7, "X is given twice"),
        ("G1 X1 F-5", 1, 7, "feed must be positive"),
        ("G1 X1 (open", 1, 7, "not closed"),
        (
            "G0 X1\nG1 X2\nG0 X3\nG1 X4",
            3,
            1,
            "a rapid (G0) between cutting moves splits the path",
        ),
        ("G0 X1 G1 X2", 1, 7, "a second motion word"),
    ];
    for (program, line, column, needle) in cases {
        let e = error(program);
        println!("{program:?} → {e}");
        assert_eq!((e.line, e.column), (line, column), "{program:?}: {e}");
        assert!(e.message.contains(needle), "{program:?}: {e}");
        assert!(
            e.to_string()
                .starts_with(&format!("line {line}, column {column}: "))
        );
    }
    let e = error("G0 X1\n(nothing cut)\n");
    assert!(e.message.contains("no cutting move"), "{e}");
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn gcode_path_tables_read_the_program_relative_to_their_file() {
    let dir = std::env::temp_dir().join(format!("pathfollow-gcode-{}", std::process::id()));
    let square = std::fs::read_to_string(data().join("square.nc")).expect("square.nc");
    write(&dir.join("programs"), "square.nc", &square);
    let loaded = pathfollow::path::file::load(&write(
        &dir,
        "square.toml",
        "[path]\nkind = \"gcode\"\nprogram = \"programs/square.nc\"\ncorner_tolerance = 0.0005\n",
    ))
    .expect("square");
    let PathByDimension::P3(path) = &loaded.path else {
        panic!("G-code is in R^3");
    };
    assert!(path.curve().is_closed(), "square.nc ends where it starts");
    assert_eq!(path.curve().blended(), Some(true));
    assert_eq!(path.curve().segment_count(), 8);
    println!(
        "square.nc: length {:.6} m, frame {:?}",
        path.length(),
        path.frame_report().kind
    );
    assert!(path.length() > 0.155 && path.length() < 0.16);

    write(
        &dir,
        "arc.nc",
        "G21 G90\nG0 X0 Y0 Z200\nG1 X10\n  G3 X20 Y10 R10\n",
    );
    write(&dir, "back.nc", "G0 X0 Y0 Z200\nG1 X10\nG1 X5\n");
    let cases = [
        (
            "program = \"arc.nc\"",
            "path.program",
            "arc.nc: line 4, column 3: `G3`: arcs are not supported",
        ),
        ("program = \"missing.nc\"", "path.program", "not found"),
        (
            "program = \"back.nc\"",
            "path.program",
            "line 2 (point 1 of the path)",
        ),
        (
            "program = \"arc.nc\"\ncorner_tolerance = 0.0",
            "path.corner_tolerance",
            "positive",
        ),
        (
            "program = \"arc.nc\"\nwaypoints = [[0.0, 0.0, 0.0]]",
            "path.waypoints",
            "does not apply",
        ),
        ("corners = \"blend\"", "path.program", "missing"),
    ];
    for (keys, key, needle) in cases {
        let file = write(&dir, "p.toml", &format!("[path]\nkind = \"gcode\"\n{keys}\n"));
        let e = pathfollow::path::file::load(&file).unwrap_err();
        println!("{e}");
        assert_eq!(e.key, key, "{e}");
        assert!(e.message.contains(needle), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
