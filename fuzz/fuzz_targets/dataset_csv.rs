//! The dataset CSV reader (`flexhex_io::dataset::read`) on a temporary `.csv`.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let p = std::env::temp_dir().join(format!("flexhex-fuzz-{}.csv", std::process::id()));
    if std::fs::write(&p, data).is_ok() {
        let _ = flexhex_io::dataset::read(&p, &Default::default());
    }
});
