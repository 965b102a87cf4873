//! The benchmark suite, `environments/suite/FAMILY/VARIANT/`, made by `scripts/make_suite.sh`
//! from `environments/specs/suite/FAMILY-VARIANT.json`: it cannot drift from its specs or
//! from the generator (maps regenerated from each manifest are byte-identical to the files),
//! and it holds what issue 14 asks of it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use oprc::formats::env_file;
use oprc::generate::Generator;
use oprc::world::rng::{Stream, seeded_item};
use oprc::world::{DetailReq, Environment};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("environments")
}

fn sorted_entries(dir: &Path) -> Vec<PathBuf> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    entries
}

/// Every variant folder of the suite: (family, variant, folder).
fn variants() -> Vec<(String, String, PathBuf)> {
    let mut out = Vec::new();
    for family in sorted_entries(&root().join("suite")) {
        for variant in sorted_entries(&family) {
            let name = |p: &Path| p.file_name().unwrap().to_string_lossy().into_owned();
            out.push((name(&family), name(&variant), variant));
        }
    }
    out
}

fn maps_in(folder: &Path) -> Vec<PathBuf> {
    sorted_entries(folder)
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "env"))
        .collect()
}

/// Each folder's manifest holds its spec file's generator, lists exactly the maps in the
/// folder, and its first and last maps regenerate byte for byte.
#[test]
fn suite_maps_are_byte_identical_to_what_their_specs_generate() {
    let specs = root().join("specs/suite");
    let folders = variants();
    assert!(folders.len() >= 24, "{} variant folders", folders.len());
    for (family, variant, folder) in &folders {
        let spec_path = specs.join(format!("{family}-{variant}.json"));
        let text = std::fs::read_to_string(&spec_path)
            .unwrap_or_else(|e| panic!("{}: {e}", spec_path.display()));
        let generator = Generator::from_json(&text).unwrap();
        let manifest: serde_json::Value =
            serde_json::from_slice(&std::fs::read(folder.join("manifest.json")).unwrap()).unwrap();
        let recorded: Generator = serde_json::from_value(manifest["spec"].clone()).unwrap();
        assert_eq!(
            recorded, generator,
            "{family}/{variant}: the manifest's spec is the file's"
        );
        let seed = manifest["seed"].as_u64().unwrap();
        let files = maps_in(folder);
        let listed: Vec<&str> = manifest["maps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["file"].as_str().unwrap())
            .collect();
        let present: Vec<String> = files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            listed, present,
            "{family}/{variant}: no map missing, none stale"
        );
        for index in [0, files.len() as u64 - 1] {
            let made = generator
                .generate(&mut seeded_item(seed, Stream::Generator, index))
                .unwrap();
            let bytes = std::fs::read(&files[index as usize]).unwrap();
            assert!(
                env_file::write(&made.env).as_bytes() == bytes.as_slice(),
                "{}: regenerated from its spec it differs; run scripts/make_suite.sh",
                files[index as usize].display()
            );
        }
    }
    for spec in sorted_entries(&specs) {
        let name = spec.file_stem().unwrap().to_string_lossy().into_owned();
        let (family, variant) = name.split_once('-').expect("FAMILY-VARIANT.json");
        assert!(
            root().join("suite").join(family).join(variant).is_dir(),
            "{} has no maps in the suite",
            spec.display()
        );
    }
}

/// At least 20 maps per family, for the five structured families and Bernoulli, clustered
/// and mixture, from 30×30 to 200×200; dense maps whose start is Far and sparse maps whose
/// start is Close are in it.
#[test]
fn the_suite_has_every_family_at_every_size_and_both_kinds_of_start() {
    let mut per_family: BTreeMap<String, Vec<Environment>> = BTreeMap::new();
    let mut dense_far_start = 0;
    let mut sparse_close_start = 0;
    for (family, _, folder) in variants() {
        for path in maps_in(&folder) {
            let env = env_file::read(&path).unwrap();
            let start = env.footprint().default_start();
            assert!(env.validate(start).is_ok(), "{} is valid", path.display());
            let share = env.close_count() as f64 / env.footprint().len() as f64;
            let start_close = env.patch(start).unwrap().0 == DetailReq::Close;
            dense_far_start += usize::from(share >= 0.75 && !start_close);
            sparse_close_start += usize::from(share <= 0.25 && start_close);
            per_family.entry(family.clone()).or_default().push(env);
        }
    }
    let families: Vec<&str> = per_family.keys().map(String::as_str).collect();
    assert_eq!(
        families,
        [
            "bernoulli",
            "building",
            "clustered",
            "coast",
            "linear",
            "mixture",
            "rows",
            "warehouse"
        ]
    );
    for (family, maps) in &per_family {
        assert!(maps.len() >= 20, "{family}: {} maps", maps.len());
        let sides: Vec<i32> = maps
            .iter()
            .map(|m| m.grid().width().max(m.grid().height()))
            .collect();
        let (small, large) = (sides.iter().min().unwrap(), sides.iter().max().unwrap());
        assert!(
            *small <= 30 && *large >= 190,
            "{family}: sides from {small} to {large}"
        );
        assert!(
            sides.iter().all(|&s| s <= 200),
            "{family}: no side over 200"
        );
    }
    assert!(
        dense_far_start >= 12,
        "{dense_far_start} dense maps with a Far start"
    );
    assert!(
        sparse_close_start >= 12,
        "{sparse_close_start} sparse maps with a Close start"
    );
}
