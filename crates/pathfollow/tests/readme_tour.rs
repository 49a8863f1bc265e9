//! The README's tour of the code lists exactly the source files that exist: every file it
//! names exists, and every source file of the library, the report, the sweep and the command
//! line is named in it (the Python package's Rust sources too).

use std::collections::BTreeSet;
use std::path::Path;

fn sources(dir: &Path, out: &mut BTreeSet<String>) {
    for e in std::fs::read_dir(dir).expect("read_dir").flatten() {
        let p = e.path();
        if p.is_dir() {
            sources(&p, out);
        } else if let Some(name) = p.file_name().and_then(|n| n.to_str())
            && (name.ends_with(".rs") || name.ends_with(".js"))
        {
            out.insert(name.to_string());
        }
    }
}

#[test]
fn the_readme_tour_names_exactly_the_source_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README");
    let start = readme.find("## A tour of the code").expect("the tour");
    let block = &readme[start..];
    let block = &block[block.find("```").expect("code block") + 3..];
    let block = &block[..block.find("```").expect("end of block")];
    let named: BTreeSet<String> = block
        .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '.'))
        .filter(|w| w.ends_with(".rs") || w.ends_with(".js"))
        .map(str::to_string)
        .collect();
    let mut existing = BTreeSet::new();
    for krate in [
        "pathfollow",
        "pathfollow-report",
        "pathfollow-sweep",
        "pathfollow-cli",
        "pathfollow-py",
    ] {
        sources(&root.join("crates").join(krate).join("src"), &mut existing);
    }
    // Module files that only declare their children are named by their folder.
    let implicit = ["mod.rs"];
    let missing: Vec<&String> = existing
        .iter()
        .filter(|f| !named.contains(*f) && !implicit.contains(&f.as_str()))
        .collect();
    let stale: Vec<&String> = named.iter().filter(|f| !existing.contains(*f)).collect();
    assert!(
        missing.is_empty(),
        "source files the README tour does not name: {missing:?}"
    );
    assert!(
        stale.is_empty(),
        "files the README tour names that do not exist: {stale:?}"
    );
}
