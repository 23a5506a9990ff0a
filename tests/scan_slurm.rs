//! `lindblad scan --slurm` through a real Slurm cluster: array tasks, the dependent
//! collect job, and the same numbers as the local scan.
//!
//! Validation tier (`cargo test --release -- --ignored`): it needs a cluster, which
//! CI starts (`.ci/slurm up`, from `.ci/run`). Without one it fails with the commands
//! that start one; it never passes without having run. Its scan is tiny (16×32, 0.2
//! orbit): what it proves is the job array and the collect job, not the physics.
mod common;

use common::{fresh_dir, json, lindblad, no_slurm_cluster, ok, summary_numbers, text};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// Until none of `jobs` is pending or running (at most `limit`).
fn wait_for(jobs: &str, limit: Duration) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        let out = Command::new("squeue")
            .args(["-h", "-j", jobs, "-o", "%i %T"])
            .output()
            .expect("squeue runs");
        if out.status.success() && text(&out.stdout).trim().is_empty() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(500));
    }
    false
}

fn logs(dir: &Path) -> String {
    let mut s = String::new();
    if let Ok(rd) = std::fs::read_dir(dir.join("slurm/logs")) {
        for e in rd.flatten() {
            s.push_str(&format!(
                "--- {}\n{}\n",
                e.path().display(),
                std::fs::read_to_string(e.path()).unwrap_or_default()
            ));
        }
    }
    s
}

/// One scan through the cluster checked for every file its jobs write and against the
/// local scan, because each waits on the cluster's queue (up to 300 s here).
#[test]
#[ignore = "validation tier (needs a Slurm cluster): cargo test --release -- --ignored"]
fn a_scan_on_a_slurm_cluster_gives_the_numbers_of_the_local_scan() {
    if let Some(why) = no_slurm_cluster() {
        panic!("`scan --slurm` needs a cluster to run on: {why}");
    }
    // 3 resonant angles, one point per batch: 3 array tasks, 0.2 orbit at 16×32.
    let scan: &[&str] = &[
        "scan",
        "--preset",
        "paper-2to1-small",
        "--grid",
        "16x32",
        "--orbits",
        "0.2",
        "--window",
        "0.1:0.2",
        "--set",
        "run.output_every=0.05",
        "--q-points",
        "3",
        "--batch",
        "2",
        "--quiet",
    ];
    let local = fresh_dir("local");
    let cluster = fresh_dir("cluster");
    let mut a = scan.to_vec();
    a.extend(["--out", local.to_str().unwrap()]);
    ok(&lindblad(&a));
    let mut a = scan.to_vec();
    a.extend([
        "--slurm",
        "--array-max",
        "2",
        "--sbatch-arg=--time=10",
        "--out",
        cluster.to_str().unwrap(),
    ]);
    let out = lindblad(&a);
    ok(&out);
    let ids: Vec<String> = text(&out.stdout)
        .split_whitespace()
        .map(str::to_string)
        .collect();
    assert_eq!(ids.len(), 2, "expected `ARRAY_ID COLLECT_ID`: {ids:?}");
    let jobs = ids.join(",");
    assert!(
        wait_for(&jobs, Duration::from_secs(300)),
        "jobs {jobs} still queued after 300 s\n{}",
        logs(&cluster)
    );
    assert!(
        cluster.join("summary.json").is_file(),
        "the collect job wrote no summary\n{}",
        logs(&cluster)
    );
    // Every array task ran its batch (one log each), then the collect job.
    for k in 0..3 {
        assert!(
            cluster
                .join(format!("batches/{k:03}/result.json"))
                .is_file(),
            "batch {k}\n{}",
            logs(&cluster)
        );
        assert!(cluster.join(format!("slurm/logs/batch_{k}.out")).is_file());
    }
    assert!(cluster.join("slurm/logs/collect.out").is_file());
    let jobs_json = json(&cluster.join("slurm/jobs.json"));
    assert_eq!(jobs_json["array_job"], ids[0].as_str());
    assert_eq!(jobs_json["collect_job"], ids[1].as_str());
    // The same numbers: table, plot and summary.
    for f in ["scan.csv", "tau_int.png"] {
        assert!(
            std::fs::read(local.join(f)).unwrap() == std::fs::read(cluster.join(f)).unwrap(),
            "{f} differs between the local and the Slurm scan"
        );
    }
    assert_eq!(summary_numbers(&local), summary_numbers(&cluster));
    std::fs::remove_dir_all(&local).ok();
    std::fs::remove_dir_all(&cluster).ok();
}
