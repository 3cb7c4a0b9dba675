//! Times `flexhex::frf::h1` (6x6 MIMO H1 with coherence, nperseg 4096, 50 % overlap) on
//! data written by `bench/frf_vs_scipy.py`, and prints JSON with the timing and a few
//! estimates so the script can check both tools computed the same thing.
//!
//!     cargo run --release -p flexhex --example bench_frf -- DATA.bin CHANNEL_LEN REPEATS
//!
//! `DATA.bin`: 12 channels x CHANNEL_LEN little-endian f64, inputs u1..u6 then outputs
//! y1..y6, channel after channel. With no arguments it makes its own data (262,144 samples).

use flexhex::frf::{WelchConfig, h1};
use flexhex::signal::excitation::{NoiseConfig, band_limited_noise};
use std::time::Instant;

/// CPU time of this thread (ns) from /proc/thread-self/schedstat (Linux), robust to a
/// loaded machine where wall time includes waiting for a core.
fn cpu_ns() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    s.split_whitespace().next()?.parse().ok()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (channels, repeats) = if args.len() >= 3 {
        let bytes = std::fs::read(&args[1])?;
        let n: usize = args[2].parse()?;
        if bytes.len() != 12 * n * 8 {
            return Err(
                format!("{}: {} bytes, expected 12 x {n} x 8", args[1], bytes.len()).into(),
            );
        }
        let vals: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        let ch: Vec<Vec<f64>> = vals.chunks_exact(n).map(|c| c.to_vec()).collect();
        let repeats = args.get(3).map_or(Ok(5), |s| s.parse())?;
        (ch, repeats)
    } else {
        let u = band_limited_noise(&NoiseConfig::default())?
            .channels
            .to_vec();
        let mut ch = u.clone();
        for i in 0..6 {
            ch.push(
                u[i].iter()
                    .zip(&u[(i + 1) % 6])
                    .map(|(a, b)| a + 0.5 * b)
                    .collect(),
            );
        }
        (ch, 5)
    };
    let u: Vec<&[f64]> = channels[..6].iter().map(|v| v.as_slice()).collect();
    let y: Vec<&[f64]> = channels[6..].iter().map(|v| v.as_slice()).collect();
    let cfg = WelchConfig::new(4096);
    let mut times = Vec::new();
    let mut cpu = Vec::new();
    let mut frf = None;
    for _ in 0..repeats.max(1) {
        let c0 = cpu_ns();
        let t = Instant::now();
        let f = h1(&u, &y, 5000.0, &cfg)?;
        times.push(t.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (c0, cpu_ns()) {
            cpu.push((b - a) as f64 * 1e-9);
        }
        frf = Some(f);
    }
    let frf = frf.ok_or("no run")?;
    let best = times.iter().cloned().fold(f64::INFINITY, f64::min);
    let best_cpu = cpu.iter().cloned().fold(f64::INFINITY, f64::min);
    // A few values for the cross-check: bins 10, 50, 200 of h[i][j] and coherence.
    let probe: Vec<String> = [10usize, 50, 200]
        .iter()
        .flat_map(|&k| {
            let f = &frf;
            (0..6).flat_map(move |i| {
                (0..6).map(move |j| {
                    format!(
                        "[{k},{i},{j},{:e},{:e},{:e}]",
                        f.h[k][(i, j)].re,
                        f.h[k][(i, j)].im,
                        f.coherence
                            .as_ref()
                            .map_or(f64::NAN, |c| c.ordinary[k][(i, j)])
                    )
                })
            })
        })
        .collect();
    println!(
        "{{\"best_s\":{best},\"best_cpu_s\":{},\"times_s\":{:?},\"segments\":{},\"bins\":{},\"probe\":[{}]}}",
        if best_cpu.is_finite() {
            best_cpu.to_string()
        } else {
            "null".into()
        },
        times,
        frf.segments(),
        frf.freq_hz.len(),
        probe.join(",")
    );
    Ok(())
}
