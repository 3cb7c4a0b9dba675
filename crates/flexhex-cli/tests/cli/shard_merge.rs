//! `reproduce TARGET --shard K/N` then `flexhex merge` equals one run byte for byte (JSON and
//! SVG): every experiment draws from `experiment_rng(seed, i)` and the statistics are taken
//! over the concatenated results. Also: `--shard slurm` from a fake Slurm array environment,
//! and merge errors (missing, duplicate, mismatched shards) exit 2 naming the shard.

use crate::common::{flexhex, flexhex_env, s, tmpdir};
use std::path::Path;

fn run_ok(args: &[&str]) {
    let (code, _, err) = flexhex(args);
    assert_eq!(code, 0, "{args:?}: {err}");
}

fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for n in names {
        let x = std::fs::read(a.join(n)).unwrap();
        let y = std::fs::read(b.join(n)).unwrap();
        assert!(x == y, "{n} differs between the single run and the merge");
    }
}

fn four_shards_equal_one_run(target: &str, experiments: &str, names: &[&str]) {
    let d = tmpdir(&format!("shard-{target}"));
    let (single, shards, merged) = (d.join("single"), d.join("shards"), d.join("merged"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    run_ok(&[
        "reproduce",
        target,
        "--experiments",
        experiments,
        "--seed",
        "7",
        "--out",
        &s(&single),
        "--json",
    ]);
    // Shards in a scrambled order: the merge orders them.
    for k in ["3/4", "1/4", "4/4", "2/4"] {
        run_ok(&[
            "reproduce",
            target,
            "--experiments",
            experiments,
            "--seed",
            "7",
            "--shard",
            k,
            "--out",
            &s(&shards),
            "--json",
        ]);
    }
    for k in 1..=4 {
        assert!(shards.join(format!("partial-{k}-of-4.json")).exists());
    }
    run_ok(&["merge", &s(&shards), "--out", &s(&merged), "--json"]);
    same_files(&single, &merged, names);

    // A missing shard: exit 2, named.
    let partial = d.join("partial3");
    std::fs::create_dir_all(&partial).unwrap();
    for k in [1, 2, 4] {
        let f = format!("partial-{k}-of-4.json");
        std::fs::copy(shards.join(&f), partial.join(&f)).unwrap();
    }
    let (code, _, err) = flexhex(&["merge", &s(&partial), "--out", &s(&d.join("m2"))]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("missing shard(s) 3/4"), "{err}");
    assert!(!d.join("m2").exists());

    // A duplicate shard.
    let one = s(&shards.join("partial-1-of-4.json"));
    let (code, _, err) = flexhex(&["merge", &s(&shards), &one, "--out", &s(&d.join("m3"))]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("duplicate shard 1/4"), "{err}");

    // Another seed.
    let other = d.join("other");
    run_ok(&[
        "reproduce",
        target,
        "--experiments",
        experiments,
        "--seed",
        "8",
        "--shard",
        "3/4",
        "--out",
        &s(&other),
    ]);
    let mixed = d.join("mixed");
    std::fs::create_dir_all(&mixed).unwrap();
    for k in [1, 2, 4] {
        let f = format!("partial-{k}-of-4.json");
        std::fs::copy(shards.join(&f), mixed.join(&f)).unwrap();
    }
    std::fs::copy(
        other.join("partial-3-of-4.json"),
        mixed.join("partial-3-of-4.json"),
    )
    .unwrap();
    let (code, _, err) = flexhex(&["merge", &s(&mixed), "--out", &s(&d.join("m4"))]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("shard 3/4: seed differs"), "{err}");
}

#[test]
fn fig3_3_four_shards_merged_equal_one_run_byte_for_byte() {
    four_shards_equal_one_run(
        "chen2001-fig3.3",
        "40",
        &["chen2001_fig3_3.json", "chen2001_fig3_3.svg"],
    );
}

#[test]
fn fig3_2_four_shards_merged_equal_one_run_byte_for_byte() {
    four_shards_equal_one_run("chen2001-fig3.2", "4", &["fig3_2.json", "fig3_2.svg"]);
}

fn slurm(dir: &Path, id: &str, min: &str, count: &str) -> (i32, String) {
    let (code, _, err) = flexhex_env(
        &[
            "reproduce",
            "chen2001-fig3.3",
            "--experiments",
            "6",
            "--shard",
            "slurm",
            "--out",
            s(dir),
        ],
        &[
            ("SLURM_ARRAY_TASK_ID", id),
            ("SLURM_ARRAY_TASK_MIN", min),
            ("SLURM_ARRAY_TASK_COUNT", count),
        ],
    );
    (code, err)
}

#[test]
fn shard_slurm_reads_a_fake_array_environment() {
    let d = tmpdir("shard-slurm");
    // `#SBATCH --array=5-7`: tasks 5, 6, 7 are shards 1/3, 2/3, 3/3.
    for id in ["5", "6", "7"] {
        let (code, err) = slurm(&d.join("shards"), id, "5", "3");
        assert_eq!(code, 0, "{err}");
    }
    for k in 1..=3 {
        assert!(
            d.join("shards")
                .join(format!("partial-{k}-of-3.json"))
                .exists()
        );
    }
    let s = |p: &Path| p.to_str().unwrap().to_string();
    run_ok(&[
        "merge",
        &s(&d.join("shards")),
        "--out",
        &s(&d.join("merged")),
    ]);
    run_ok(&[
        "reproduce",
        "chen2001-fig3.3",
        "--experiments",
        "6",
        "--out",
        &s(&d.join("single")),
    ]);
    same_files(
        &d.join("single"),
        &d.join("merged"),
        &["chen2001_fig3_3.json"],
    );
    // A task id outside the array is an input error naming the variables.
    let (code, err) = slurm(&d.join("bad"), "9", "5", "3");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("SLURM_ARRAY_TASK_COUNT = 3"), "{err}");
}

#[test]
fn bad_shard_specs_are_input_errors() {
    let d = tmpdir("shard-bad");
    for bad in ["0/4", "5/4", "2", "a/b"] {
        let (code, _, err) = flexhex(&[
            "reproduce",
            "chen2001-fig3.3",
            "--experiments",
            "4",
            "--shard",
            bad,
            "--out",
            d.join("o").to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("--shard"), "{err}");
    }
    let (code, _, err) = flexhex(&[
        "reproduce",
        "chen2001-sec5-3",
        "--shard",
        "1/2",
        "--out",
        d.join("o").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a Monte Carlo target"), "{err}");
}
