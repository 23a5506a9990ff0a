//! `lindblad export --format fargo3d` and `lindblad import-fargo3d` as a user calls
//! them. The export is read back the way FARGO3D's documentation and its users'
//! scripts read an output folder — `variables.par` split into NAME value, NX and NY
//! from it, `np.fromfile(...).reshape(NY, NX)` of raw float64, `domain_x.dat` with
//! NX+1 edges, `domain_y.dat` with NY+1 edges and 3 ghost edges each side — here in
//! Rust, independently of the exporter's code, and compared with lindblad's own
//! snapshot.
mod common;

use common::{fresh_dir, gpu_lock, input_error, lindblad, ok, s};
use lindblad::config::Config;
use lindblad::output::npy::read_npy_f32;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Refused as bad input (exit 2, no panic); the message.
fn refused(out: &std::process::Output) -> String {
    input_error(out, &[])
}

/// variables.par as FARGO3D's utils/python reader takes it: `name, value = line.split()`.
fn variables(dir: &Path) -> HashMap<String, String> {
    std::fs::read_to_string(dir.join("variables.par"))
        .unwrap()
        .lines()
        .map(|l| {
            let t: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(t.len(), 2, "variables.par line `{l}`");
            (t[0].to_string(), t[1].to_string())
        })
        .collect()
}

/// np.fromfile(path) (float64, native little endian), as NY rows of NX.
fn fromfile(path: &Path, nx: usize, ny: usize) -> Vec<f64> {
    let b = std::fs::read(path).unwrap();
    assert_eq!(b.len(), nx * ny * 8, "{}", path.display());
    b.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

fn loadtxt(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// A tiny run: demo's pair at 16×32 for 0.3 orbits, snapshots at 0.15 and 0.3.
fn tiny_run(dir: &Path, extra: &[&str]) {
    let mut args = vec![
        "run",
        "--preset",
        "demo",
        "--grid",
        "16x32",
        "--orbits",
        "0.3",
        "--set",
        "run.output_every=0.15",
        "--quiet",
        "--out",
        s(dir),
    ];
    args.extend_from_slice(extra);
    ok(&lindblad(&args));
}

#[test]
fn export_reads_back_as_fargo3d_describes_and_matches_the_snapshots() {
    let _g = gpu_lock();
    let run = fresh_dir("run");
    let out = fresh_dir("export");
    tiny_run(&run, &[]);
    ok(&lindblad(&[
        "export",
        s(&run),
        "--format",
        "fargo3d",
        "--out",
        s(&out),
    ]));
    let cfg = Config::from_file(&run.join("config.toml")).unwrap();
    let (nx, ny, omega_f) = check_variables(&out, &cfg);
    let (xe, ymed) = check_mesh(&out, nx, ny);
    let times: Vec<f64> = loadtxt_csv(&run.join("snapshots/times.csv"));
    assert_eq!(times.len(), 2);
    check_fields(&run, &out, (nx, ny), &xe, &ymed, omega_f, &times);
    check_initial_state(&out, (nx, ny), &ymed, omega_f);
    check_planet_files(&run, &out, &cfg, omega_f, &times);
    check_summaries(&out, &times);
    let cfg_text = std::fs::read_to_string(out.join("planets.cfg")).unwrap();
    assert!(
        cfg_text.lines().any(|l| l.starts_with("B\t1.0\t1e-5")),
        "{cfg_text}"
    );
    assert_eq!(Config::from_file(&out.join("lindblad.toml")).unwrap(), cfg);

    let other = check_bad_input_refused(&run, &out);
    for d in [run, out, other] {
        std::fs::remove_dir_all(d).ok();
    }
}

/// The export's variables.par against the run's `cfg`; returns NX, NY, OMEGAFRAME.
fn check_variables(out: &Path, cfg: &Config) -> (usize, usize, f64) {
    let par = variables(out);
    let nx: usize = par["NX"].parse().unwrap();
    let ny: usize = par["NY"].parse().unwrap();
    assert_eq!((nx, ny), (32, 16));
    let omega_f: f64 = par["OMEGAFRAME"].parse().unwrap();
    assert_eq!(omega_f, cfg.numerics.frame_rotation);
    assert_eq!(par["XMIN"].parse::<f64>().unwrap(), -std::f64::consts::PI);
    assert_eq!(par["SIGMA0"].parse::<f64>().unwrap(), cfg.disc.sigma0);
    assert_eq!(par["ALPHA"].parse::<f64>().unwrap(), 0.01);
    (nx, ny, omega_f)
}

/// domain_x.dat and domain_y.dat; returns the azimuthal edges and the radial centres.
fn check_mesh(out: &Path, nx: usize, ny: usize) -> (Vec<f64>, Vec<f64>) {
    // Mesh: edges with FARGO3D's ghost convention.
    let xe: Vec<f64> = loadtxt(&out.join("domain_x.dat"))
        .into_iter()
        .map(|v| v[0])
        .collect();
    let ye_all: Vec<f64> = loadtxt(&out.join("domain_y.dat"))
        .into_iter()
        .map(|v| v[0])
        .collect();
    assert_eq!(xe.len(), nx + 1);
    assert_eq!(ye_all.len(), ny + 1 + 6);
    let ye = &ye_all[3..ye_all.len() - 3];
    assert!(
        (xe[0] + std::f64::consts::PI).abs() < 1e-15
            && (xe[nx] - std::f64::consts::PI).abs() < 1e-15
    );
    assert!((ye[0] - 0.2).abs() < 1e-15 && (ye[ny] - 4.0).abs() < 1e-15);
    let ymed: Vec<f64> = (0..ny).map(|j| 0.5 * (ye[j] + ye[j + 1])).collect();
    (xe, ymed)
}

/// Each output's gas fields against the run's snapshot at `times`.
fn check_fields(
    run: &Path,
    out: &Path,
    (nx, ny): (usize, usize),
    xe: &[f64],
    ymed: &[f64],
    omega_f: f64,
    times: &[f64],
) {
    // Output N = snapshot N − 1, in FARGO3D's azimuth (Xmin = −π: shifted by NX/2),
    // FARGO3D's rotating-frame vx, and the same staggering.
    for (k, _) in times.iter().enumerate() {
        let n = k + 1;
        let (shape, snap) = read_npy_f32(&run.join(format!("snapshots/snap_{k:04}.npy"))).unwrap();
        assert_eq!(shape, [3, ny, nx]);
        let dens = fromfile(&out.join(format!("gasdens{n}.dat")), nx, ny);
        let vx = fromfile(&out.join(format!("gasvx{n}.dat")), nx, ny);
        let vy = fromfile(&out.join(format!("gasvy{n}.dat")), nx, ny);
        for (j, &r) in ymed.iter().enumerate() {
            for i in 0..nx {
                let lb = j * nx + i;
                // FARGO3D's cell i' has its centre at −π + (i' + ½)Δφ = φ_i.
                let f3 = j * nx + (i + nx / 2) % nx;
                let centre = 0.5 * (xe[(i + nx / 2) % nx] + xe[(i + nx / 2) % nx + 1]);
                let phi = (i as f64 + 0.5) * std::f64::consts::TAU / nx as f64;
                assert!(
                    ((centre - phi).rem_euclid(std::f64::consts::TAU))
                        .min((phi - centre).rem_euclid(std::f64::consts::TAU))
                        < 1e-12
                );
                assert_eq!(dens[f3], snap[lb] as f64);
                assert_eq!(vy[f3], snap[ny * nx + lb] as f64);
                let vphi = snap[2 * ny * nx + lb] as f64;
                assert!((vx[f3] + omega_f * r - vphi).abs() < 1e-12, "{j} {i}");
            }
        }
    }
}

/// Output 0's gas fields.
fn check_initial_state(out: &Path, (nx, ny): (usize, usize), ymed: &[f64], omega_f: f64) {
    // Output 0: the initial state, Σ0 r^−s, v_r = 0, v_φ = r Ω_K sqrt(1 + h²(2f − 1 − s)).
    let dens0 = fromfile(&out.join("gasdens0.dat"), nx, ny);
    let vx0 = fromfile(&out.join("gasvx0.dat"), nx, ny);
    assert!(fromfile(&out.join("gasvy0.dat"), nx, ny)
        .iter()
        .all(|&v| v == 0.0));
    for (j, &r) in ymed.iter().enumerate() {
        let sigma = 3e-5 * r.powf(-0.5);
        let vphi = r.powf(-0.5) * (1.0 - 0.05f64.powi(2) * 1.5).sqrt();
        assert!((dens0[j * nx] / sigma - 1.0).abs() < 1e-12);
        assert!((vx0[j * nx + 5] - (vphi - omega_f * r)).abs() < 1e-12);
    }
}

/// The planet, torque-monitor and bigplanet files of each body of `cfg`.
fn check_planet_files(run: &Path, out: &Path, cfg: &Config, omega_f: f64, times: &[f64]) {
    // Planets: one line per output, `N x y z vx vy vz m t OmegaFrame`, in the frame's axes.
    let orbits = lindblad::planets::orbits_of(cfg).unwrap();
    for (k, o) in orbits.iter().enumerate() {
        let p = loadtxt(&out.join(format!("planet{k}.dat")));
        assert_eq!(p.len(), 3);
        for (n, row) in p.iter().enumerate() {
            assert_eq!(row.len(), 10);
            assert_eq!(row[0], n as f64);
            let t = row[8];
            assert_eq!(t, if n == 0 { 0.0 } else { times[n - 1] });
            assert_eq!(row[7], o.mu);
            let st = o.state(t);
            let (sn, cs) = (omega_f * t).sin_cos();
            // Rotating the frame's coordinates by +Ω_f t gives the inertial state back.
            assert!((cs * row[1] - sn * row[2] - st.pos.x).abs() < 1e-12);
            assert!((sn * row[1] + cs * row[2] - st.pos.y).abs() < 1e-12);
            assert!((cs * row[4] - sn * row[5] - st.vel.x).abs() < 1e-12);
            assert!((sn * row[4] + cs * row[5] - st.vel.y).abs() < 1e-12);
        }
        // Torque monitor and fine-grained planet file: one line per torque sample.
        let torques = std::fs::read_to_string(run.join("torques.csv")).unwrap();
        let mut rows = torques.lines();
        let header: Vec<&str> = rows.next().unwrap().split(',').collect();
        let col = header
            .iter()
            .position(|h| *h == format!("{}_torque", o.name))
            .unwrap();
        let want: Vec<(f64, f64)> = rows
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[0].parse().unwrap(), f[col].parse().unwrap())
            })
            .collect();
        let mon = loadtxt(&out.join(format!("monitor/gas/torq_planet_{k}.dat")));
        assert_eq!(mon.len(), want.len());
        assert_eq!(want.len(), 6);
        for (m, (t, tq)) in mon.iter().zip(&want) {
            assert_eq!((m[0], m[1]), (*t, *tq));
        }
        let big = loadtxt(&out.join(format!("bigplanet{k}.dat")));
        assert_eq!(big.len(), want.len());
        assert_eq!(
            big.iter().map(|r| r[0]).collect::<Vec<_>>(),
            [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]
        );
    }
}

/// summary{N}.dat of each output.
fn check_summaries(out: &Path, times: &[f64]) {
    // summary{N}.dat per output, in FARGO3D's sections: the output's time, MSTAR,
    // and each planet's state (`#### Planet k out of n`, then x y z vx vy vz mass).
    assert!(!out.join("summary3.dat").exists());
    for n in 0..3 {
        let text = std::fs::read_to_string(out.join(format!("summary{n}.dat"))).unwrap();
        let t = if n == 0 { 0.0 } else { times[n - 1] };
        assert!(
            text.contains(&format!("OUTPUT {n} at simulation time {t}\n")),
            "{text}"
        );
        assert!(text.contains("PREPROCESSOR MACROS SECTION") && text.contains("\nMSTAR = 1 = 1\n"));
        let lines: Vec<&str> = text.lines().collect();
        let k = lines
            .iter()
            .position(|l| *l == "#### Planet 1 out of 2")
            .unwrap();
        let row: Vec<f64> = lines[k + 1]
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        let p = loadtxt(&out.join("planet1.dat"));
        assert_eq!(
            row,
            [p[n][1], p[n][2], p[n][3], p[n][4], p[n][5], p[n][6], p[n][7]]
        );
    }
}

/// Exports that must be refused (exit 2, nothing written); returns the folder made
/// for them, for the caller to remove.
fn check_bad_input_refused(run: &Path, out: &Path) -> PathBuf {
    // Bad input: not a run, a non-empty --out. Exit 2, nothing written.
    let other = fresh_dir("not-a-run");
    std::fs::create_dir_all(&other).unwrap();
    let e = refused(&lindblad(&[
        "export",
        s(&other),
        "--format",
        "fargo3d",
        "--out",
        s(&fresh_dir("x1")),
    ]));
    assert!(e.contains("no lindblad run"), "{e}");
    assert!(!fresh_dir("x1").exists());
    let e = refused(&lindblad(&[
        "export",
        s(run),
        "--format",
        "fargo3d",
        "--out",
        s(out),
    ]));
    assert!(e.contains("not an empty folder"), "{e}");
    other
}

fn loadtxt_csv(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect()
}

/// FARGO3D's setups/fargo/fargo.par at a tiny grid and length (16×32, 6 samples of
/// DT = 2π/20, an output every 3), with its comments and layout, and alpha instead of ν.
const FARGO_PAR: &str = "Setup\t\t\tfargo\n\n### Disk parameters\n\n\
AspectRatio     \t0.05            Thickness over Radius in the disc\n\
Sigma0\t\t\t6.3661977237e-4\tSurface Density at r=1\n\
Alpha\t\t\t1.0e-3\n\
SigmaSlope\t\t0.5\t\tSlope for the surface density\n\
FlaringIndex\t\t0.0\t\tSlope for the aspect-ratio\n\n\
# Radial range for damping (in period-ratios). Values smaller than one\n# prevent damping.\n\n\
DampingZone 1.15\n\nTauDamp 0.3\n\n### Planet parameters\n\n\
PlanetConfig\t\tplanets/jupiter.cfg\nThicknessSmoothing \t0.6\nRocheSmoothing \t\t0.0\n\
Eccentricity\t\t0.0\nExcludeHill\t\tno\nIndirectTerm\t\tYes\n\n### Mesh parameters\n\n\
Nx\t\t\t32\t\tAzimuthal number of zones\nNy               \t16\t\tRadial number of zones\n\
Xmin\t\t\t-3.14159265358979323844\t\nXmax\t\t\t3.14159265358979323844\n\
Ymin\t\t\t0.4\t\tInner boundary radius\nYmax\t\t\t2.5\t\tOuter boundary radius\n\
OmegaFrame     \t\t1.0005\t\tAngular velocity for the frame of reference (If Frame is F).\n\
Frame\t\t\tG\t\tMethod for moving the frame of reference\n\n### Output control parameters\n\n\
DT\t\t\t0.314159265359\tPhysical time between fine-grain outputs\n\
Ninterm\t \t\t3\t\tNumber of DTs between scalar fields outputs\n\
Ntot\t\t\t6\t\tTotal number of DTs\n\nOutputDir\t\t@outputs/fargo\n\n### Plotting parameters\n\nPlotLog\t\t\tyes\n";

const JUPITER_CFG: &str = "###########################################################\n\
#   Planetary system initial configuration\n\
###########################################################\n\n\
# Planet Name \tDistance\tMass\t Accretion\tFeels Disk\tFeels Others\n\
Jupiter\t\t1.0\t\t0.001\t 0.0\t  \tNO\t\tNO\n";

fn write_setup(tag: &str, par: &str, cfg: &str) -> (PathBuf, PathBuf) {
    let d = fresh_dir(tag);
    std::fs::create_dir_all(d.join("planets")).unwrap();
    std::fs::write(d.join("fargo.par"), par).unwrap();
    std::fs::write(d.join("planets/jupiter.cfg"), cfg).unwrap();
    (d.join("fargo.par"), d)
}

#[test]
fn import_reads_the_fargo_setup() {
    let (par, dir) = write_setup("import", FARGO_PAR, JUPITER_CFG);
    let toml = dir.join("imported.toml");
    // PlanetConfig is found next to the parameter file.
    ok(&lindblad(&["import-fargo3d", s(&par), "--out", s(&toml)]));
    let c = Config::from_file(&toml).unwrap();
    assert_eq!(
        (c.grid.nr, c.grid.nphi, c.grid.r_min, c.grid.r_max),
        (16, 32, 0.4, 2.5)
    );
    assert_eq!(
        (c.disc.aspect_ratio, c.disc.sigma0, c.disc.sigma_slope),
        (0.05, 6.3661977237e-4, 0.5)
    );
    assert_eq!((c.disc.alpha, c.disc.nu), (Some(1e-3), None));
    assert!(c.damping.enabled);
    assert_eq!((c.damping.zone, c.damping.tau), (1.15, 0.3));
    assert_eq!(c.planets.len(), 1);
    let p = &c.planets[0];
    assert_eq!(
        (p.name.as_str(), p.mass, p.a, p.e, p.softening),
        ("Jupiter", 0.001, Some(1.0), 0.0, 0.6)
    );
    // Frame G: the guiding centre's mean motion, sqrt(G (M + m) / a³).
    assert_eq!(c.numerics.frame_rotation, (1.001f64).sqrt());
    assert_eq!(c.run.torque_samples_per_orbit, 20);
    assert_eq!((c.run.orbits, c.run.output_every), (6.0 / 20.0, 3.0 / 20.0));
    // Refuses to overwrite.
    let e = refused(&lindblad(&["import-fargo3d", s(&par), "--out", s(&toml)]));
    assert!(e.contains("exists"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

/// The imported fargo set-up run, exported and imported again from the export's
/// variables.par: the same configuration, and the parameters carry the file's values.
#[test]
fn an_imported_setup_round_trips_through_export() {
    let _g = gpu_lock();
    let (par, dir) = write_setup("round-trip", FARGO_PAR, JUPITER_CFG);
    let toml = dir.join("imported.toml");
    ok(&lindblad(&["import-fargo3d", s(&par), "--out", s(&toml)]));
    let c = Config::from_file(&toml).unwrap();
    let run = dir.join("run");
    let out = dir.join("export");
    ok(&lindblad(&[
        "run",
        "--config",
        s(&toml),
        "--quiet",
        "--out",
        s(&run),
    ]));
    ok(&lindblad(&[
        "export",
        s(&run),
        "--format",
        "fargo3d",
        "--out",
        s(&out),
    ]));
    let again = dir.join("again.toml");
    ok(&lindblad(&[
        "import-fargo3d",
        s(&out.join("variables.par")),
        "--planets",
        s(&out.join("planets.cfg")),
        "--out",
        s(&again),
    ]));
    assert_eq!(Config::from_file(&again).unwrap(), c);
    // And the exported parameters carry the file's values.
    let v = variables(&out);
    for (name, want) in [
        ("ASPECTRATIO", 0.05),
        ("SIGMA0", 6.3661977237e-4),
        ("ALPHA", 1e-3),
        ("SIGMASLOPE", 0.5),
        ("YMIN", 0.4),
        ("YMAX", 2.5),
        ("TAUDAMP", 0.3),
        ("DAMPINGZONE", 1.15),
        ("THICKNESSSMOOTHING", 0.6),
    ] {
        assert_eq!(v[name].parse::<f64>().unwrap(), want, "{name}");
    }
    assert_eq!(
        (
            v["NX"].as_str(),
            v["NY"].as_str(),
            v["NINTERM"].as_str(),
            v["NTOT"].as_str()
        ),
        ("32", "16", "3", "6")
    );
    assert!((v["DT"].parse::<f64>().unwrap() - 0.314159265359).abs() < 1e-12);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn import_lists_every_unsupported_parameter_and_writes_nothing() {
    let par = FARGO_PAR
        .replace("RocheSmoothing \t\t0.0", "RocheSmoothing 0.5")
        .replace("Ymax\t\t\t2.5", "Ymax 2.5\nSpacing Log\nMyOwnParameter 3")
        .replace("IndirectTerm\t\tYes\n", "");
    let cfg = JUPITER_CFG.replace("NO\t\tNO", "YES\t\tNO");
    let (par, dir) = write_setup("unsupported", &par, &cfg);
    let toml = dir.join("imported.toml");
    let e = refused(&lindblad(&["import-fargo3d", s(&par), "--out", s(&toml)]));
    for want in [
        "ROCHESMOOTHING = 0.5",
        "SPACING = Log",
        "MYOWNPARAMETER = 3",
        "INDIRECTTERM absent",
        "FeelsDisk",
        "5 parameter(s)",
    ] {
        assert!(e.contains(want), "`{want}` missing from:\n{e}");
    }
    assert!(!toml.exists());
    // A missing planet file is named with its parameter.
    std::fs::remove_file(dir.join("planets/jupiter.cfg")).unwrap();
    let e = refused(&lindblad(&[
        "import-fargo3d",
        s(&dir.join("fargo.par")),
        "--out",
        s(&toml),
    ]));
    assert!(
        e.contains("PlanetConfig") && e.contains("planets/jupiter.cfg"),
        "{e}"
    );
    assert!(!toml.exists());
    std::fs::remove_dir_all(dir).ok();
}

/// An `interference` member is a run folder of its own (config, torques, the final
/// state) and exports like a run; the folder itself is refused with the members named.
#[test]
fn an_interference_member_exports_like_a_run() {
    let _g = gpu_lock();
    let dir = fresh_dir("interference");
    ok(&lindblad(&[
        "interference",
        "--preset",
        "paper-2to1-small",
        "--grid",
        "16x32",
        "--orbits",
        "0.2",
        "--quiet",
        "--out",
        s(&dir),
    ]));
    let e = refused(&lindblad(&[
        "export",
        s(&dir),
        "--format",
        "fargo3d",
        "--out",
        s(&fresh_dir("xi")),
    ]));
    assert!(
        e.contains("interference") && e.contains("members/pair"),
        "{e}"
    );
    let out = fresh_dir("member-export");
    let member = dir.join("members/A_alone");
    ok(&lindblad(&[
        "export",
        s(&member),
        "--format",
        "fargo3d",
        "--out",
        s(&out),
    ]));
    let par = variables(&out);
    let (nx, ny): (usize, usize) = (par["NX"].parse().unwrap(), par["NY"].parse().unwrap());
    assert_eq!((nx, ny), (32, 16));
    // A alone: the planet A and the passive particle on B's orbit.
    let (_, snap) = read_npy_f32(&member.join("snapshots/snap_0000.npy")).unwrap();
    let dens = fromfile(&out.join("gasdens1.dat"), nx, ny);
    assert_eq!(dens[3 * nx + (7 + nx / 2) % nx], snap[3 * nx + 7] as f64);
    assert!(out.join("planet1.dat").is_file() && !out.join("planet2.dat").exists());
    // The torque monitor is the interference folder's own column for that member.
    let all = std::fs::read_to_string(dir.join("torques.csv")).unwrap();
    let mut rows = all.lines();
    let header: Vec<&str> = rows.next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "A_alone_B_passive_torque")
        .unwrap();
    let want: Vec<f64> = rows
        .map(|l| l.split(',').nth(col).unwrap().parse().unwrap())
        .collect();
    let mon: Vec<f64> = loadtxt(&out.join("monitor/gas/torq_planet_1.dat"))
        .iter()
        .map(|r| r[1])
        .collect();
    assert_eq!(mon, want);
    assert!(!want.is_empty());
    // A member is not a run to continue: --resume refuses it and leaves it as it is.
    let before = std::fs::read(member.join("torques.csv")).unwrap();
    let e = refused(&lindblad(&[
        "run",
        "--resume",
        "--quiet",
        "--out",
        s(&member),
    ]));
    assert!(e.contains("holds no lindblad run"), "{e}");
    assert_eq!(std::fs::read(member.join("torques.csv")).unwrap(), before);
    std::fs::remove_dir_all(dir).ok();
    std::fs::remove_dir_all(out).ok();
}
