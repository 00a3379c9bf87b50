//! The engine files the cam suites (tests/cam_profiles.rs, tests/cam_lift_files.rs) build: the
//! built-in engine with its `[cams.*]` lobes replaced, written into a scratch directory and
//! loaded as a user's file would be.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use vengine::engine_file::{EngineFile, BUILTIN_ENGINE_TOML};

/// A fresh directory for one test's files, `suite/test` in the target directory's scratch
/// space (each run's replaces the last's, as the CLI tests' do).
pub fn scratch(suite: &str, test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(suite)
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The built-in engine file with each `[cams.*]` section's designed-lobe keys replaced by
/// `replacement` (its lines, as written).
pub fn builtin_with_cams(replacement: &str) -> String {
    let design = [
        "base_diameter_m",
        "max_lift_m",
        "opening_deg",
        "closing_deg",
        "dwell_deg",
        "smoothing",
    ];
    let mut out = String::new();
    let mut in_cams = false;
    for line in BUILTIN_ENGINE_TOML.lines() {
        if line.starts_with('[') {
            in_cams = line.starts_with("[cams.");
            out.push_str(line);
            out.push('\n');
            if in_cams {
                out.push_str(replacement);
                out.push('\n');
            }
            continue;
        }
        if in_cams && design.iter().any(|k| line.starts_with(k)) {
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// `text` written as `engine.toml` in `dir` and loaded from there (its relative paths read
/// from `dir`), or the one-line refusal.
pub fn parse_in(dir: &Path, text: &str) -> Result<EngineFile, String> {
    let path = dir.join("engine.toml");
    std::fs::write(&path, text).unwrap();
    EngineFile::load(&path).map_err(|e| e.to_string())
}
