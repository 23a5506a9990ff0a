//! `lindblad scan --slurm` through a real Slurm cluster: array tasks, the dependent
//! collect job, and the same numbers as the local scan.
//!
//! CI starts a single-node cluster (`.ci/slurm up`, from `.ci/run`). Elsewhere this
//! test fails with the commands that provide one, unless LINDBLAD_SKIP_SLURM=1.
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn lindblad(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lindblad"))
        .args(args)
        .output()
        .expect("the lindblad binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        text(&out.stdout),
        text(&out.stderr)
    );
}

fn fresh_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lindblad-slurm-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Why no cluster answers, or `None` when one does.
fn no_cluster() -> Option<String> {
    match Command::new("sinfo").args(["-h", "-o", "%t"]).output() {
        Err(e) => Some(format!("no `sinfo` ({e})")),
        Ok(o) if !o.status.success() => Some(format!("`sinfo` failed: {}", text(&o.stderr).trim())),
        Ok(o) if text(&o.stdout).trim().is_empty() => Some("the cluster has no nodes".into()),
        Ok(_) => None,
    }
}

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

/// summary.json without the wall-clock seconds.
fn numbers(dir: &Path) -> Value {
    let mut v = json(&dir.join("summary.json"));
    v.as_object_mut().unwrap().remove("wall_seconds");
    v
}

#[test]
fn a_scan_on_a_slurm_cluster_gives_the_numbers_of_the_local_scan() {
    if let Some(why) = no_cluster() {
        if std::env::var("LINDBLAD_SKIP_SLURM").as_deref() == Ok("1") {
            eprintln!("LINDBLAD_SKIP_SLURM=1: not testing scans on Slurm ({why})");
            return;
        }
        panic!(
            "no Slurm cluster to test `scan --slurm` on: {why}. Install Slurm with \
             `apt-get install -y slurm-wlm munge`, start a single-node cluster with \
             `eval \"$(.ci/slurm up)\"` (stop it with `.ci/slurm down`), or set \
             LINDBLAD_SKIP_SLURM=1 to leave this test out on this machine"
        );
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
    assert_eq!(numbers(&local), numbers(&cluster));
    std::fs::remove_dir_all(&local).ok();
    std::fs::remove_dir_all(&cluster).ok();
}
