//! The dataset NPY reader (`flexhex_io::dataset::read`, columns `fb1..fb6, acc1..acc6` given,
//! as `--columns` does) on a temporary `.npy`.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let p = std::env::temp_dir().join(format!("flexhex-fuzz-{}.npy", std::process::id()));
    if std::fs::write(&p, data).is_ok() {
        let cols: Vec<String> = (1..=6)
            .map(|i| format!("fb{i}"))
            .chain((1..=6).map(|i| format!("acc{i}")))
            .collect();
        let opts = flexhex_io::dataset::ReadOptions {
            rate_hz: Some(1000.0),
            columns: Some(cols),
            ..Default::default()
        };
        let _ = flexhex_io::dataset::read(&p, &opts);
    }
});
