//! `pathfollow compare S1 S1-pd`: the table has a row per run with exactly the measures
//! each run's own `summary.json` (from `pathfollow run`) has, and the overlays are drawn.

use std::path::Path;
use std::process::{Command, Output};

fn pathfollow(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("runs")
}

#[test]
fn compare_tables_the_measures_of_each_run_and_overlays_them() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("cmp");
    let o = pathfollow(&["compare", "S1", "S1-pd", "--duration", "7", "--log"], &dir);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("| S1 |") && stdout.contains("| S1-pd |"),
        "{stdout}"
    );
    for f in [
        "cross_track.png",
        "cross_track.svg",
        "top_view.png",
        "top_view.svg",
    ] {
        assert!(std::fs::metadata(dir.join(f)).expect(f).len() > 1000, "{f}");
    }
    let svg = std::fs::read_to_string(dir.join("cross_track.svg")).expect("svg");
    assert!(
        svg.contains("\nS1\n") && svg.contains("\nS1-pd\n"),
        "both runs in the legend"
    );

    let csv = std::fs::read_to_string(dir.join("compare.csv")).expect("compare.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2, "{csv}");

    for (row, name) in rows.iter().zip(["S1", "S1-pd"]) {
        assert_eq!(row[0], name);
        let run_dir = tmp.path().join(name);
        let o = pathfollow(&["run", name, "--duration", "7"], &run_dir);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run_dir.join("summary.json")).expect("summary"))
                .expect("json");
        let m = &summary["measures"];
        let get = |path: &[&str]| {
            let mut v = m;
            for p in path {
                v = &v[*p];
            }
            v.as_f64()
        };
        let expected: [(&str, Option<f64>); 10] = [
            ("cross_track_max", get(&["cross_track", "max"])),
            ("cross_track_rms", get(&["cross_track", "rms"])),
            ("cross_track_max_after", get(&["cross_track", "max_after"])),
            ("cross_track_rms_after", get(&["cross_track", "rms_after"])),
            ("speed_error_rms_after", get(&["speed_error", "rms_after"])),
            ("laps", get(&["laps"])),
            ("joint_limit_violations", get(&["joint_limit_violations"])),
            ("saturated_fraction", get(&["saturated_fraction"])),
            ("iterations_mean", get(&["iterations_mean"])),
            ("settle_time", get(&["settle_time"])),
        ];
        for (column, want) in expected {
            let k = header.iter().position(|h| *h == column).expect(column);
            let want = want.unwrap_or_else(|| panic!("{name}: summary.json has no {column}: {m}"));
            let got: f64 = row[k]
                .parse()
                .unwrap_or_else(|_| panic!("{name} {column}: `{}`", row[k]));
            assert_eq!(got, want, "{name} {column}: compare {got} vs run {want}");
        }
    }
    // The two controllers differ, so do their numbers.
    let k = header
        .iter()
        .position(|h| *h == "cross_track_rms")
        .expect("column");
    assert_ne!(rows[0][k], rows[1][k]);
}

#[test]
fn compare_needs_two_simulations() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let o = pathfollow(&["compare", "S1"], tmp.path());
    assert!(!o.status.success());
    let o = pathfollow(&["compare", "S1", "S4"], tmp.path());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(stderr.contains("is an analysis"), "{stderr}");
    let o = pathfollow(&["compare", "S1", "nope"], tmp.path());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("unknown scenario `nope`"), "{stderr}");
}
