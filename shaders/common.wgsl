// common.wgsl — shared declarations for every hydro kernel (prepended by the host).
//
// Layout: every field is a plane of B members × nr rows × nphi columns, cell
// `(b*nr + j)*nphi + i` (PHYSICS.md); the fields a kernel reads together are packed
// into one vec4 per cell, because a software adapter pays per load instruction
// (lavapipe walks the lanes one by one for every non-uniform load, whatever its
// width: a vec4 costs under twice a scalar). A thread owns a run of `seg_len` cells of
// two rows (`run_of`) and walks along φ, keeping what it still needs in registers: a
// column is read once for both rows, and threads never wait for each other. A
// dispatch covers (row pairs × runs, 1, members). `real` is f32, or f64 where the
// adapter has SHADER_F64: no transcendental function is used on `real` (SPIR-V's
// GLSL.std.450 sin/cos/exp/pow are 32-bit only), so every radial profile comes from
// the host in `geom` and the angles in `angles`.
//
// v_φ is stored as the residual δv = v_φ − v_φ0(r) from the initial rotation curve
// (as GFARGO does), so f32 carries the perturbation, not the Keplerian speed.

alias real = REAL;

const WG: u32 = WG_SIZE;
const MAXOBJ: u32 = 16u;
// Bodies per member in this ensemble, fixed when the pipeline is built: loops over
// bodies unroll and the per-body sums live in registers (a software adapter spills
// larger private arrays to memory and runs several times slower).
const NOBJ: u32 = NOBJ_COUNT;

struct Grid {
    nr: u32,
    nphi: u32,
    nmem: u32,
    nobj: u32,
    nchunk: u32,        // runs per row
    seg_len: u32,       // cells per run
    terms: u32,         // the terms applied (reference.rs `Terms`): all but in tests
    flags: u32,         // bit 0: orbital advection
    dr: f32,
    dphi: f32,
    cfl: f32,
    cvnr: f32,
}

struct Step {
    dt_hi: f32,         // dt = dt_hi + dt_lo: exact enough for f64 kernels
    dt_lo: f32,
    slot: u32,          // index of this step's object block in `objects`
    flags: u32,         // bit 0: first step of a sample interval (record instantaneous torques)
}

// One gravitating planet or passive particle at this step, per member, in the grid's
// frame at the step's start (where its potential kicks the gas and where the disc's
// pull on it is measured).
struct Object {
    x: real,
    y: real,
    vx: real,
    vy: real,
    mu: real,           // G M_p / (G M): 0 for passive particles
    eps2: real,         // softening length squared
    ind: real,          // μ / |r_p|³, the indirect-term coefficient
    present: real,      // 1 if the slot is used
}

// Radial profiles: NPROF planes of nr values per member.
const P_RC: u32 = 0u;       // cell-centre radius r_j
const P_RF: u32 = 1u;       // inner-face radius r_{j-1/2}
const P_CS2: u32 = 2u;      // c_s² at r_j
const P_NUC: u32 = 3u;      // ν at r_j
const P_NUF: u32 = 4u;      // ν at r_{j-1/2}
const P_SIG0: u32 = 5u;     // initial Σ at r_j
const P_VPHI0: u32 = 6u;    // initial v_φ at r_j
const P_A0F: u32 = 7u;      // background radial acceleration at r_{j-1/2}
const P_VBAR0: u32 = 8u;    // ½(v_φ0(r_{j-1}) + v_φ0(r_j))
const P_SHEAR0: u32 = 9u;   // r ∂(v_φ0/r)/∂r at r_{j-1/2}
const P_DAMP: u32 = 10u;    // damping rate 1/τ at r_j (0 outside the zones), every field of row j
const P_DL0: u32 = 11u;     // ℓ0(r_j) − ℓ0(r_{j-1}), ℓ0 = r v_φ0
const P_LSLOPE: u32 = 12u;  // dℓ0/dr at r_j
const P_VROW0: u32 = 13u;   // v_φ0(r_j) − Ω_f r_j: the row's initial velocity over the grid
const P_MISC: u32 = 14u;    // [0]: Σ ghost ratio inside, [1]: outside, [2]: G = 1,
                            // [3]: shear and [4]: ν at r_max, [5]: Δr, [6]: Δφ,
                            // [7]: von Neumann–Richtmyer C
const NPROF: u32 = 15u;

@group(0) @binding(0) var<uniform> grid: Grid;
@group(0) @binding(1) var<storage, read> geom: array<real>;
// The conservative state between steps: (Σ, Σ v_r⁻, Σ v_r⁺, Σ δℓ⁻) per cell, and Σ δℓ⁺.
@group(0) @binding(2) var<storage, read_write> cons: array<vec4<real>>;
@group(0) @binding(3) var<storage, read_write> cons_l: array<real>;
// After the source step: (Σ*, v_r* on the inner face, δv* on the left face, 0).
@group(0) @binding(4) var<storage, read_write> star: array<vec4<real>>;
@group(0) @binding(5) var<storage, read> objects: array<Object>;
@group(0) @binding(6) var<storage, read_write> torque: array<real>; // see torque layout below
// Σ of δv* over each run of each row [member][row][run], for the row means.
@group(0) @binding(7) var<storage, read_write> rowsum: array<real>;
// status: [0] first bad step (complement), [1 + b] CFL inverse time of member b (bits),
// [1 + nmem + s] first bad cell of step s (complement); cleared every interval.
@group(0) @binding(8) var<storage, read_write> status: array<atomic<u32>>;
// (cos φ, sin φ) at the cell centre and at the left face φ_i = iΔφ, per column.
@group(0) @binding(9) var<storage, read> angles: array<vec4<real>>;
@group(1) @binding(0) var<uniform> step: Step;

fn plane() -> u32 {
    return grid.nmem * grid.nr * grid.nphi;
}

fn prof(b: u32, p: u32, j: u32) -> real {
    return geom[(b * NPROF + p) * grid.nr + j];
}

// Grid spacings in the kernels' precision (the uniform holds them in f32 only).
fn grid_dr() -> real {
    return geom[P_MISC * grid.nr + 5u];
}

fn grid_dphi() -> real {
    return geom[P_MISC * grid.nr + 6u];
}

// The terms of a step, as `Terms` in reference.rs.
const T_PRESSURE: u32 = 1u;
const T_PLANETS: u32 = 2u;
const T_ROTATION: u32 = 4u;
const T_VISCOSITY: u32 = 8u;
const T_ARTIFICIAL: u32 = 16u;
const T_DAMPING: u32 = 32u;
const T_RADIAL: u32 = 64u;
const T_AZIMUTHAL: u32 = 128u;

// 1 if term t is on, else 0 (uniform: the same for every thread).
fn term(t: u32) -> real {
    return select(real(0.0), real(1.0), (grid.terms & t) != 0u);
}

fn step_dt() -> real {
    return real(step.dt_hi) + real(step.dt_lo);
}

// Rows per thread: both kernels march rows j and j + 1 together (the host sizes the
// dispatch from the same constant; the kernels are written for two).
const ROWS: u32 = ROWS_PER_THREAD;

// The run of cells a marching thread owns: member b, rows j and j1, columns [i0, i1).
// On an odd last row there is no second row: j1 = j, has1 = false, and the second
// row's work repeats the first and writes nothing.
struct Run {
    b: u32,
    j: u32,
    j1: u32,
    has1: bool,
    run: u32,
    i0: u32,
    i1: u32,
}

fn run_of(gid: vec3<u32>) -> Run {
    var r: Run;
    r.b = gid.z;
    r.j = (gid.x / grid.nchunk) * ROWS;
    r.has1 = r.j + 1u < grid.nr;
    r.j1 = select(r.j, r.j + 1u, r.has1);
    r.run = gid.x % grid.nchunk;
    r.i0 = r.run * grid.seg_len;
    r.i1 = min(r.i0 + grid.seg_len, grid.nphi);
    return r;
}

// False for the threads past the last run (the dispatch is rounded up).
fn run_valid(gid: vec3<u32>) -> bool {
    return gid.x < ((grid.nr + ROWS - 1u) / ROWS) * grid.nchunk;
}

// Column index i ∈ [−nφ, 2nφ) brought into [0, nφ). No integer division: SIMD has
// none, and a software adapter would run it lane by lane for every cell.
fn wrap(i: i32) -> u32 {
    let n = i32(grid.nphi);
    return u32(select(select(i, i - n, i >= n), i + n, i < 0));
}

fn cell(b: u32, j: u32, i: u32) -> u32 {
    return (b * grid.nr + j) * grid.nphi + i;
}

// Torque buffer: instantaneous (τ, P) per [member][object][row][chunk], then the
// interval integrals ∫τ dt, ∫P dt with their Kahan compensations.
fn torque_index(b: u32, k: u32, j: u32, c: u32) -> u32 {
    return ((b * grid.nobj + k) * grid.nr + j) * grid.nchunk + c;
}

fn torque_plane() -> u32 {
    return grid.nmem * grid.nobj * grid.nr * grid.nchunk;
}

// van Leer's monotonised slope (per cell) from the three values around a cell.
fn van_leer(qm: real, q0: real, qp: real) -> real {
    let a = q0 - qm;
    let b = qp - q0;
    if (a * b <= real(0.0)) {
        return real(0.0);
    }
    return real(2.0) * a * b / (a + b);
}
