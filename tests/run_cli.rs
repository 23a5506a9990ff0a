//! `lindblad run`, `bench` and `adapters` as a user calls them (the binary itself).
//!
//! GPU tests take `common::gpu_lock`, so that only one process uses the software
//! adapter at a time, and none of them skips: without an adapter they fail with its
//! message.
mod common;

use common::{bin, fresh_dir, gpu_lock, lindblad, ok, summary, text};
use std::path::Path;
use std::process::Output;

/// A tiny run: 24×48, 0.6 orbits, an output every 0.2 orbits (3 outputs of 4 intervals).
/// (`--preset demo` unless the extra flags name another preset.)
const TINY: &[&str] = &[
    "--grid",
    "24x48",
    "--orbits",
    "0.6",
    "--window",
    "0.2:0.6",
    "--set",
    "run.output_every=0.2",
    "--quiet",
];

fn run_tiny(dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run"];
    if !extra.contains(&"--preset") {
        args.extend(["--preset", "demo"]);
    }
    args.extend_from_slice(TINY);
    args.extend_from_slice(extra);
    args.push("--out");
    args.push(dir.to_str().unwrap());
    lindblad(&args)
}

#[test]
fn run_writes_every_documented_file() {
    let _g = gpu_lock();
    let dir = fresh_dir("files");
    ok(&run_tiny(&dir, &[]));
    // config.toml is the resolved config and reads back.
    let cfg = lindblad::config::Config::from_file(&dir.join("config.toml")).unwrap();
    assert_eq!((cfg.grid.nr, cfg.grid.nphi), (24, 48));
    let names = ["B", "A"];
    let rows = check_torques_csv(&dir, &names);
    let prof = check_torque_profile(&dir);
    check_summary(&dir, &names, &rows, &prof);
    check_snapshots_frames_and_checkpoint(&dir);
    check_rerun_and_resume(&dir);
    std::fs::remove_dir_all(&dir).ok();
}

/// torques.csv of `run_writes_every_documented_file`'s run; returns its rows.
fn check_torques_csv(dir: &Path, names: &[&str]) -> Vec<Vec<f64>> {
    // torques.csv: header, one line per sample interval (0.6 orbits × 20).
    let csv = std::fs::read_to_string(dir.join("torques.csv")).unwrap();
    let mut lines = csv.lines();
    let mut want = String::from("t,orbit");
    for n in names {
        want += &format!(",{n}_torque,{n}_power,{n}_torque_mean,{n}_power_mean");
    }
    assert_eq!(lines.next().unwrap(), want);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 12);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 2 + 4 * names.len());
        assert!(r.iter().all(|v| v.is_finite()));
        assert!((r[1] - k as f64 / 20.0).abs() < 1e-6, "orbit column {r:?}");
        assert!((r[0] / r[1] - std::f64::consts::TAU).abs() < 1e-9 || k == 0);
    }
    rows
}

/// torque_profile.csv of `run_writes_every_documented_file`'s run; returns its rows.
fn check_torque_profile(dir: &Path) -> Vec<Vec<f64>> {
    // torque_profile.csv: r plus two columns per body, one line per row.
    let prof = std::fs::read_to_string(dir.join("torque_profile.csv")).unwrap();
    let mut lines = prof.lines();
    assert_eq!(
        lines.next().unwrap(),
        "r,B_dtau_dr,B_tau_cumulative,A_dtau_dr,A_tau_cumulative"
    );
    let prof: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    assert_eq!(prof.len(), 24);
    assert!(prof.windows(2).all(|w| w[1][0] > w[0][0]));
    prof
}

/// summary.json of `run_writes_every_documented_file`'s run, against the torques'
/// `rows` and the profile `prof`.
fn check_summary(dir: &Path, names: &[&str], rows: &[Vec<f64>], prof: &[Vec<f64>]) {
    // summary.json: keys, window, the cumulative torque ends at the mean torque.
    let s = summary(dir);
    for k in [
        "adapter",
        "backend",
        "grid",
        "members",
        "steps",
        "orbits",
        "wall_seconds",
        "cell_updates_per_second",
        "planets",
        "precision",
        "kernels_per_step",
        "status",
    ] {
        assert!(s.get(k).is_some(), "summary lacks `{k}`: {s}");
    }
    assert_eq!(s["status"], "finished");
    assert_eq!(s["grid"], serde_json::json!([24, 48]));
    assert_eq!(s["members"], 1);
    assert!(s["steps"].as_u64().unwrap() > 0);
    assert!((s["orbits"].as_f64().unwrap() - 0.6).abs() < 1e-6);
    assert!(s["cell_updates_per_second"].as_f64().unwrap() > 0.0);
    let planets = s["planets"].as_array().unwrap();
    assert_eq!(planets.len(), 2);
    for (k, p) in planets.iter().enumerate() {
        assert_eq!(p["name"], names[k]);
        for key in [
            "mass",
            "a",
            "e",
            "torque_mean",
            "power_mean",
            "adot",
            "edot",
            "window",
        ] {
            assert!(p.get(key).is_some(), "planet lacks `{key}`: {p}");
        }
        let w = p["window"].as_array().unwrap();
        assert!((w[0].as_f64().unwrap() - 0.2).abs() < 1e-6, "{w:?}");
        assert!((w[1].as_f64().unwrap() - 0.6).abs() < 1e-6, "{w:?}");
        // Σ_r of the window-mean row torques = the window-mean torque.
        let tau = p["torque_mean"].as_f64().unwrap();
        let cum = prof.last().unwrap()[2 + 2 * k];
        assert!(
            (cum - tau).abs() <= 1e-9 * tau.abs().max(1e-30),
            "{cum} vs {tau}"
        );
        // and the window mean is the mean of the torques.csv interval means.
        let col = 4 + 4 * k;
        let from_csv: f64 = rows[4..].iter().map(|r| r[col]).sum::<f64>() / 8.0;
        assert!(
            (from_csv - tau).abs() <= 1e-6 * tau.abs(),
            "{from_csv} vs {tau}"
        );
    }
}

/// The snapshots, frames and checkpoint of `run_writes_every_documented_file`'s run.
fn check_snapshots_frames_and_checkpoint(dir: &Path) {
    // Snapshots: (3, nr, nphi) float32, Σ > 0, and times.csv.
    for k in 0..3 {
        let p = dir.join(format!("snapshots/snap_{k:04}.npy"));
        let (shape, data) = lindblad::output::npy::read_npy_f32(&p).unwrap();
        assert_eq!(shape, vec![3, 24, 48]);
        assert!(data[..24 * 48].iter().all(|&x| x > 0.0));
    }
    assert!(!dir.join("snapshots/snap_0003.npy").exists());
    let times = std::fs::read_to_string(dir.join("snapshots/times.csv")).unwrap();
    let times: Vec<&str> = times.lines().collect();
    assert_eq!(times[0], "index,t,orbit");
    assert_eq!(times.len(), 4);
    // Frames, two per output.
    for k in 0..3 {
        for kind in ["polar", "disc"] {
            let p = dir.join(format!("frames/frame_{k:04}_{kind}.png"));
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(&bytes[1..4], b"PNG", "{}", p.display());
        }
    }
    // A checkpoint: run.json and exactly one state file.
    let states: Vec<_> = std::fs::read_dir(dir.join("checkpoint"))
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("state_"))
        .collect();
    assert_eq!(states.len(), 1);
    assert!(dir.join("checkpoint/run.json").is_file());
}

/// `run_writes_every_documented_file`'s folder run again: refused without --resume,
/// and with it nothing left to do.
fn check_rerun_and_resume(dir: &Path) {
    // The same folder again without --resume: refused, nothing touched.
    let before = std::fs::read(dir.join("torques.csv")).unwrap();
    let again = run_tiny(dir, &[]);
    assert_eq!(again.status.code(), Some(2), "{}", text(&again.stderr));
    assert!(text(&again.stderr).contains("--resume"));
    assert_eq!(std::fs::read(dir.join("torques.csv")).unwrap(), before);
    // --resume of a finished run: nothing to do.
    let out = lindblad(&["run", "--resume", "--quiet", "--out", dir.to_str().unwrap()]);
    ok(&out);
    assert_eq!(std::fs::read(dir.join("torques.csv")).unwrap(), before);
    assert_eq!(summary(dir)["status"], "finished");
}

#[test]
fn bad_input_exits_2_and_creates_nothing() {
    let cases: &[&[&str]] = &[
        &["--set", "disc.aspect_ratio=-0.05"],
        &["--set", "disc.no_such_key=1"],
        &["--set", "planet.Z.e=0.1"],
        &["--grid", "24by48"],
        &["--grid", "0x48"],
        &["--window", "0.5:0.9"],
        &["--set", "output.frame_size=100"],
    ];
    for (k, extra) in cases.iter().enumerate() {
        let dir = fresh_dir(&format!("bad{k}"));
        let out = run_tiny(&dir, extra);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{extra:?}: {}",
            text(&out.stderr)
        );
        assert!(!text(&out.stderr).is_empty(), "{extra:?}: no message");
        assert!(!dir.exists(), "{extra:?} created {}", dir.display());
    }
    // Unknown preset, missing config file.
    for args in [
        vec!["--preset", "no-such-preset"],
        vec!["--config", "/no/such/config.toml"],
    ] {
        let dir = fresh_dir("badbase");
        let mut a = vec!["run"];
        a.extend(args.iter().copied());
        a.extend(["--out", dir.to_str().unwrap()]);
        let out = lindblad(&a);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(!dir.exists());
    }
    // --resume of a folder that holds no run, and --resume with config flags.
    let dir = fresh_dir("noresume");
    let out = lindblad(&["run", "--resume", "--out", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(!dir.exists());
    let out = run_tiny(&dir, &["--resume"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(!dir.exists());
    // A non-empty folder that is not a run.
    let dir = fresh_dir("foreign");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let out = run_tiny(&dir, &[]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
    assert_eq!(names.len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn resume_is_bit_identical_to_an_uninterrupted_run() {
    let _g = gpu_lock();
    resume_matches("f32", &[]);
}

/// f64 state and a passive particle: the checkpoint keeps every bit of both.
#[test]
fn resume_is_bit_identical_in_f64_with_a_passive() {
    let _g = gpu_lock();
    let s = resume_matches(
        "f64",
        &[
            "--preset",
            "paper-single-outer-small",
            "--set",
            "numerics.precision=f64",
        ],
    );
    assert_eq!(s["precision"], "f64");
    let passives: Vec<_> = s["planets"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["passive"] == true)
        .collect();
    assert_eq!(passives.len(), 1, "{s}");
    assert_eq!(passives[0]["mass"], 0.0);
    assert!(passives[0]["torque_mean"].is_f64());
}

/// Run whole and in three pieces (with a simulated crash); returns the summary.
fn resume_matches(tag: &str, extra: &[&str]) -> serde_json::Value {
    let a = fresh_dir(&format!("whole-{tag}"));
    let b = fresh_dir(&format!("pieces-{tag}"));
    ok(&run_tiny(&a, extra));
    let mut first_args = extra.to_vec();
    first_args.extend(["--stop-after-outputs", "1"]);
    let first = run_tiny(&b, &first_args);
    ok(&first);
    assert_eq!(summary(&b)["status"], "stopped");
    assert!(!b.join("snapshots/snap_0001.npy").exists());
    // Simulate a crash after the checkpoint: garbage appended to torques.csv must go.
    let mut csv = std::fs::read(b.join("torques.csv")).unwrap();
    csv.extend_from_slice(b"9.99,1.59,garbage from a killed run\n");
    std::fs::write(b.join("torques.csv"), csv).unwrap();
    let bs = b.to_str().unwrap();
    ok(&lindblad(&[
        "run",
        "--resume",
        "--quiet",
        "--out",
        bs,
        "--stop-after-outputs",
        "1",
    ]));
    ok(&lindblad(&["run", "--resume", "--quiet", "--out", bs]));
    assert_eq!(summary(&b)["status"], "finished");
    for f in [
        "torques.csv",
        "torque_profile.csv",
        "snapshots/snap_0002.npy",
        "snapshots/times.csv",
        "config.toml",
    ] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs after resuming"
        );
    }
    let (sa, sb) = (summary(&a), summary(&b));
    for k in ["steps", "t", "planets", "window"] {
        assert_eq!(sa[k], sb[k], "summary `{k}`");
    }
    std::fs::remove_dir_all(&a).ok();
    std::fs::remove_dir_all(&b).ok();
    sb
}

#[test]
fn a_blown_up_run_keeps_its_files_and_exits_1() {
    let _g = gpu_lock();
    let dir = fresh_dir("failed");
    // One step of half an orbit: the disc goes negative in the first interval.
    let out = lindblad(&[
        "run",
        "--preset",
        "demo",
        "--grid",
        "24x48",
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
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("surface density"));
    let s = summary(&dir);
    assert_eq!(s["status"], "failed");
    assert!(s["error"].as_str().unwrap().contains("surface density"));
    assert!(dir.join("config.toml").is_file());
    assert!(std::fs::read_to_string(dir.join("torques.csv"))
        .unwrap()
        .starts_with("t,orbit,B_torque"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn adapters_lists_at_least_one_with_f64_flag() {
    let _g = gpu_lock();
    let out = lindblad(&["adapters", "--json"]);
    ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let list = v.as_array().unwrap();
    assert!(!list.is_empty(), "wgpu sees no adapter");
    for a in list {
        assert!(a["shader_f64"].is_boolean(), "{a}");
        assert!(a["name"].is_string(), "{a}");
    }
    let table = lindblad(&["adapters"]);
    ok(&table);
    assert!(text(&table.stdout).starts_with("name"));
}

#[test]
fn bench_prints_json_with_a_positive_rate() {
    let _g = gpu_lock();
    let out = lindblad(&[
        "bench",
        "--grid",
        "32x64",
        "--steps",
        "40",
        "--members",
        "2",
    ]);
    ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", text(&out.stdout)));
    assert!(v["cell_updates_per_second"].as_f64().unwrap() > 0.0);
    assert!(v["steps"].as_u64().unwrap() >= 40);
    assert!(v["wall_seconds"].as_f64().unwrap() > 0.0);
    assert_eq!(v["grid"], serde_json::json!([32, 64]));
    assert_eq!(v["members"], 2);
    for k in ["adapter", "backend", "precision", "kernels_per_step"] {
        assert!(v.get(k).is_some(), "bench lacks `{k}`");
    }
    let n = v["kernels_per_step"].as_u64().unwrap() as usize;
    match &v["kernel_fraction"] {
        serde_json::Value::Null => {}
        serde_json::Value::Object(m) => {
            assert_eq!(m.len(), n);
            let sum: f64 = m.values().map(|x| x.as_f64().unwrap()).sum();
            assert!((sum - 1.0).abs() < 1e-9, "{m:?}");
        }
        other => panic!("kernel_fraction {other}"),
    }
}

const SWEEP: &[&str] = &[
    "bench",
    "--sweep",
    "--grids",
    "48x80,96x160",
    "--member-counts",
    "1,2",
    "--seconds",
    "0.2",
];

/// The table's column titles, in order (`src/run/bench/sweep.rs`).
const SWEEP_COLUMNS: [&str; 11] = [
    "grid",
    "members",
    "steps",
    "intervals",
    "wall s",
    "s/step",
    "cell upd/s",
    "efficiency",
    "source",
    "transport",
    "note",
];

/// `bench --sweep`: a header line, the column titles, one row per grid × member
/// count with a positive step count and rate; `--json` has the same cases with the
/// same fields. The shape, not the speed.
#[test]
fn bench_sweep_prints_a_table_and_the_same_cases_as_json() {
    let _g = gpu_lock();
    let out = lindblad(SWEEP);
    ok(&out);
    check_sweep_table(&text(&out.stdout));
    let mut args = SWEEP.to_vec();
    args.push("--json");
    let out = lindblad(&args);
    ok(&out);
    check_sweep_json(&out.stdout);
}

/// SWEEP's cases, in the order the sweep runs them: (grid, members).
const SWEEP_CASES: [(&str, usize); 4] = [("48x80", 1), ("48x80", 2), ("96x160", 1), ("96x160", 2)];

/// The table `bench --sweep` prints for SWEEP.
fn check_sweep_table(table: &str) {
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines[0].starts_with("adapter: "), "{table}");
    for k in ["backend: ", "precision: f32"] {
        assert!(lines[0].contains(k), "header lacks {k}: {table}");
    }
    let mut at = 0;
    for c in SWEEP_COLUMNS {
        let i = lines[1][at..]
            .find(c)
            .unwrap_or_else(|| panic!("no column {c:?} in order: {table}"));
        at += i + c.len();
    }
    let rows = &lines[2..];
    assert_eq!(rows.len(), 4, "{table}");
    for (row, (grid, members)) in rows.iter().zip(SWEEP_CASES) {
        let f: Vec<&str> = row.split_whitespace().collect();
        assert!(f.len() >= 10, "{row}");
        assert_eq!(f[0], grid, "{row}");
        assert_eq!(f[1].parse::<usize>().unwrap(), members, "{row}");
        assert!(f[2].parse::<u64>().unwrap() > 0, "steps: {row}");
        assert!(f[3].parse::<u64>().unwrap() >= 1, "intervals: {row}");
        assert!(f[6].parse::<f64>().unwrap() > 0.0, "rate: {row}");
        let eff: f64 = f[7].parse().unwrap();
        assert!(eff > 0.0, "{row}");
        if members == 1 {
            assert_eq!(f[7], "1.00", "{row}");
        }
        for share in &f[8..10] {
            assert!(*share == "–" || share.ends_with('%'), "{row}");
        }
    }
}

/// The JSON `bench --sweep --json` prints for SWEEP.
fn check_sweep_json(stdout: &[u8]) {
    let v: serde_json::Value =
        serde_json::from_slice(stdout).unwrap_or_else(|e| panic!("{e}: {}", text(stdout)));
    for k in [
        "adapter",
        "backend",
        "precision",
        "kernels",
        "seconds_per_case",
    ] {
        assert!(v.get(k).is_some(), "sweep JSON lacks `{k}`: {v}");
    }
    assert_eq!(v["seconds_per_case"], 0.2);
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4, "{v}");
    for (c, (grid, members)) in cases.iter().zip(SWEEP_CASES) {
        let (nr, nphi) = grid.split_once('x').unwrap();
        let g = serde_json::json!([nr.parse::<u64>().unwrap(), nphi.parse::<u64>().unwrap()]);
        assert_eq!(c["grid"], g, "{c}");
        assert_eq!(c["members"], members, "{c}");
        assert!(c["error"].is_null(), "{c}");
        let steps = c["steps"].as_u64().unwrap();
        let wall = c["wall_seconds"].as_f64().unwrap();
        let per = c["seconds_per_step"].as_f64().unwrap();
        assert!(steps > 0 && wall > 0.0, "{c}");
        assert!((per * steps as f64 / wall - 1.0).abs() < 1e-9, "{c}");
        assert!(c["cell_updates_per_second"].as_f64().unwrap() > 0.0, "{c}");
        let eff = c["ensemble_efficiency"].as_f64().unwrap();
        if members == 1 {
            assert_eq!(eff, 1.0, "{c}");
        }
        match &c["kernel_fraction"] {
            serde_json::Value::Null => {}
            serde_json::Value::Object(m) => {
                let sum: f64 = m.values().map(|x| x.as_f64().unwrap()).sum();
                assert!((sum - 1.0).abs() < 1e-9, "{m:?}");
            }
            other => panic!("kernel_fraction {other}"),
        }
    }
}

/// Bad sweep flags exit 2 with the flag, the value and what is allowed, before any
/// case runs (and without a GPU for the lists).
#[test]
fn bench_sweep_bad_flags_exit_2() {
    let cases: &[(&[&str], &str)] = &[
        (&["--grids", ""], "--grids"),
        (&["--grids", "96x160,abc"], "--grids"),
        (&["--grids", "96x0"], "--grids"),
        (&["--member-counts", "1,0"], "--member-counts"),
        (&["--member-counts", ""], "--member-counts"),
        (&["--seconds", "0"], "--seconds"),
        (&["--seconds", "-1"], "--seconds"),
        (&["--grid", "96x160"], "--grid"),
    ];
    for (extra, flag) in cases {
        let mut args = vec!["bench", "--sweep"];
        args.extend_from_slice(extra);
        let out = lindblad(&args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}: {}", text(&out.stdout));
    }
    // The sweep's flags need --sweep.
    let out = lindblad(&["bench", "--grids", "96x160"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--sweep"));
}

/// On a headless machine (no XDG_RUNTIME_DIR) Mesa's device-select layer made
/// libwayland print an error for every Vulkan instance; no command may print it. A
/// real adapter problem is still reported: a backend that this platform lacks exits 2
/// with the message that says how to get an adapter.
#[test]
fn headless_commands_print_no_display_server_noise() {
    let _g = gpu_lock();
    let out = bin()
        .args(["adapters"])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .output()
        .unwrap();
    ok(&out);
    let err = text(&out.stderr);
    assert!(!err.contains("XDG_RUNTIME_DIR"), "stderr: {err}");
    assert!(
        text(&out.stdout).contains("Vulkan"),
        "{}",
        text(&out.stdout)
    );

    let missing = bin()
        .args(["adapters", "--backend", "metal"])
        .env_remove("XDG_RUNTIME_DIR")
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2));
    assert!(
        text(&missing.stderr).contains("mesa-vulkan-drivers"),
        "{}",
        text(&missing.stderr)
    );
}

/// `--orbits N` alone on a preset whose window and cadence do not fit: the run goes
/// ahead over the last half, with one output at the end, said in one line; under
/// `--quiet` not even that line.
#[test]
fn orbits_alone_fits_the_window_and_says_so_in_one_line() {
    let _g = gpu_lock();
    for quiet in [false, true] {
        let dir = fresh_dir(&format!("orbits-alone-{quiet}"));
        let mut args = vec![
            "run", "--preset", "demo", "--grid", "16x32", "--orbits", "0.2", "--out",
        ];
        args.push(dir.to_str().unwrap());
        if quiet {
            args.push("--quiet");
        }
        let out = lindblad(&args);
        ok(&out);
        let err = text(&out.stderr);
        let notes: Vec<&str> = err
            .lines()
            .filter(|l| l.starts_with("lindblad: --orbits 0.2:"))
            .collect();
        if quiet {
            assert!(err.is_empty(), "--quiet, yet stderr: {err}");
        } else {
            assert_eq!(notes.len(), 1, "stderr: {err}");
            assert!(
                notes[0].contains("[0.1, 0.2]") && notes[0].contains("output_every"),
                "{err}"
            );
        }
        let s = summary(&dir);
        assert_eq!(s["window_requested"], serde_json::json!([0.1, 0.2]));
        assert_eq!(s["outputs"], 1);
        std::fs::remove_dir_all(&dir).ok();
    }
}

/// `presets` lists every built-in preset, one line each with its description.
#[test]
fn presets_lists_every_preset_with_its_description() {
    let out = lindblad(&["presets"]);
    ok(&out);
    let listing = text(&out.stdout);
    for name in lindblad::config::preset_names() {
        let line = listing
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("no line for {name} in\n{listing}"));
        let description = lindblad::config::preset_description(name);
        assert!(!description.is_empty(), "{name} has no description");
        assert!(line.ends_with(description), "{line}");
    }
}
