//! Runs S3 (thesis §4.3) and writes its figures and report.html:
//! `cargo run --release -p pathfollow-report --example s3_report -- [DIR] [DURATION_S]`.

use std::path::PathBuf;

use pathfollow::scenario::s3::S3Options;
use pathfollow_report::{ReportOptions, write_report};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().unwrap_or_else(|| "out/S3-report".into()));
    let duration = match args.next() {
        Some(d) => d.parse::<f64>()?,
        None => S3Options::default().duration,
    };
    let options = ReportOptions::default();
    let record = pathfollow_report::s3::run_s3_record(
        S3Options {
            duration,
            ..Default::default()
        },
        options.max_frames,
    )?;
    let files = write_report(&record, &dir, &options)?;
    let size = std::fs::metadata(&files.html)?.len();
    println!(
        "wrote {} plots and {} ({size} bytes)",
        files.plots.len(),
        files.html.display()
    );
    Ok(())
}
