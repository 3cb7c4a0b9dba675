//! The control design file of `flexhex control --design` in process: the TOML
//! (`flexhex_io::design_file::parse`), its top-level check, the frequency grid (at most
//! 2,000 points here; the CLI's memory budget refuses huge grids before this) and every
//! channel's plant and compensator, discretized by Tustin.
#![no_main]
use flexhex_io::design_file::{Design, channel_compensator, parse};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(cfg) = parse("--design", text, "fuzz.toml") else {
        return;
    };
    let Ok(d) = Design::check(&cfg) else {
        return;
    };
    if d.points > 2000 {
        return;
    }
    let _ = d.grid_rad_s();
    for (i, ch) in cfg.channel.iter().enumerate() {
        if let Ok((_plant, k, _note)) = channel_compensator(i, ch) {
            let _ = k.tustin(d.dt, d.prewarp_rad_s);
        }
    }
});
