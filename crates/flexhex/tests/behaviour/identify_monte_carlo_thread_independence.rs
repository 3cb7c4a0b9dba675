//! The Monte Carlo harness gives the same results on any number of threads (experiment i of
//! seed s always draws from experiment_rng(s, i)).

use flexhex::identify::monte_carlo::{entry_error_stats, experiment_rng, run};
use nalgebra::DMatrix;
use rand::RngExt;
use std::sync::atomic::{AtomicUsize, Ordering};

fn experiment(_: usize, rng: &mut rand::rngs::ChaCha8Rng) -> DMatrix<f64> {
    DMatrix::from_fn(2, 2, |_, _| rng.random::<f64>())
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let on = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let count = AtomicUsize::new(0);
        let r = pool.install(|| {
            run(42, 200, experiment, || {
                count.fetch_add(1, Ordering::Relaxed);
            })
        });
        assert_eq!(count.load(Ordering::Relaxed), 200);
        r
    };
    let one = on(1);
    assert_eq!(one, on(3));
    // experiment 17 is exactly experiment_rng(42, 17)
    assert_eq!(one[17], experiment(17, &mut experiment_rng(42, 17)));
    assert_ne!(one[17], one[18]);
    assert_ne!(run(43, 5, experiment, || {})[0], one[0]);
}

#[test]
fn entry_error_stats_known_values() {
    let truth = DMatrix::from_row_slice(2, 2, &[3.0, 1.0, 1.0, 1.0]);
    let e1 = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 0.0]);
    let e2 = DMatrix::from_row_slice(2, 2, &[2.0, 3.0, 3.0, 0.0]);
    let s = entry_error_stats(&[e1, e2], &truth);
    assert_eq!(s.len(), 3);
    assert_eq!(
        (s[0].row, s[0].col, s[0].abs_mean, s[0].std),
        (0, 0, 0.0, 2f64.sqrt())
    );
    assert_eq!((s[1].row, s[1].col, s[1].abs_mean), (0, 1, 1.0));
    assert_eq!((s[2].abs_mean, s[2].std), (1.0, 0.0));
}
