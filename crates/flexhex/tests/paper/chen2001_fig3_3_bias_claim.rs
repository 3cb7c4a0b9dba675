//! Chen 2001 Sec. 3.4, Fig. 3.3 through the library ([`flexhex::scenario::chen2001_fig3_3`]):
//! the result does not depend on the thread count, and the dissertation's qualitative claim
//! shows: SPDE's mean error is significantly smaller at STD{v_a} = 1.9.

use crate::common::on_threads;
use flexhex::scenario::NoProgress;
use flexhex::scenario::chen2001_fig3_3::{Options, Outcome, run};

fn run_on(threads: usize) -> Outcome {
    let o = Options {
        seed: 5,
        experiments: 1000,
        ..Options::default()
    };
    on_threads(threads, || run(&o, &NoProgress)).unwrap()
}

#[test]
fn fig3_3_is_thread_independent_and_shows_the_bias_claim() {
    let a = run_on(1);
    assert_eq!(a, run_on(2));
    assert_eq!(a.levels.len(), 20);
    assert_eq!(a.levels[19].std_va, 1.9);
    assert_eq!(a.experiments_per_level, 1000);
    // at STD{v_a} = 1.9 the SP mean error of every entry exceeds twice SPDE's
    let last = &a.levels[19];
    assert_eq!(last.sp.len(), 3);
    for (p, q) in last.sp.iter().zip(&last.spde) {
        assert!(
            p.abs_mean > 2.0 * q.abs_mean,
            "{}: SP {p:?} SPDE {q:?}",
            p.entry
        );
    }
    assert!(a.claim.spde_mean_better_at_largest_std_va);
    assert_eq!(a.levels[0].sp_failures, 0);
}
