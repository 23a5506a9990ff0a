//! A lindblad run folder written as a FARGO3D output folder, so that FARGO3D users'
//! readers (numpy `fromfile` with NX, NY from `variables.par`, `domain_*.dat`,
//! fargopy) open it unchanged.
//!
//! What maps to what (FARGO3D's `src/output.c`, `src/LowTasks.c`, `src/psys.c`):
//! - Output N: FARGO3D's output 0 is the initial state; lindblad's snapshot k (not
//!   written at t = 0) becomes output N = k + 1, and output 0 is the initial state
//!   lindblad starts from (Σ0 r^−s, v_r = 0, the pressure-supported v_φ).
//! - `gas{dens,vx,vy}{N}.dat`: raw little-endian float64, NX (azimuth) fastest, NY
//!   rows, no ghost cells. Σ at cell centres; vx at the left azimuthal face x_i,
//!   vy at the inner radial face y_j (lindblad's staggering is the same).
//! - Azimuth: FARGO3D's cells run from Xmin = −π; lindblad's from φ = 0, both in the
//!   frame that turns at OmegaFrame = `numerics.frame_rotation`, so lindblad's cell
//!   i is FARGO3D's cell (i + NX/2) mod NX (the same angle; nphi is a multiple of
//!   16, so −π is always a cell edge of lindblad's grid).
//! - Velocities: FARGO3D's vx is measured in the rotating frame, lindblad's v_φ is
//!   inertial: vx = v_φ − Ω_f r (r at the cell centre, as FARGO3D's ymed).
//! - Planets (`planet{K}.dat` per output, `bigplanet{K}.dat` per torque sample):
//!   `N x y z vx vy vz mass t OmegaFrame`, position and inertial velocity in the
//!   rotating frame's axes, as FARGO3D's RotatePsys keeps them. K counts planets,
//!   then passive particles (mass 0).
//! - `monitor/gas/torq_planet_{K}.dat`: `t torque`, the disc's torque per unit
//!   body mass at the start of each torque sample (lindblad's `_torque` column).
//! - `summary{N}.dat` per output, in FARGO3D's sections (the mesh, the output's time,
//!   MSTAR = G = R0 = 1, the parameters, the planets' states): readers such as
//!   fargopy count outputs and find the planets there.
//! - Snapshots are float32 in lindblad; the export holds those values as float64.

use super::params::{not_expressible, planet_lines, variables};
use super::parfile::{write_planets, write_variables};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::hydro::profiles::{Disc, Radii};
use crate::hydro::to_grid_frame;
use crate::output::npy::read_npy_f32;
use crate::planets::{orbits_of, Orbit};
use std::path::{Path, PathBuf};

/// The lindblad folder being exported (a run's, or an `interference` member's), read
/// and checked before anything is written.
pub struct ExportSource {
    pub dir: PathBuf,
    pub cfg: Config,
    /// (t, file) of every snapshot, in order; each checked to hold (3, nr, nphi)
    /// float32 values, and read again one at a time when written (a long run's
    /// snapshots need not fit in memory together).
    pub snapshots: Vec<(f64, PathBuf)>,
    /// torques.csv: per sample (t, instantaneous torque of each body).
    pub torques: Vec<(f64, Vec<f64>)>,
    pub bodies: Vec<Orbit>,
}

fn input(dir: &Path, m: impl std::fmt::Display) -> Error {
    Error::Input(format!("{}: {m}", dir.display()))
}

impl ExportSource {
    /// The folder `dir`: its configuration, the list of its snapshots (each one's
    /// shape checked against the grid) and its torques. An `interference` folder
    /// itself is refused with the names of its members, which are what can be
    /// exported.
    pub fn read(dir: &Path) -> Result<ExportSource> {
        refuse_interference_folder(dir)?;
        let cfg = Config::from_file(&config_file(dir)?)?;
        let snapshots = read_snapshot_list(dir, cfg.grid.nr as usize, cfg.grid.nphi as usize)?;
        let bodies = orbits_of(&cfg)?;
        let torques = read_torques(dir, &bodies)?;
        Ok(ExportSource {
            dir: dir.to_path_buf(),
            cfg,
            snapshots,
            torques,
            bodies,
        })
    }
}

/// An error naming the members if `dir` is an `interference` folder (members/ and
/// no snapshots/ of its own).
fn refuse_interference_folder(dir: &Path) -> Result<()> {
    let members = dir.join("members");
    if members.is_dir() && !dir.join("snapshots").is_dir() {
        let mut names: Vec<String> = std::fs::read_dir(&members)?
            .flatten()
            .filter(|e| e.path().is_dir())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        return Err(input(
            dir,
            format!(
                "is an `interference` folder; export one of its members: {}",
                names
                    .iter()
                    .map(|n| members.join(n).display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    Ok(())
}

/// The configuration file of the folder `dir`: a run's is DIR/config.toml; an
/// interference member's, members/<name>.toml next to its folder.
fn config_file(dir: &Path) -> Result<PathBuf> {
    let beside = dir.file_name().map(|n| {
        let mut f = n.to_os_string();
        f.push(".toml");
        dir.with_file_name(f)
    });
    let in_members = dir
        .parent()
        .and_then(Path::file_name)
        .is_some_and(|n| n == "members");
    Ok(match beside {
        _ if dir.join("config.toml").is_file() => dir.join("config.toml"),
        Some(b) if in_members && b.is_file() && dir.join("torques.csv").is_file() => b,
        _ => return Err(input(dir, "holds no lindblad run (no config.toml)")),
    })
}

/// (t, file) of every snapshot listed in snapshots/times.csv, each file checked to
/// hold (3, nr, nphi) float32 values (the values are not kept).
fn read_snapshot_list(dir: &Path, nr: usize, nphi: usize) -> Result<Vec<(f64, PathBuf)>> {
    let snaps = dir.join("snapshots");
    let times_text = std::fs::read_to_string(snaps.join("times.csv")).map_err(|e| {
        input(
            dir,
            format!(
                "no snapshots/times.csv ({e}); the run wrote no snapshots \
                 (output.snapshots = false, or it stopped before its first output)"
            ),
        )
    })?;
    let mut snapshots = Vec::new();
    for (k, line) in times_text.lines().skip(1).enumerate() {
        let t: f64 = line
            .split(',')
            .nth(1)
            .and_then(|x| x.parse().ok())
            .ok_or_else(|| input(dir, format!("snapshots/times.csv line {}: `{line}`", k + 2)))?;
        let path = snaps.join(format!("snap_{k:04}.npy"));
        let (shape, _) = read_npy_f32(&path).map_err(|e| input(dir, e))?;
        if shape != [3, nr, nphi] {
            return Err(input(
                dir,
                format!(
                    "{} has shape {shape:?}, the config's grid needs [3, {nr}, {nphi}]",
                    path.display()
                ),
            ));
        }
        snapshots.push((t, path));
    }
    Ok(snapshots)
}

fn read_torques(dir: &Path, bodies: &[Orbit]) -> Result<Vec<(f64, Vec<f64>)>> {
    let text = std::fs::read_to_string(dir.join("torques.csv"))
        .map_err(|e| input(dir, format!("torques.csv: {e}")))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let mut cols = Vec::new();
    for b in bodies {
        let want = format!("{}_torque", b.name);
        let c = header
            .iter()
            .position(|h| *h == want)
            .ok_or_else(|| input(dir, format!("torques.csv has no column `{want}`")))?;
        cols.push(c);
    }
    let mut out = Vec::new();
    for (k, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let num = |c: usize| -> Result<f64> {
            f.get(c).and_then(|x| x.parse::<f64>().ok()).ok_or_else(|| {
                input(
                    dir,
                    format!("torques.csv line {}: column {} of `{line}`", k + 2, c + 1),
                )
            })
        };
        let t = num(0)?;
        let tq = cols.iter().map(|&c| num(c)).collect::<Result<Vec<f64>>>()?;
        out.push((t, tq));
    }
    Ok(out)
}

/// The three FARGO3D fields of one state: (gasdens, gasvx, gasvy), each NY×NX with
/// NX fastest, from lindblad's Σ, v_r, v_φ (inertial) in lindblad's order.
pub fn fargo3d_fields(cfg: &Config, sigma: &[f64], vr: &[f64], vphi: &[f64]) -> [Vec<f64>; 3] {
    let g = Radii::of(cfg);
    let (nr, nphi) = (g.nr, g.nphi);
    let omega_f = cfg.numerics.frame_rotation;
    let mut out = [
        vec![0.0; nr * nphi],
        vec![0.0; nr * nphi],
        vec![0.0; nr * nphi],
    ];
    for j in 0..nr {
        let r = g.centre(j as i64);
        for i in 0..nphi {
            let c = j * nphi + i;
            let f = j * nphi + (i + nphi / 2) % nphi;
            out[0][f] = sigma[c];
            out[1][f] = vphi[c] - omega_f * r;
            out[2][f] = vr[c];
        }
    }
    out
}

/// The state a lindblad run starts from: Σ0 r^−s, v_r = 0, the initial v_φ.
pub fn initial_fields(cfg: &Config) -> [Vec<f64>; 3] {
    let g = Radii::of(cfg);
    let disc = Disc::of(cfg);
    let n = g.nr * g.nphi;
    let mut s = vec![0.0; n];
    let mut vp = vec![0.0; n];
    for j in 0..g.nr {
        let r = g.centre(j as i64);
        for i in 0..g.nphi {
            s[j * g.nphi + i] = disc.sigma(r);
            vp[j * g.nphi + i] = disc.vphi(r);
        }
    }
    fargo3d_fields(cfg, &s, &vec![0.0; n], &vp)
}

fn raw_f64(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// `N x y z vx vy vz mass t OmegaFrame` of a body at time t (FARGO3D's WritePlanetFile).
fn planet_line(n: u64, o: &Orbit, t: f64, omega_f: f64) -> String {
    let s = to_grid_frame(o.state(t), omega_f, t);
    format!(
        "{n}\t{:?}\t{:?}\t{:?}\t{:?}\t{:?}\t{:?}\t{:?}\t{:?}\t{:?}\n",
        s.pos.x, s.pos.y, 0.0, s.vel.x, s.vel.y, 0.0, o.mu, t, omega_f
    )
}

/// What an export wrote, for the command's report.
pub struct Exported {
    pub outputs: usize,
    pub notes: Vec<String>,
}

/// Write `run` as a FARGO3D output folder at `out` (new or empty). Everything is
/// written into a sibling temporary folder first and renamed into place at the end,
/// so a failure leaves no half-written export.
pub fn export(run: &ExportSource, out: &Path) -> Result<Exported> {
    crate::run::folder::expect_empty(out)?;
    let mut done = None;
    crate::output::atomic::create_dir_atomic(out, |d| {
        done = Some(write_all(run, d, out)?);
        Ok(())
    })?;
    Ok(done.expect("create_dir_atomic ran write_all"))
}

/// Every file of FARGO3D's output folder, in FARGO3D's order: the parameter file,
/// the planet files, the domain files and the fields of each snapshot; a list of
/// writes, as long as the list.
fn write_all(run: &ExportSource, dir: &Path, out: &Path) -> Result<Exported> {
    let cfg = &run.cfg;
    let io = |p: &Path, e: std::io::Error| Error::Run(format!("write {}: {e}", p.display()));
    let write = |name: &str, bytes: &[u8]| -> Result<()> {
        let p = dir.join(name);
        std::fs::write(&p, bytes).map_err(|e| io(&p, e))
    };
    std::fs::create_dir_all(dir.join("monitor/gas")).map_err(|e| io(dir, e))?;
    let g = Radii::of(cfg);
    let (nr, nphi) = (g.nr, g.nphi);
    let n = nr * nphi;

    // Fields: output 0 is the initial state, output k + 1 lindblad's snapshot k.
    let write_fields = |k: usize, [dens, vx, vy]: [Vec<f64>; 3]| -> Result<()> {
        write(&format!("gasdens{k}.dat"), &raw_f64(&dens))?;
        write(&format!("gasvx{k}.dat"), &raw_f64(&vx))?;
        write(&format!("gasvy{k}.dat"), &raw_f64(&vy))
    };
    write_fields(0, initial_fields(cfg))?;
    let mut times = vec![0.0];
    for (k, (t, path)) in run.snapshots.iter().enumerate() {
        let (_, data) = read_npy_f32(path)?;
        let f =
            |c: usize| -> Vec<f64> { data[c * n..(c + 1) * n].iter().map(|&x| x as f64).collect() };
        write_fields(k + 1, fargo3d_fields(cfg, &f(0), &f(1), &f(2)))?;
        times.push(*t);
    }

    // Mesh: FARGO3D writes Xmin(i) for NX+1 edges and Ymin(j) for NY+1 edges plus
    // NGHY = 3 ghost cells on each side, "%#.18lf".
    let dx = std::f64::consts::TAU / nphi as f64;
    let mut xs = String::new();
    for i in 0..=nphi {
        xs.push_str(&format!("{:.18}\n", -std::f64::consts::PI + i as f64 * dx));
    }
    write("domain_x.dat", xs.as_bytes())?;
    let mut ys = String::new();
    for j in -3..=(nr as i64 + 3) {
        ys.push_str(&format!("{:.18}\n", g.face(j)));
    }
    write("domain_y.dat", ys.as_bytes())?;
    write(
        "domain_z.dat",
        b"0.000000000000000000\n1.000000000000000000\n",
    )?;

    let out_name = out.display().to_string();
    let out_name = if out_name.chars().any(char::is_whitespace) {
        ".".to_string()
    } else {
        out_name
    };
    write(
        "variables.par",
        write_variables(&variables(cfg, &out_name)).as_bytes(),
    )?;
    write("planets.cfg", write_planets(&planet_lines(cfg)?).as_bytes())?;
    write("lindblad.toml", cfg.to_toml_string().as_bytes())?;

    // summary{N}.dat per output, as FARGO3D's Summary(): readers (fargopy) count the
    // outputs and read MSTAR and the planets' states from them.
    let vars = write_variables(&variables(cfg, &out_name));
    let planets_cfg = write_planets(&planet_lines(cfg)?);
    let omega_f = cfg.numerics.frame_rotation;
    let (total, per) = cfg.sample_intervals();
    let sep = "==============================\n";
    for (nout, t) in times.iter().enumerate() {
        let nb = run.bodies.len();
        let mut m = format!(
            "{sep}SUMMARY:\n{sep}SETUP 'fargo' of lindblad {} (lindblad export)\n",
            env!("CARGO_PKG_VERSION")
        );
        m.push_str(&format!(
            "Cylindrical mesh of size {nphi} x {nr} x 1 ({} cells in total)\n{} outputs scheduled\n",
            nr * nphi,
            total / per
        ));
        if nb > 0 {
            m.push_str(&format!("{nb} planet{}\n", if nb > 1 { "s" } else { "" }));
        }
        m.push_str(&format!(
            "\n{sep}OUTPUT SPECIFIC SECTION:\n{sep}OUTPUT {nout} at simulation time {t}\n"
        ));
        m.push_str(&format!(
            "\n{sep}PREPROCESSOR MACROS SECTION:\n{sep}R0 = 1 = 1\nMSTAR = 1 = 1\nG = 1 = 1\n"
        ));
        m.push_str(&format!("\n{sep}PARAMETERS SECTION:\n{sep}"));
        for l in vars.lines() {
            m.push_str(&format!("   {l}\n"));
        }
        m.push_str(&format!(
            "*** Input file: variables.par\n#-----------\n{vars}#-----------\n"
        ));
        if nb > 0 {
            m.push_str(&format!(
                "\n{sep}PLANETARY SYSTEM SECTION:\n{sep}#### (X,Y,Z,VX,VY,VZ,mass)\n"
            ));
            for (k, o) in run.bodies.iter().enumerate() {
                let st = to_grid_frame(o.state(*t), omega_f, *t);
                m.push_str(&format!(
                    "#### Planet {k} out of {nb}\n{:?}\t{:?}\t0.0\t{:?}\t{:?}\t0.0\t{:?}\n",
                    st.pos.x, st.pos.y, st.vel.x, st.vel.y, o.mu
                ));
            }
            m.push_str(&format!(
                "*** Planetary system config file: planets.cfg\n#-----------\n{planets_cfg}#-----------\n"
            ));
        }
        write(&format!("summary{nout}.dat"), m.as_bytes())?;
    }

    // Planets and the torque monitor.
    for (k, body) in run.bodies.iter().enumerate() {
        let mut p = String::new();
        for (nout, t) in times.iter().enumerate() {
            p.push_str(&planet_line(nout as u64, body, *t, omega_f));
        }
        write(&format!("planet{k}.dat"), p.as_bytes())?;
        let mut big = String::new();
        let mut torq = String::new();
        for (sample, (t, tq)) in run.torques.iter().enumerate() {
            big.push_str(&planet_line(sample as u64 / per, body, *t, omega_f));
            torq.push_str(&format!("{t:?}\t{:?}\n", tq[k]));
        }
        write(&format!("bigplanet{k}.dat"), big.as_bytes())?;
        write(&format!("monitor/gas/torq_planet_{k}.dat"), torq.as_bytes())?;
    }
    Ok(Exported {
        outputs: times.len(),
        notes: not_expressible(cfg),
    })
}
