//! An engine file, any bytes, through the cycle-by-cycle model ([`cycle_checks`]): inputs of
//! even length burn with the flame-speed scaling (`Combustion::flame_speed`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use vengine::engine_file::EngineFile;

mod cycle_checks;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = EngineFile::parse(text, "fuzz.toml") else {
        return;
    };
    cycle_checks::fire_one_cycle(&file, data.len() % 2 == 0);
});
