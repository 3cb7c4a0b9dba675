//! The hexapod TOML reader (`flexhex_io::config::parse`), then the full geometry and
//! kinematics validation of what it accepted.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(loaded) = flexhex_io::config::parse(text, "fuzz.toml") {
        let _ = flexhex::kinematics::validate(&loaded.hexapod);
        let _ = flexhex_io::config::plausibility(&loaded.hexapod);
    }
});
