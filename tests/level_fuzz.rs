//! The level parser against mutated level files (proptest): every mutation
//! of the corpus in `tests/corpus/levels/` gives a level or an error that
//! names the file, never a panic. 10 000 cases by default; set
//! `PROPTEST_CASES` for a longer run.

use std::path::{Path, PathBuf};

use onde_engine::Scene;
use onde_engine::level::{LevelError, parse_level};
use proptest::prelude::*;

fn corpus() -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/levels");
    let mut files: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .expect("the corpus folder")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect();
    files.sort();
    files
}

/// One edit of a file's bytes, at a position taken modulo its length.
#[derive(Clone, Debug)]
enum Edit {
    Flip(usize, u8),
    Insert(usize, u8),
    Delete(usize, usize),
    Duplicate(usize, usize),
    Truncate(usize),
    /// A token from the format, or a value that stresses the checks.
    Splice(usize, &'static str),
}

const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "1e30",
    "-1e30",
    "NaN",
    "inf",
    "-0.0",
    "0.0",
    "1e-30",
    "99999999999999999999",
    "Box",
    "Sphere(radius: 0.0)",
    "Plane",
    "Wcsph",
    "Dfsph",
    "collider: true",
    "name: \"\\u{0}\"",
    "\u{feff}",
    "/*",
    "//",
    "\n",
    "particle_spacing: 1e-9",
    "max_substeps: 0",
    "fluid_blocks: []",
    "entities: [",
];

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Flip(p, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Edit::Insert(p, b)),
        (any::<usize>(), 1usize..64).prop_map(|(p, n)| Edit::Delete(p, n)),
        (any::<usize>(), 1usize..256).prop_map(|(p, n)| Edit::Duplicate(p, n)),
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), proptest::sample::select(TOKENS)).prop_map(|(p, t)| Edit::Splice(p, t)),
    ]
}

fn apply(bytes: &mut Vec<u8>, edit: &Edit) {
    let at = |p: usize, len: usize| if len == 0 { 0 } else { p % (len + 1) };
    let len = bytes.len();
    match *edit {
        Edit::Flip(p, b) if len > 0 => bytes[p % len] ^= b | 1,
        Edit::Flip(..) => {}
        Edit::Insert(p, b) => bytes.insert(at(p, len), b),
        Edit::Delete(p, n) => {
            let start = at(p, len);
            bytes.drain(start..(start + n).min(len));
        }
        Edit::Duplicate(p, n) => {
            let start = at(p, len);
            let piece: Vec<u8> = bytes[start..(start + n).min(len)].to_vec();
            bytes.splice(start..start, piece);
        }
        Edit::Truncate(p) => bytes.truncate(at(p, len)),
        Edit::Splice(p, t) => {
            let start = at(p, len);
            bytes.splice(start..start, t.bytes());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(10_000),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_levels_give_a_level_or_a_named_error(
        file in 0usize..64,
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        let files = corpus();
        let (path, original) = &files[file % files.len()];
        let mut bytes = original.clone();
        for e in &edits {
            apply(&mut bytes, e);
        }
        let text = String::from_utf8_lossy(&bytes);
        match parse_level(&text, path) {
            Ok(level) => {
                // a level that parses is whole: its scene builds and its
                // particle count is within the limit the checks promise
                let scene = Scene::from_level(&level);
                prop_assert_eq!(scene.entities.len(), level.entities.len());
                prop_assert!(level.particle_count() <= onde_engine::level::MAX_LEVEL_PARTICLES);
            }
            Err(e) => {
                let message = e.to_string();
                let named = match &e {
                    LevelError::Parse { file, .. } | LevelError::Invalid { file, .. } => file == path,
                    _ => false,
                };
                prop_assert!(named, "{}", message);
                prop_assert!(message.starts_with(&path.display().to_string()), "{}", message);
                prop_assert!(!message.chars().any(|c| c.is_control() && c != '\n'), "{:?}", message);
            }
        }
    }
}

/// The corpus itself is valid: the mutations start from real levels.
#[test]
fn corpus_levels_parse() {
    for (path, bytes) in corpus() {
        let text = String::from_utf8(bytes).unwrap();
        parse_level(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    }
}
