//! The figures and report.html: files exist, PNGs decode at their size and are not blank,
//! text is drawn with the embedded font, SVGs are well-formed and carry the series,
//! report.html is self-contained, and interrupted writes leave no complete-looking file.

mod common;

use std::path::Path;

use pathfollow_report::atomic::{write_atomic, write_atomic_with};
use pathfollow_report::{Figure, ReportOptions, RunRecord, render_png, render_svg, write_report};

struct Png {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

fn decode_png(bytes: &[u8]) -> Png {
    let decoder = png::Decoder::new(bytes);
    let mut reader = decoder.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    Png {
        width: info.width,
        height: info.height,
        rgb: buf,
    }
}

/// Fraction of pixels in rows `rows` that are not (near) white, and how many are dark.
fn ink(p: &Png, rows: std::ops::Range<u32>) -> (f64, usize) {
    let (mut non_white, mut dark, mut total) = (0usize, 0usize, 0usize);
    for y in rows {
        for x in 0..p.width {
            let i = 3 * (y * p.width + x) as usize;
            let px = &p.rgb[i..i + 3];
            total += 1;
            if px.iter().any(|&c| c < 240) {
                non_white += 1;
            }
            if px.iter().all(|&c| c < 100) {
                dark += 1;
            }
        }
    }
    (non_white as f64 / total as f64, dark)
}

fn svg_texts(doc: &roxmltree::Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            n.descendants()
                .filter(|c| c.is_text())
                .filter_map(|c| c.text())
                .collect::<String>()
                .trim()
                .to_string()
        })
        .collect()
}

/// The largest number of points of one `<polyline>`.
fn longest_polyline(doc: &roxmltree::Document) -> usize {
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter_map(|n| n.attribute("points"))
        .map(|p| p.split_whitespace().count())
        .max()
        .unwrap_or(0)
}

fn expected_labels(f: Figure) -> &'static [&'static str] {
    match f {
        Figure::Output3d => &["path", "output y", "start", "arm (snapshots)", "base every 1.5 s"],
        Figure::TopView => &["path", "output y", "x (m)", "y (m)", "base every 1.5 s"],
        Figure::TransformedStates => &[
            "η₁ (m)",
            "η₂ (m/s)",
            "ξ₁ (mm)",
            "ξ₂ (mm/s)",
            "η₂ reference",
            "ξ₁¹",
            "ξ₁²",
        ],
        Figure::JointAngles => &[
            "waist q1 (deg)",
            "elbow q3 (deg)",
            "limit",
            "preferred range",
            "t (s)",
        ],
        Figure::Inputs => &["u1 (% duty)", "u2 (% duty)", "applied", "commanded", "limit"],
        Figure::Algorithm1 => &["k*", "λ*", "iterations", "t (s)"],
        Figure::OrientationError => &["error (mrad)", "held components (mrad)", "t (s)"],
    }
}

fn check_dir(dir: &Path, record: &RunRecord, labels: bool) {
    for &f in Figure::ALL.iter().filter(|f| f.applies(record)) {
        let png = std::fs::read(dir.join(format!("{}.png", f.stem()))).expect("PNG exists");
        let p = decode_png(&png);
        assert_eq!((p.width, p.height), f.size(record), "{}", f.stem());
        let (frac, _) = ink(&p, 0..p.height);
        assert!(
            frac > 0.01 && frac < 0.9,
            "{}: {frac:.4} of the pixels inked",
            f.stem()
        );
        // The title (top band) is text: drawn only if the embedded font works.
        let (_, dark) = ink(&p, 0..40);
        assert!(dark > 100, "{}: {dark} dark pixels in the title band", f.stem());

        let svg = std::fs::read_to_string(dir.join(format!("{}.svg", f.stem()))).expect("SVG exists");
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{}: bad SVG: {e}", f.stem()));
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        assert_eq!(
            root.attribute("width"),
            Some(f.size(record).0.to_string().as_str())
        );
        assert_eq!(
            root.attribute("height"),
            Some(f.size(record).1.to_string().as_str())
        );
        let texts = svg_texts(&doc);
        if labels {
            for l in expected_labels(f) {
                assert!(
                    texts.iter().any(|t| t == l),
                    "{}: no text `{l}` in {texts:?}",
                    f.stem()
                );
            }
        }
        assert!(
            texts.iter().any(|t| t.contains(&record.scenario)),
            "{}: no title",
            f.stem()
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn every_figure_of_a_mobile_manipulator_is_written_and_complete() {
    let record = common::synthetic_mobile();
    let dir = tempfile::tempdir().unwrap();
    let files = write_report(&record, dir.path(), &ReportOptions::default()).unwrap();
    // Every figure but the pose paths' orientation error.
    let applying: Vec<Figure> = Figure::ALL
        .iter()
        .copied()
        .filter(|f| f.applies(&record))
        .collect();
    assert_eq!(applying.len(), Figure::ALL.len() - 1);
    assert!(!Figure::OrientationError.applies(&record));
    assert_eq!(files.plots.len(), 2 * applying.len());
    check_dir(dir.path(), &record, true);

    // The series are in the SVGs with every step (400 < the 2000-point decimation).
    for f in [
        Figure::Output3d,
        Figure::TopView,
        Figure::JointAngles,
        Figure::TransformedStates,
    ] {
        let svg = std::fs::read_to_string(dir.path().join(format!("{}.svg", f.stem()))).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        assert!(
            longest_polyline(&doc) >= common::STEPS,
            "{}: {}",
            f.stem(),
            longest_polyline(&doc)
        );
    }
    // Base snapshots every 1.5 s over 20 s: 14 footprints (closed 5-point polylines) in
    // the top view, in the base's colour.
    let top = std::fs::read_to_string(dir.path().join("top_view.svg")).unwrap();
    let doc = roxmltree::Document::parse(&top).unwrap();
    let footprints = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .filter(|n| n.attribute("stroke") == Some("#2CA02C"))
        .filter(|n| {
            n.attribute("points")
                .is_some_and(|p| p.split_whitespace().count() == 5)
        })
        .count();
    assert_eq!(footprints, 14, "base footprints in the top view");

    let html = std::fs::read_to_string(&files.html).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    for f in &applying {
        assert!(
            html.contains(&format!("id=\"fig-{}\"", f.stem())),
            "{} missing",
            f.stem()
        );
    }
    assert_eq!(html.matches("<svg").count(), applying.len());
    // Self-contained: nothing fetched from elsewhere.
    assert!(!html.contains("src=\"http"), "external script");
    assert!(!html.contains("href=\"http"), "external link");
    assert!(!html.contains("<link"), "external stylesheet");
    // User text is escaped; the JSON cannot close its script element.
    assert!(html.contains("A synthetic mobile manipulator &lt;test&gt; &amp; its base"));
    assert!(!html.contains("<b>not markup</b>"));
    assert_eq!(html.matches("</script>").count(), 3, "run-data, three.js, viewer");
    assert!(html.contains("<th>measures.cross_track.rms_after</th><td class=\"v\">0.0012</td>"));
}

#[test]
fn a_real_s3_run_makes_a_consistent_record_and_report() {
    let record = common::s3_record(3.0);
    record.validate().unwrap();
    let steps = record.series.len();
    assert_eq!(steps, 150);
    // The stick figure's tool point is the logged output y = h(q) (same kinematics).
    let scene = record.scene.as_ref().unwrap();
    assert_eq!(scene.frames.len(), steps);
    let y = record.output_trace();
    for (k, f) in scene.frames.iter().enumerate() {
        let tool = f.arm.last().unwrap();
        for a in 0..3 {
            assert!((tool[a] - y[k][a]).abs() < 1e-9, "step {k} axis {a}");
        }
    }
    // Closed path, 14 segments × 20 points.
    assert!(record.path_closed);
    assert_eq!(record.path.len(), 14 * 20);
    for name in [
        "t",
        "q3",
        "qd0",
        "y2",
        "u_cmd3",
        "u0",
        "eta1",
        "xi1_2",
        "segment",
        "lambda",
        "iterations",
    ] {
        assert!(record.series.get(name).is_some(), "column {name}");
    }
    assert_eq!(record.joints[3].preferred, Some((0.0, 45f64.to_radians())));
    let dir = tempfile::tempdir().unwrap();
    write_report(&record, dir.path(), &ReportOptions::default()).unwrap();
    check_dir(dir.path(), &record, false);
}

#[test]
fn text_is_drawn_with_the_embedded_font_and_no_system_font_backend() {
    // Two records differing only in the name in the title: the title band differs, so
    // glyphs are really drawn (plotters' ab_glyph backend errs if no font is registered).
    let a = common::synthetic_mobile();
    let mut b = a.clone();
    b.scenario = "other name".into();
    let o = ReportOptions::default();
    let pa = decode_png(&render_png(Figure::Algorithm1, &a, &o).unwrap());
    let pb = decode_png(&render_png(Figure::Algorithm1, &b, &o).unwrap());
    let title = 3 * 40 * pa.width as usize;
    let diff = pa.rgb[..title]
        .iter()
        .zip(&pb.rgb[..title])
        .filter(|(x, y)| x != y)
        .count();
    assert!(diff > 200, "title pixels differing: {diff}");
    assert_eq!(pa.rgb[title..], pb.rgb[title..], "only the title differs");

    // No system-font backend in the build: plotters without `ttf` (which would take
    // precedence over the registered font and need fontconfig), so no font-kit at all.
    let manifest = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml")).unwrap();
    let plotters_line = manifest.lines().find(|l| l.starts_with("plotters")).unwrap();
    assert!(
        plotters_line.contains("default-features = false"),
        "{plotters_line}"
    );
    assert!(!manifest.contains("\"ttf\""));
    let lock =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../Cargo.lock")).unwrap();
    for banned in [
        "name = \"font-kit\"",
        "name = \"yeslogic-fontconfig-sys\"",
        "name = \"servo-fontconfig\"",
    ] {
        assert!(
            !lock.contains(banned),
            "{banned} in Cargo.lock: some crate enables plotters' ttf feature"
        );
    }
    assert!(lock.contains("name = \"ab_glyph\""));
}

#[test]
fn svg_is_well_formed_with_unicode_and_markup_in_names() {
    let mut r = common::synthetic_mobile();
    r.scenario = "a<b>&\"c\" η".into();
    let svg = render_svg(Figure::JointAngles, &r, &ReportOptions::default()).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert!(svg_texts(&doc).iter().any(|t| t.contains("a<b>&\"c\" η")));
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Whether `name` is a temporary file of the atomic write of `target`:
/// `.TARGET.XXXXXX.partial`, hidden and without `target`'s extension at its end.
fn is_temporary_of(name: &str, target: &str) -> bool {
    name.strip_prefix(&format!(".{target}."))
        .and_then(|rest| rest.strip_suffix(".partial"))
        .is_some_and(|random| !random.is_empty())
}

/// Env var that makes [`killed_writer`] act: the directory it writes `report.html` into.
const KILLED_WRITER_DIR: &str = "PATHFOLLOW_TEST_KILLED_WRITER_DIR";

/// Not a test of its own: the child process of
/// `interrupted_writes_leave_no_complete_looking_file`, which dies half-way through a write
/// (`process::exit` runs no destructor, as no code runs on SIGKILL). Does nothing unless
/// the variable is set.
#[test]
fn killed_writer() {
    let Ok(dir) = std::env::var(KILLED_WRITER_DIR) else {
        return;
    };
    let _ = write_atomic_with(&Path::new(&dir).join("report.html"), |f| {
        use std::io::Write;
        f.write_all(b"<!DOCTYPE html>partial")?;
        f.sync_all()?;
        std::process::exit(9)
    });
}

#[test]
fn interrupted_writes_leave_no_complete_looking_file() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("report.html");
    // A write that fails half-way: no target, no temporary.
    let err = write_atomic_with(&target, |f| {
        use std::io::Write;
        f.write_all(b"<!DOCTYPE html><html><body>half")?;
        Err(std::io::Error::other("interrupted"))
    });
    assert!(err.is_err());
    assert!(names_in(dir.path()).is_empty(), "{:?}", names_in(dir.path()));
    // A panic inside the write unwinds through the temporary file, which removes it.
    let t2 = target.clone();
    let r = std::panic::catch_unwind(move || {
        let _ = write_atomic_with(&t2, |f| {
            use std::io::Write;
            f.write_all(b"<!DOCTYPE html>partial")?;
            panic!("killed");
        });
    });
    assert!(r.is_err());
    assert!(names_in(dir.path()).is_empty(), "{:?}", names_in(dir.path()));
    // A process killed while writing leaves only its hidden temporary
    // `.report.html.XXXXXX.partial`, never `report.html`.
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "killed_writer", "--test-threads", "1"])
        .env(KILLED_WRITER_DIR, dir.path())
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(9), "the child did not die inside the write");
    let names = names_in(dir.path());
    assert_eq!(names.len(), 1, "{names:?}");
    assert!(is_temporary_of(&names[0], "report.html"), "{names:?}");
    std::fs::remove_file(dir.path().join(&names[0])).unwrap();
    // An old complete file stays whole until the new one replaces it in one rename.
    write_atomic(&target, b"old").unwrap();
    assert!(write_atomic_with(&target, |_| Err(std::io::Error::other("x"))).is_err());
    assert_eq!(std::fs::read(&target).unwrap(), b"old");
    write_atomic(&target, b"new").unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"new");
    assert_eq!(names_in(dir.path()), ["report.html"]);
    // Figures too: while a PNG is written its temporary keeps no `.png` ending a viewer
    // would pick up.
    let mut during = Vec::new();
    write_atomic_with(&dir.path().join("inputs.png"), |_| {
        during = names_in(dir.path());
        Ok(())
    })
    .unwrap();
    assert_eq!(during.len(), 2, "{during:?}");
    assert!(is_temporary_of(&during[0], "inputs.png"), "{during:?}");
    assert!(!during[0].ends_with(".png"));
    assert_eq!(names_in(dir.path()), ["inputs.png", "report.html"]);
}

/// The file is as readable as one `File::create` makes (0o666 less the umask), not
/// owner-only as a bare `tempfile` would leave it.
#[cfg(unix)]
#[test]
fn atomic_writes_get_the_permissions_of_a_created_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let created = dir.path().join("created");
    std::fs::File::create(&created).unwrap();
    let written = dir.path().join("summary.json");
    write_atomic(&written, b"{}").unwrap();
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&written), mode(&created));
}

#[test]
fn inconsistent_records_are_rejected() {
    let good = common::synthetic_mobile();
    let mut r = good.clone();
    r.series.columns[1].values.pop();
    assert!(
        write_report(&r, Path::new("/nonexistent/x"), &ReportOptions::default())
            .unwrap_err()
            .to_string()
            .contains("column `y0` has 399 values")
    );
    let mut r = good.clone();
    r.series.columns.retain(|c| c.name != "t");
    assert!(r.validate().unwrap_err().to_string().contains("no column `t`"));
    let mut r = good.clone();
    r.joints[0].column = "q9".into();
    assert!(
        r.validate()
            .unwrap_err()
            .to_string()
            .contains("`q9` has no column")
    );
    let mut r = good.clone();
    r.inputs[0].min = 60.0;
    assert!(r.validate().unwrap_err().to_string().contains("limits of `u0`"));
    let mut r = good.clone();
    r.scene.as_mut().unwrap().frames[3].arm.pop();
    assert!(
        r.validate()
            .unwrap_err()
            .to_string()
            .contains("has 3 arm points, the first has 4")
    );
    let mut r = good;
    r.path[5][2] = f64::NAN;
    assert!(r.validate().is_err());
}
