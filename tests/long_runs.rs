//! Long commands that survive being stopped or killed: `interference --resume`,
//! `scan --resume`, `scan --task`/`--collect`, checkpoint checksums, provenance.
//!
//! GPU tests take `common::gpu_lock` (one process on the software adapter at a time)
//! and never skip: without an adapter they fail with its message.
mod common;

use common::{bin, fresh_dir, gpu_lock, input_error, json, lindblad, ok, s, summary_numbers, text};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

/// Every file under `dir` (relative), but checkpoints and the records that name
/// the folder or the invocation (provenance, a batch's command).
fn outputs(dir: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, d: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            let name = rel.to_string_lossy().to_string();
            if name.contains("checkpoint") {
                continue;
            }
            if p.is_dir() {
                walk(root, &p, out);
            } else if name != "summary.json"
                && !name.ends_with("provenance.json")
                && !name.ends_with("command")
            {
                out.push(rel);
            }
        }
    }
    let mut v = Vec::new();
    walk(dir, dir, &mut v);
    v.sort();
    v
}

/// The same files with the same bytes, and the same summary numbers.
fn same_outputs(a: &Path, b: &Path) {
    let (fa, fb) = (outputs(a), outputs(b));
    assert_eq!(fa, fb, "different files");
    assert!(fa.len() > 3, "{fa:?}");
    for f in &fa {
        if f.ends_with("result.json") {
            // A batch's numbers, as bits; its wall-clock seconds differ.
            let (ra, rb) = (json(&a.join(f)), json(&b.join(f)));
            for k in ["comparisons", "points", "steps", "adapter"] {
                assert_eq!(ra[k], rb[k], "{} `{k}`", f.display());
            }
            continue;
        }
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{} differs",
            f.display()
        );
    }
    assert_eq!(summary_numbers(a), summary_numbers(b));
}

/// The 2:1 pair at 16×32 for 0.3 orbit, a checkpoint every 0.05 orbit (6).
const INTERF: &[&str] = &[
    "--preset",
    "paper-2to1-small",
    "--grid",
    "16x32",
    "--orbits",
    "0.3",
    "--window",
    "0.1:0.3",
    "--set",
    "run.output_every=0.05",
    "--set",
    "output.frame_size=200",
    "--quiet",
];

fn interference(dir: &Path, extra: &[&str]) -> Output {
    let mut a = vec!["interference"];
    a.extend_from_slice(INTERF);
    a.extend_from_slice(extra);
    a.extend(["--out", s(dir)]);
    lindblad(&a)
}

fn resume(cmd: &str, dir: &Path, extra: &[&str]) -> Output {
    let mut a = vec![cmd, "--resume", "--quiet", "--out", s(dir)];
    a.extend_from_slice(extra);
    lindblad(&a)
}

fn append(p: &Path, bytes: &[u8]) {
    let mut v = std::fs::read(p).unwrap();
    v.extend_from_slice(bytes);
    std::fs::write(p, v).unwrap();
}

#[test]
fn interference_resumed_in_pieces_gives_the_bytes_of_an_uninterrupted_run() {
    let _g = gpu_lock();
    let whole = fresh_dir("interf-whole");
    let pieces = fresh_dir("interf-pieces");
    ok(&interference(&whole, &[]));
    ok(&interference(&pieces, &["--stop-after-outputs", "2"]));
    assert_eq!(json(&pieces.join("summary.json"))["status"], "stopped");
    assert!(!pieces.join("torques.csv").exists());
    // What a process killed after its checkpoint appended must not survive.
    append(&pieces.join("checkpoint/samples.f64"), &[0xab; 77]);
    ok(&resume(
        "interference",
        &pieces,
        &["--stop-after-outputs", "1"],
    ));
    ok(&resume("interference", &pieces, &[]));
    same_outputs(&whole, &pieces);
    // A finished run resumed again: nothing to do, nothing changed.
    let before = std::fs::read(pieces.join("summary.json")).unwrap();
    ok(&resume("interference", &pieces, &[]));
    assert_eq!(std::fs::read(pieces.join("summary.json")).unwrap(), before);
    // The folder says what made it.
    let p = json(&pieces.join("provenance.json"));
    assert_eq!(p["lindblad_version"], env!("CARGO_PKG_VERSION"));
    assert!(p["adapter"].as_str().is_some_and(|a| !a.is_empty()), "{p}");
    assert!(
        p["git_commit"].is_string() || p["git_commit"].is_null(),
        "{p}"
    );
    assert_eq!(p["configuration"], "config.toml");
    let cmd: Vec<&str> = p["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert_eq!(&cmd[1..3], &["interference", "--preset"]);
    assert_eq!(p["resumed"].as_array().unwrap().len(), 2, "{p}");
    assert_eq!(p["resumed"][0]["forced"], false);
    // The same folder without --resume is refused, untouched.
    input_error(&interference(&pieces, &[]), &["--resume"]);
    assert_eq!(std::fs::read(pieces.join("summary.json")).unwrap(), before);
    std::fs::remove_dir_all(&whole).ok();
    std::fs::remove_dir_all(&pieces).ok();
}

/// Start `args`, SIGKILL it once `marker` exists; true if it was still running.
fn kill_when(args: &[&str], marker: &Path) -> bool {
    let mut child = bin()
        .args(args)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !marker.exists() {
        if child.try_wait().unwrap().is_some() || t0.elapsed() > Duration::from_secs(120) {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let running = child.try_wait().unwrap().is_none();
    child.kill().ok(); // SIGKILL on unix
    child.wait().unwrap();
    running
}

#[test]
fn kill_9_during_interference_and_scan_then_resume_gives_the_same_bytes() {
    let _g = gpu_lock();
    // Long enough (1 orbit at 32×64, 20 checkpoints) that the kill lands mid-run.
    let long = [
        "--preset",
        "paper-2to1-small",
        "--grid",
        "32x64",
        "--orbits",
        "1",
        "--window",
        "0.5:1",
        "--set",
        "run.output_every=0.05",
        "--set",
        "output.frame_size=200",
        "--quiet",
    ];
    let whole = fresh_dir("kill-whole");
    let killed = fresh_dir("kill-killed");
    let mut a = vec!["interference"];
    a.extend_from_slice(&long);
    let mut w = a.clone();
    w.extend(["--out", s(&whole)]);
    ok(&lindblad(&w));
    let mut k = a.clone();
    k.extend(["--out", s(&killed)]);
    // Killed as soon as the third state file appears (between two checkpoint writes).
    let marker = killed.join("checkpoint/state_0000000006.npy");
    assert!(kill_when(&k, &marker), "the run ended before it was killed");
    assert!(!killed.join("summary.json").exists());
    ok(&resume("interference", &killed, &[]));
    same_outputs(&whole, &killed);

    // A scan killed inside its second batch.
    let sw = fresh_dir("kill-scan-whole");
    let sk = fresh_dir("kill-scan-killed");
    let mut a = vec!["scan", "--q-points", "3", "--batch", "2"];
    a.extend_from_slice(&long[..long.len() - 3]);
    a.push("--quiet");
    let mut w = a.clone();
    w.extend(["--out", s(&sw)]);
    ok(&lindblad(&w));
    let mut k = a.clone();
    k.extend(["--out", s(&sk)]);
    let marker = sk.join("batches/001/checkpoint/state_0000000004.npy");
    assert!(
        kill_when(&k, &marker),
        "the scan ended before it was killed"
    );
    assert!(sk.join("batches/000/result.json").is_file());
    assert!(!sk.join("batches/001/result.json").exists());
    ok(&resume("scan", &sk, &[]));
    same_outputs(&sw, &sk);
    for d in [whole, killed, sw, sk] {
        std::fs::remove_dir_all(&d).ok();
    }
}

/// 3 resonant angles, one point per batch, 16×32 for 0.2 orbit (4 intervals, 4 checkpoints).
const SCAN: &[&str] = &[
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

fn scan(dir: &Path, extra: &[&str]) -> Output {
    let mut a = vec!["scan"];
    a.extend_from_slice(SCAN);
    a.extend_from_slice(extra);
    a.extend(["--out", s(dir)]);
    lindblad(&a)
}

#[test]
fn scan_resumed_run_by_tasks_or_collected_again_gives_the_same_outputs() {
    let _g = gpu_lock();
    let whole = fresh_dir("scan-whole");
    ok(&scan(&whole, &[]));
    let s0 = json(&whole.join("summary.json"));
    assert_eq!(s0["points"].as_array().unwrap().len(), 3);
    assert_eq!(s0["batches"], 3);
    assert!(s0["projection_n1"]["amplitude"].is_f64(), "{s0}");
    assert!(s0["noise_floor"]["single_B_sd"].is_f64(), "{s0}");

    // Stopped inside batch 0, then inside batch 1 (3 + 3 checkpoints of 4 + 4).
    let pieces = fresh_dir("scan-pieces");
    ok(&scan(&pieces, &["--stop-after-outputs", "3"]));
    assert!(pieces.join("batches/000/checkpoint").is_dir());
    assert!(!pieces.join("summary.json").exists());
    ok(&resume("scan", &pieces, &["--stop-after-outputs", "3"]));
    assert!(pieces.join("batches/000/result.json").is_file());
    assert!(!pieces.join("batches/000/checkpoint").exists());
    assert!(!pieces.join("batches/001/result.json").exists());
    ok(&resume("scan", &pieces, &[]));
    same_outputs(&whole, &pieces);

    // The same scan batch by batch, as array tasks run it, in any order, then collected;
    // a repeated task does nothing.
    let tasks = fresh_dir("scan-tasks");
    ok(&scan(&tasks, &["--stop-after-outputs", "1"]));
    for k in ["2", "0", "1", "1"] {
        ok(&lindblad(&[
            "scan",
            "--task",
            k,
            "--quiet",
            "--out",
            s(&tasks),
        ]));
    }
    // Each batch folder says how it is run.
    let cmd = std::fs::read_to_string(tasks.join("batches/002/command")).unwrap();
    assert!(cmd.contains("scan --task 2 --out"), "{cmd}");
    ok(&lindblad(&["scan", "--collect", s(&tasks), "--quiet"]));
    same_outputs(&whole, &tasks);

    // Collect with a batch missing: exit 1, the missing points named, nothing written.
    let missing = fresh_dir("scan-missing");
    ok(&scan(&missing, &["--stop-after-outputs", "1"]));
    ok(&lindblad(&[
        "scan",
        "--task",
        "0",
        "--quiet",
        "--out",
        s(&missing),
    ]));
    ok(&lindblad(&[
        "scan",
        "--task",
        "2",
        "--quiet",
        "--out",
        s(&missing),
    ]));
    let out = lindblad(&["scan", "--collect", s(&missing)]);
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let label = s0["points"][1]["label"].as_str().unwrap();
    assert!(
        err.contains("batch 1") && err.contains(label) && err.contains("--task"),
        "{err}"
    );
    assert!(!missing.join("scan.csv").exists());
    assert!(!missing.join("summary.json").exists());
    for d in [whole, pieces, tasks, missing] {
        std::fs::remove_dir_all(&d).ok();
    }
}

/// Change one byte of `p` at `at` (from the end when negative).
fn flip(p: &Path, at: i64) -> Vec<u8> {
    let orig = std::fs::read(p).unwrap();
    let mut v = orig.clone();
    let i = if at < 0 {
        (v.len() as i64 + at) as usize
    } else {
        at as usize
    };
    v[i] ^= 0x10;
    std::fs::write(p, v).unwrap();
    orig
}

fn only_state_file(dir: &Path) -> PathBuf {
    let v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(".npy"))
        .collect();
    assert_eq!(v.len(), 1, "{v:?}");
    v[0].clone()
}

#[test]
fn a_truncated_or_bit_flipped_checkpoint_is_reported_and_not_resumed_from() {
    let _g = gpu_lock();
    let dir = fresh_dir("corrupt");
    ok(&interference(&dir, &["--stop-after-outputs", "2"]));
    let ck = dir.join("checkpoint");
    let state = only_state_file(&ck);
    let name = state.file_name().unwrap().to_str().unwrap().to_string();
    // One bit in the middle of the GPU state; then the state cut short.
    let orig = flip(&state, -1000);
    input_error(
        &resume("interference", &dir, &[]),
        &["corrupt", &name, "CRC"],
    );
    std::fs::write(&state, &orig[..orig.len() - 8]).unwrap();
    input_error(
        &resume("interference", &dir, &[]),
        &["corrupt", &name, "truncated"],
    );
    std::fs::write(&state, &orig).unwrap();
    // The sample log: a flipped bit, then too short.
    let log = ck.join("samples.f64");
    let orig_log = flip(&log, 20);
    input_error(
        &resume("interference", &dir, &[]),
        &["corrupt", "samples.f64"],
    );
    std::fs::write(&log, &orig_log[..orig_log.len() - 1]).unwrap();
    input_error(
        &resume("interference", &dir, &[]),
        &["corrupt", "samples.f64", "truncated"],
    );
    std::fs::write(&log, &orig_log).unwrap();
    // ensemble.json: a digit changed is still JSON; cut in half it is not.
    let ej = ck.join("ensemble.json");
    let orig_json = std::fs::read_to_string(&ej).unwrap();
    let at = orig_json.find("\"steps\": ").unwrap() + 9;
    let mut changed = orig_json.clone().into_bytes();
    changed[at] = if changed[at] == b'9' { b'8' } else { b'9' };
    std::fs::write(&ej, &changed).unwrap();
    input_error(
        &resume("interference", &dir, &[]),
        &["corrupt", "ensemble.json"],
    );
    std::fs::write(&ej, &orig_json[..orig_json.len() / 2]).unwrap();
    input_error(
        &resume("interference", &dir, &[]),
        &["corrupt", "ensemble.json"],
    );
    // Nothing was written by the refused resumes; restored, the run goes on.
    assert_eq!(json(&dir.join("summary.json"))["status"], "stopped");
    std::fs::write(&ej, &orig_json).unwrap();
    ok(&resume("interference", &dir, &[]));
    assert_eq!(json(&dir.join("summary.json"))["status"], "finished");
    std::fs::remove_dir_all(&dir).ok();
}

/// `lindblad run`'s checkpoint carries the same checks as the interference one's.
#[test]
fn a_bit_flipped_run_checkpoint_is_reported_and_not_resumed_from() {
    let _g = gpu_lock();
    let run = fresh_dir("corrupt-run");
    let r = |extra: &[&str]| {
        let mut a = vec![
            "run",
            "--preset",
            "demo",
            "--grid",
            "16x32",
            "--orbits",
            "0.2",
            "--window",
            "0.1:0.2",
            "--set",
            "run.output_every=0.05",
            "--quiet",
            "--out",
        ];
        a.push(s(&run));
        a.extend_from_slice(extra);
        lindblad(&a)
    };
    ok(&r(&["--stop-after-outputs", "1"]));
    let state = only_state_file(&run.join("checkpoint"));
    let orig = flip(&state, -8);
    input_error(&resume("run", &run, &[]), &["corrupt", "CRC"]);
    std::fs::write(&state, &orig).unwrap();
    ok(&resume("run", &run, &[]));
    std::fs::remove_dir_all(&run).ok();
}

#[test]
fn a_resume_with_another_binary_or_adapter_is_refused_unless_forced() {
    let _g = gpu_lock();
    let dir = fresh_dir("identity");
    ok(&interference(&dir, &["--stop-after-outputs", "1"]));
    let pf = dir.join("provenance.json");
    let orig = std::fs::read_to_string(&pf).unwrap();
    let mut p: Value = serde_json::from_str(&orig).unwrap();
    p["adapter"] = "Some Other GPU".into();
    std::fs::write(&pf, serde_json::to_string_pretty(&p).unwrap()).unwrap();
    input_error(
        &resume("interference", &dir, &[]),
        &["Some Other GPU", "--force", "adapter"],
    );
    let mut p: Value = serde_json::from_str(&orig).unwrap();
    p["lindblad_version"] = "0.0.1".into();
    std::fs::write(&pf, serde_json::to_string_pretty(&p).unwrap()).unwrap();
    input_error(
        &resume("interference", &dir, &[]),
        &["lindblad 0.0.1", "--force"],
    );
    // The same for a scan and for `run`.
    let sd = fresh_dir("identity-scan");
    ok(&scan(&sd, &["--stop-after-outputs", "1"]));
    let spf = sd.join("provenance.json");
    let mut q: Value = serde_json::from_str(&std::fs::read_to_string(&spf).unwrap()).unwrap();
    q["adapter"] = "Some Other GPU".into();
    std::fs::write(&spf, serde_json::to_string_pretty(&q).unwrap()).unwrap();
    input_error(&resume("scan", &sd, &[]), &["Some Other GPU", "--force"]);
    // A task checks the binary against the scan (prepared where it was submitted,
    // maybe without the nodes' GPU) and the adapter against its batch's own record.
    ok(&lindblad(&[
        "scan",
        "--task",
        "1",
        "--quiet",
        "--out",
        s(&sd),
    ]));
    let bpf = sd.join("batches/000/provenance.json");
    let mut b: Value = serde_json::from_str(&std::fs::read_to_string(&bpf).unwrap()).unwrap();
    b["adapter"] = "Yet Another GPU".into();
    std::fs::write(&bpf, serde_json::to_string_pretty(&b).unwrap()).unwrap();
    input_error(
        &lindblad(&["scan", "--task", "0", "--out", s(&sd)]),
        &["Yet Another GPU", "--force"],
    );
    ok(&lindblad(&[
        "scan",
        "--task",
        "0",
        "--force",
        "--quiet",
        "--out",
        s(&sd),
    ]));
    assert!(sd.join("batches/000/result.json").is_file());
    let b = json(&bpf);
    assert_eq!(b["resumed"][0]["forced"], true, "{b}");
    q["lindblad_version"] = "0.0.1".into();
    std::fs::write(&spf, serde_json::to_string_pretty(&q).unwrap()).unwrap();
    input_error(
        &lindblad(&["scan", "--task", "2", "--out", s(&sd)]),
        &["lindblad 0.0.1", "--force"],
    );
    // --force continues and says so.
    ok(&resume("interference", &dir, &["--force"]));
    let p = json(&pf);
    assert_eq!(p["resumed"][0]["forced"], true, "{p}");
    assert_eq!(json(&dir.join("summary.json"))["status"], "finished");
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&sd).ok();
}

#[test]
fn bad_scan_and_resume_flags_exit_2_and_write_nothing() {
    let dir = fresh_dir("bad");
    // --resume of nothing; --resume with configuration flags.
    input_error(
        &resume("interference", &dir, &[]),
        &["--resume", "config.toml"],
    );
    input_error(&resume("scan", &dir, &["--grid", "16x32"]), &["--grid"]);
    // --task of a folder with no scan; --collect of one.
    input_error(
        &lindblad(&["scan", "--task", "0", "--out", s(&dir)]),
        &["scan.json"],
    );
    input_error(&lindblad(&["scan", "--collect", s(&dir)]), &["scan.json"]);
    // --stop-after-outputs 0; --force without --resume.
    input_error(
        &interference(&dir, &["--stop-after-outputs", "0"]),
        &["--stop-after-outputs", "at least 1"],
    );
    input_error(&scan(&dir, &["--force"]), &["--force", "--resume"]);
    // The three commands share these flags and their checks.
    input_error(&interference(&dir, &["--force"]), &["--force", "--resume"]);
    let run = |extra: &[&str]| {
        let mut a = vec!["run", "--preset", "demo", "--out", s(&dir)];
        a.extend_from_slice(extra);
        lindblad(&a)
    };
    input_error(&run(&["--force"]), &["--force", "--resume"]);
    input_error(
        &run(&["--stop-after-outputs", "0"]),
        &["--stop-after-outputs", "at least 1"],
    );
    // --array-max 0; --sbatch-arg without --slurm.
    input_error(
        &scan(&dir, &["--slurm", "--array-max", "0"]),
        &["--array-max", "0"],
    );
    let out = scan(&dir, &["--sbatch-arg=--time=5"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    // --slurm where there is no sbatch: the install command, nothing written.
    let mut a = vec!["scan"];
    a.extend_from_slice(SCAN);
    a.extend(["--slurm", "--out", s(&dir)]);
    let out = bin().args(&a).env("PATH", "/nonexistent").output().unwrap();
    input_error(
        &out,
        &["sbatch", "apt-get install slurm-wlm munge", "--dry-run"],
    );
    assert!(!dir.exists(), "created {}", dir.display());
}

/// Every file under `dir` with its bytes.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// `--resume`, `--task` and `--collect` act only on a folder of their own command: on
/// a finished `run`, an `interference` or a prepared `scan` folder of another command
/// they exit 2, say what the folder holds and the command that continues it, and leave
/// every byte of it as it was; a new run of another command there is refused alike.
#[test]
fn resume_task_and_collect_refuse_a_folder_of_another_command() {
    let _g = gpu_lock();
    let run = fresh_dir("kind-run");
    ok(&lindblad(&[
        "run",
        "--preset",
        "demo",
        "--grid",
        "16x32",
        "--orbits",
        "0.1",
        "--quiet",
        "--out",
        s(&run),
    ]));
    let int = fresh_dir("kind-interference");
    ok(&interference(&int, &[]));
    let sc = fresh_dir("kind-scan");
    ok(&scan(&sc, &["--slurm", "--dry-run"]));
    let before: Vec<_> = [&run, &int, &sc].iter().map(|d| tree(d)).collect();
    // A refusal says what the folder holds and the command that continues it.
    let refused_as = |out: &Output, kind: &str, want: &str, dir: &Path| {
        let what = format!("holds a lindblad `{kind}`, not a lindblad `{want}`");
        let cont = format!("lindblad {kind} --resume --out {}", s(dir));
        input_error(out, &[&what, &cont]);
    };
    for (cmd, dir, kind) in [
        ("interference", &run, "run"),
        ("scan", &run, "run"),
        ("run", &int, "interference"),
        ("scan", &int, "interference"),
        ("run", &sc, "scan"),
        ("interference", &sc, "scan"),
    ] {
        refused_as(&resume(cmd, dir, &[]), kind, cmd, dir);
    }
    for (dir, kind) in [(&run, "run"), (&int, "interference")] {
        refused_as(&lindblad(&["scan", "--collect", s(dir)]), kind, "scan", dir);
        let task = lindblad(&["scan", "--task", "0", "--out", s(dir)]);
        refused_as(&task, kind, "scan", dir);
    }
    // Nor does a new run start in one.
    input_error(
        &interference(&run, &[]),
        &["already holds a lindblad `run`; choose another folder"],
    );
    input_error(
        &scan(&int, &[]),
        &["already holds a lindblad `interference`; choose another folder"],
    );
    input_error(
        &lindblad(&[
            "run",
            "--grid",
            "16x32",
            "--orbits",
            "0.1",
            "--quiet",
            "--out",
            s(&sc),
        ]),
        &["already holds a lindblad `scan`"],
    );
    let after: Vec<_> = [&run, &int, &sc].iter().map(|d| tree(d)).collect();
    assert!(before == after, "a refused command changed a folder");
    for d in [run, int, sc] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn a_dry_run_writes_the_point_folders_and_prints_the_array_script() {
    let _g = gpu_lock();
    let dir = fresh_dir("dry");
    let out = scan(
        &dir,
        &[
            "--slurm",
            "--dry-run",
            "--array-max",
            "2",
            "--sbatch-arg=--time=5",
        ],
    );
    ok(&out);
    let script = text(&out.stdout);
    assert!(script.starts_with("#!/bin/bash"), "{script}");
    for want in [
        "#SBATCH --array=0-2%2",
        "#SBATCH --time=5",
        "--task \"$SLURM_ARRAY_TASK_ID\"",
        "--dependency=afterok:",
    ] {
        assert!(script.contains(want), "no {want:?} in\n{script}");
    }
    for f in [
        "scan.json",
        "config.toml",
        "provenance.json",
        "slurm/array.sh",
        "slurm/collect.sh",
        "batches/000/members/00.toml",
        "batches/000/members/01.toml",
        "batches/002/command",
    ] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    let collect = std::fs::read_to_string(dir.join("slurm/collect.sh")).unwrap();
    assert!(collect.contains("scan --collect"), "{collect}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_blown_up_interference_or_scan_batch_exits_1_and_keeps_its_folder() {
    let _g = gpu_lock();
    // One step of half an orbit: the disc goes negative in the first interval.
    let bad = [
        "--preset",
        "paper-2to1-small",
        "--grid",
        "16x32",
        "--orbits",
        "2",
        "--window",
        "0:2",
        "--set",
        "run.output_every=1",
        "--set",
        "run.torque_samples_per_orbit=1",
        "--set",
        "numerics.fixed_dt=6",
        "--quiet",
    ];
    let dir = fresh_dir("blown");
    let mut a = vec!["interference"];
    a.extend_from_slice(&bad);
    a.extend(["--out", s(&dir)]);
    let out = lindblad(&a);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("surface density"));
    let sm = json(&dir.join("summary.json"));
    assert_eq!(sm["status"], "failed");
    assert!(sm["error"].as_str().unwrap().contains("orbit"), "{sm}");
    for f in ["config.toml", "provenance.json", "members/pair.toml"] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    let sd = fresh_dir("blown-scan");
    let mut a = vec!["scan", "--q-points", "3", "--batch", "2"];
    a.extend_from_slice(&bad);
    a.extend(["--out", s(&sd)]);
    assert_eq!(lindblad(&a).status.code(), Some(1));
    let sm = json(&sd.join("batches/000/summary.json"));
    assert_eq!(sm["status"], "failed");
    assert!(sd.join("scan.json").is_file());
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&sd).ok();
}
