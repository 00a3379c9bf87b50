//! The built-in engine with its numbers moved, through the cycle-by-cycle model: each decimal
//! value of its `[crank]`, `[valves.*]` and `[cams.*]` sections, in the file's order, is scaled
//! by a factor from ¼ to 4 taken from two input bytes (a value the input has no bytes for
//! stays), the first byte choosing the burn (odd: following the mixture), then fired and
//! checked as [`cycle_checks`] does. Unlike `engine_cycle`, which mutates text, every input
//! reaches the cycle unless the engine file refuses its numbers.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::engine_file::{EngineFile, BUILTIN_ENGINE_TOML};

mod cycle_checks;

fuzz_target!(|data: &[u8]| {
    let mut bytes = data.iter().copied();
    let flame = bytes.next().is_some_and(|b| b & 1 == 1);
    let mut text = String::new();
    let mut movable = false;
    for line in BUILTIN_ENGINE_TOML.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            movable = ["[crank]", "[valves.", "[cams."]
                .iter()
                .any(|s| trimmed.starts_with(s));
        }
        let moved = movable
            .then(|| line.split_once('='))
            .flatten()
            .and_then(|(key, rest)| {
                let (value, comment) = rest.split_once('#').unwrap_or((rest, ""));
                let x: f64 = value.trim().parse().ok()?;
                if !value.contains('.') {
                    return None; // counts stay whole
                }
                let (a, b) = (bytes.next()?, bytes.next()?);
                let u = (f64::from(a) * 256.0 + f64::from(b)) / 65535.0;
                let scaled = x * 16f64.powf(u - 0.5);
                Some(if comment.is_empty() {
                    format!("{key}= {scaled:?}")
                } else {
                    format!("{key}= {scaled:?} #{comment}")
                })
            });
        text.push_str(moved.as_deref().unwrap_or(line));
        text.push('\n');
    }
    let Ok(file) = EngineFile::parse(&text, "fuzz.toml") else {
        return;
    };
    cycle_checks::fire_one_cycle(&file, flame);
});
