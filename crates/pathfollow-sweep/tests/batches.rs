//! A sweep of S3 run in batches out of order (a retried batch among them), its records
//! collected by the caller and written with `write_results`, gives byte-identical
//! `table.csv` and `sweep_summary.json` to the same sweep run at once with `Sweep::run`;
//! and a batch's records are those `Sweep::run` appends to `samples.jsonl`.

use std::collections::BTreeMap;
use std::sync::atomic::AtomicBool;

use pathfollow_sweep::{SampleRecord, SweepSettings};

#[test]
fn batches_in_any_order_write_the_same_files_as_one_run() {
    let s3 = pathfollow::scenario::builtin::find("S3")
        .expect("S3")
        .load()
        .expect("loads");
    let mut settings = SweepSettings::new(s3, "S3", 6);
    settings.seed = 11;
    settings.duration = Some(9.0);
    settings.mass_range = Some([0.7, 1.3]);
    settings.motor_range = Some([0.8, 1.2]);
    let sweep = settings.prepare().expect("prepares");
    assert_eq!(
        sweep.header().scenario,
        "S3 --mass-range 0.7,1.3 --motor-range 0.8,1.2 --duration 9"
    );

    let tmp = tempfile::tempdir().expect("tempdir");
    let at_once = tmp.path().join("at-once");
    let (records, summary) = sweep
        .run(&at_once, |_, _| {}, &AtomicBool::new(false))
        .expect("runs")
        .expect("complete");
    assert_eq!(records.len(), 6);
    assert_eq!(&summary.sweep, sweep.header());

    let mut collected: Vec<SampleRecord> = Vec::new();
    for batch in [&[4usize, 5][..], &[0, 1, 2], &[3], &[1, 2]] {
        let got = sweep.run_batch(batch).expect("batch");
        assert_eq!(
            got.iter().map(|r| r.index).collect::<Vec<_>>(),
            batch,
            "records in the order asked"
        );
        collected.extend(got);
    }
    let batched = tmp.path().join("batched");
    let (sorted, _) = sweep.write_results(&batched, collected).expect("writes");
    assert_eq!(sorted, records);
    for f in ["table.csv", "sweep_summary.json"] {
        assert_eq!(
            std::fs::read(batched.join(f)).expect(f),
            std::fs::read(at_once.join(f)).expect(f),
            "{f}"
        );
    }

    // The lines `run` appended are the records of the batches.
    let logged: BTreeMap<usize, SampleRecord> = std::fs::read_to_string(at_once.join("samples.jsonl"))
        .expect("samples.jsonl")
        .lines()
        .map(|l| serde_json::from_str::<SampleRecord>(l).expect("record"))
        .map(|r| (r.index, r))
        .collect();
    assert_eq!(logged.into_values().collect::<Vec<_>>(), sorted);
    assert_eq!(sweep.run_sample(2).expect("sample 2"), sorted[2]);
}
