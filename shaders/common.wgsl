// common.wgsl — functions every hydro kernel shares. The host prepends the prelude
// emitted by src/hydro/kernels.rs: `real`, every constant of `shared_constants` (WG,
// MAXOBJ, NOBJ, ROWS, NPROF, NPHI, the remaps REMAP_* and SUBCELL_REMAP, the flag
// bits, the profile planes P_*, their scalar slots M_*, the terms T_*, the torque
// planes TQ_*) and the float constants, the structs Grid, Step, Object, the status
// words' `status_<name>(i)` and each kernel's bindings by name.
//
// Layout: every field is a plane of B members × nr rows × nphi columns, cell (b, j, i)
// at `cell(b, j, i)` (φ order, or run-interleaved: src/hydro/layout.rs); the fields a kernel reads together are packed
// into one vec4 per cell, because a software adapter pays per load instruction
// (lavapipe walks the lanes one by one for every non-uniform load, whatever its
// width: a vec4 costs under twice a scalar). A thread owns a run of `seg_len` cells of
// two rows (`run_of`) and walks along φ, keeping what it still needs in registers: a
// column is read once for both rows, and threads never wait for each other. A
// dispatch covers (row pairs × runs, 1, members). `real` is f32, or f64 where the
// adapter has SHADER_F64: no transcendental function is used on `real` (SPIR-V's
// GLSL.std.450 sin/cos/exp/pow are 32-bit only), so every radial profile comes from
// the host in `profiles` and the angles in `angles`.
//
// v_φ is stored as the residual δv = v_φ − v_φ0(r) from the initial rotation curve
// (as GFARGO does), so f32 carries the perturbation, not the Keplerian speed.

fn plane() -> u32 {
    return grid.nmem * grid.nr * grid.nphi;
}

fn prof(b: u32, p: u32, j: u32) -> real {
    return profiles[(b * NPROF + p) * grid.nr + j];
}

// Grid spacings in the kernels' precision (the uniform holds them in f32 only).
fn grid_dr() -> real {
    return profiles[P_MISC * grid.nr + M_DR];
}

fn grid_dphi() -> real {
    return profiles[P_MISC * grid.nr + M_DPHI];
}

// The radial boundaries (docs/physics.md), for every kernel: reflecting walls at r_min and
// r_max, so v_r = 0 on the inner face of row 0 and on every face at or beyond the
// grid's edges (`vr_face_open`); outside the grid, ghost rows that hold Σ at the
// host's ratio to the edge row (`ghost_ratios`: the initial power law, or a copy) and
// the initial rotation (δv = 0, Σδℓ = 0), where `in_grid` is false.
fn in_grid(row: i32) -> bool {
    return row >= 0 && row < i32(grid.nr);
}

fn vr_face_open(row: i32) -> bool {
    return row > 0 && row < i32(grid.nr);
}

// Σ of a ghost row over Σ of the edge row next to it: (inside r_min, outside r_max).
fn ghost_ratios(b: u32) -> vec2<real> {
    return vec2<real>(prof(b, P_MISC, M_GHOST_IN), prof(b, P_MISC, M_GHOST_OUT));
}

// 1 if term t is on, else 0 (uniform: the same for every thread).
fn term(t: u32) -> real {
    return select(real(0.0), real(1.0), (grid.terms & t) != 0u);
}

fn step_dt() -> real {
    return real(step.dt_hi) + real(step.dt_lo);
}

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

fn run_of(gid: vec3<u32>, lo: u32) -> Run {
    var r: Run;
    r.b = gid.z;
    r.j = lo + (gid.x / grid.nchunk) * ROWS;
    r.has1 = r.j + 1u < grid.nr;
    r.j1 = select(r.j, r.j + 1u, r.has1);
    r.run = gid.x % grid.nchunk;
    r.i0 = r.run * grid.seg_len;
    r.i1 = min(r.i0 + grid.seg_len, grid.nphi);
    return r;
}

// False for the threads past the last run of rows [lo, hi) (the dispatch is rounded
// up). The rows are the whole grid in the single-rate step, a level's in the multirate
// step (the step's `source_lo`…, from an even row: the pairs are the single-rate
// step's).
fn run_valid(gid: vec3<u32>, lo: u32, hi: u32) -> bool {
    return gid.x < ((hi - lo + ROWS - 1u) / ROWS) * grid.nchunk;
}

// The multirate step (src/hydro/multirate.rs; `bands` is `Bands::words`): rows step
// at their own level L, by 2^L dt0, the coarsest first; a coarser row near a finer
// level's rows is interpolated in time while they step (its ghost rows), and what
// crossed a face between levels in the finer steps replaces what crossed it in the
// coarse step (`reflux`).
fn row_level(j: u32) -> u32 {
    return bands[j];
}

// The multirate step runs: its kernels are built (MULTIRATE) and this step is one.
fn multirate_on() -> bool {
    return MULTIRATE != 0u && (grid.flags & GRID_MULTIRATE) != 0u;
}

// Whether this step advances row j: every row at single rate, the rows of the step's
// level in the multirate step.
fn steps_row(j: u32) -> bool {
    return !multirate_on() || bands[j] == step.level;
}

// The band slot of radial face jf ∈ [0, nr] (between rows jf − 1 and jf), or NO_SLOT.
fn face_slot(jf: u32) -> u32 {
    return bands[grid.nr + jf];
}

fn slot_face(slot: u32) -> u32 {
    return bands[2u * grid.nr + 1u + slot];
}

// Row n of list `list` of this step's level (`Bands::row_lists`: 0 its ghost rows,
// 1 its held rows, 2 its restored rows), n < `listed_count(list)`.
fn listed_row(list: u32, n: u32) -> u32 {
    let table = 2u * grid.nr + 1u + MAX_BAND_FACES;
    let at = table + 2u * (step.level * ROW_LISTS + list);
    return bands[table + 2u * ROW_LISTS * (MULTIRATE_MAX + 1u) + bands[at] + n];
}

fn listed_count(list: u32) -> u32 {
    let table = 2u * grid.nr + 1u + MAX_BAND_FACES;
    return bands[table + 2u * (step.level * ROW_LISTS + list) + 1u];
}

// Part k of band slot `slot`'s register at column `col` (`crossed`): 0 and 1 the
// coarse step's, 2 and 3 the finer steps' (in each pair, what the radial stage carried,
// and in the second's .y what the viscous stress did, `band_stress`).
fn register_at(b: u32, slot: u32, k: u32, col: u32) -> u32 {
    return ((b * MAX_BAND_FACES + slot) * 4u + k) * grid.nphi + col;
}

// Moving a periodic row on by s cells (`shift_row`, reference/multirate.rs): cell i
// takes the row's value at i − s, the whole cells ⌊s⌋ re-indexed and the fraction f
// interpolated through the six cells i − ⌊s⌋ − 3 … i − ⌊s⌋ + 2 with Lagrange's weights
// (`shift_weights`, sixth order; they sum to one, so a row's sum is kept). `first` is
// the first of the six columns for cell 0.
struct RowShift {
    first: u32,
    w0: vec3<real>,
    w1: vec3<real>,
}

fn row_shift(s: real) -> RowShift {
    let whole = floor(s);
    // d_k = x − p_k, x = −f, p = −3 … 2; w_k = Π_{p ≠ p_k} (x − p)/(p_k − p)
    let x = whole - s;
    let d0 = x + real(3.0);
    let d1 = x + real(2.0);
    let d2 = x + real(1.0);
    let d3 = x;
    let d4 = x - real(1.0);
    let d5 = x - real(2.0);
    let l1 = d0;
    let l2 = l1 * d1;
    let l3 = l2 * d2;
    let l4 = l3 * d3;
    let l5 = l4 * d4;
    let r4 = d5;
    let r3 = d4 * r4;
    let r2 = d3 * r3;
    let r1 = d2 * r2;
    let r0 = d1 * r1;
    var o: RowShift;
    o.w0 = vec3<real>(r0 / real(-120.0), l1 * r1 / real(24.0), l2 * r2 / real(-12.0));
    o.w1 = vec3<real>(l3 * r3 / real(12.0), l4 * r4 / real(-24.0), l5 / real(120.0));
    let n = i32(grid.nphi);
    o.first = u32((((-i32(whole) - 3) % n) + n) % n);
    return o;
}

// The k-th of the six columns `row_shift` reads for cell i.
fn shift_col(rs: RowShift, i: u32, k: u32) -> u32 {
    let c = rs.first + i + k;
    return c - select(select(0u, grid.nphi, c >= grid.nphi), 2u * grid.nphi, c >= 2u * grid.nphi);
}

// The six cells of row j (`cell` indices) `row_shift` reads for cell i.
fn shift_cells(b: u32, j: u32, i: u32, rs: RowShift) -> array<u32, 6> {
    return array<u32, 6>(
        cell(b, j, shift_col(rs, i, 0u)), cell(b, j, shift_col(rs, i, 1u)),
        cell(b, j, shift_col(rs, i, 2u)), cell(b, j, shift_col(rs, i, 3u)),
        cell(b, j, shift_col(rs, i, 4u)), cell(b, j, shift_col(rs, i, 5u)));
}

// Column index i ∈ [−nφ, 2nφ) brought into [0, nφ). No integer division: SIMD has
// none, and a software adapter would run it lane by lane for every cell.
fn wrap(i: i32) -> u32 {
    let n = i32(grid.nphi);
    return u32(select(select(i, i - n, i >= n), i + n, i < 0));
}

// The slot of cell (b, j, i) in a field plane. Rows run-interleaved (grid.flags bit 1,
// layout.rs) hold the k-th cell of every run side by side, so that neighbouring
// threads touch neighbouring addresses at each step of their march.
fn cell(b: u32, j: u32, i: u32) -> u32 {
    let mixed = (i & (grid.seg_len - 1u)) * grid.nchunk + (i >> grid.seg_shift);
    let slot = select(i, mixed, (grid.flags & GRID_INTERLEAVED) != 0u);
    return (b * grid.nr + j) * grid.nphi + slot;
}

// Row j's row-uniform speed over the grid this step, u_j = v_φ0 − Ω_f r + ⟨δv*⟩_j
// (Masset 2000), from the source step's per-run sums of δv*, added in run order (the
// same bits in every thread and kernel); 0 without orbital advection.
fn row_speed(b: u32, j: u32) -> real {
    let base = (b * grid.nr + j) * grid.nchunk;
    var sum = real(0.0);
    for (var r = 0u; r < grid.nchunk; r++) {
        sum += rowsum[base + r];
    }
    let v0 = prof(b, P_VROW0, j);
    let oa = (grid.flags & GRID_ORBITAL_ADVECTION) != 0u;
    return select(real(0.0), v0 + sum * (real(1.0) / real(f32(grid.nphi))), oa);
}

// Δt/(r_j Δφ): cells per unit azimuthal speed in row j this step (0 without the
// azimuthal transport term).
fn row_dt_rdphi(b: u32, j: u32) -> real {
    return term(T_AZIMUTHAL) * step_dt() / (prof(b, P_RC, j) * grid_dphi());
}

// A whole number of cells n (any sign) as a shift in [0, nφ).
fn whole_cells(n: real) -> u32 {
    let np = i32(grid.nphi);
    return u32(((i32(n) % np) + np) % np);
}

// Record cell (b, j, i) if its new Σ is not positive or not finite: the first bad
// step and, for it, the first bad cell (atomicMax of complements; `status`).
fn check_cell(s: real, b: u32, j: u32, i: u32) {
    let bits = bitcast<u32>(f32(s));
    if (!(s > real(0.0)) || (bits & 0x7f800000u) == 0x7f800000u) {
        atomicMax(&status[status_bad_step(0u)], 0xffffffffu - step.slot);
        atomicMax(&status[status_bad_cell(step.slot)],
            0xffffffffu - ((b * grid.nr + j) * grid.nphi + i));
    }
}

// Torque buffer: planes TQ_* (torque.rs), each [member][body][row][run].
fn torque_index(b: u32, k: u32, j: u32, c: u32) -> u32 {
    return ((b * grid.nobj + k) * grid.nr + j) * grid.nchunk + c;
}

fn torque_plane() -> u32 {
    return grid.nmem * grid.nobj * grid.nr * grid.nchunk;
}

// The weights of a row-uniform fraction c in `ppm_mean`: pw = (sign(c)(1 − |c|)/2,
// |c|(1 − 2|c|/3)/2).
fn ppm_weights(c: real) -> vec2<real> {
    let y = abs(c);
    return real(0.5) * vec2<real>(sign(c) * (real(1.0) - y), y * (real(1.0) - real(2.0 / 3.0) * y));
}

// generic<T>: from here to `end generic<T>` each function is emitted twice by the
// prelude (`kernels::expand_generic`): with T = real under its name (`$` dropped), and
// with T = vec4<real> for the four momenta at once under its name with the suffix 4.

// van Leer's monotonised slope (per cell) from the three values around a cell.
fn van_leer$(qm: T, q0: T, qp: T) -> T {
    let a = q0 - qm;
    let b = qp - q0;
    let ab = a * b;
    return select(T(0.0), real(2.0) * ab / (a + b), ab > T(0.0));
}

// Stage 2 with `subcell_remap = "ppm"`: the piecewise parabolic method (Colella &
// Woodward 1984, FARGO3D's PPA) for a row-uniform Courant number c: per cell, the
// monotonised slope (their Eq. 1.8), the interface value between two cells (Eq. 1.6),
// and the limited parabola's mean over the part of the cell that crosses its downstream
// face in the step (Eqs. 1.10, 1.12, `ppm_mean`). A pure remap: Σ and the momenta Σq
// are each reconstructed and moved (the limiter is odd and of degree one, so a uniform
// q stays uniform).
fn ppm_slope$(qm: T, q0: T, qp: T) -> T {
    let dl = q0 - qm;
    let dr = qp - q0;
    let d = min(min(abs(real(0.5) * (qp - qm)), real(2.0) * abs(dl)), real(2.0) * abs(dr));
    return select(T(0.0), sign(qp - qm) * d, dl * dr > T(0.0));
}

fn ppm_face$(ql: T, qr: T, dl: T, dr: T) -> T {
    return real(0.5) * (ql + qr) - (dr - dl) * real(1.0 / 6.0);
}

// Mean of the limited parabola of a cell (mean q, edge values al, ar) over the
// fraction |c| at its downstream edge (the right one for c > 0, the left one for
// c < 0): ½(al + ar) + pw.x (ar − al) + pw.y a6, with the row's constants
// pw = `ppm_weights(c)` in place of a choice of edge per cell. The limiter (CW84 Eq.
// 1.10) is symmetric in the two edges.
fn ppm_mean$(q: T, al0: T, ar0: T, pw: vec2<real>) -> T {
    let flat = (ar0 - q) * (q - al0) <= T(0.0);
    let da0 = ar0 - al0;
    let mid = da0 * (q - real(0.5) * (al0 + ar0));
    let d2 = da0 * da0 * real(1.0 / 6.0);
    let al = select(select(al0, real(3.0) * q - real(2.0) * ar0, mid > d2), q, flat);
    let ar = select(select(ar0, real(3.0) * q - real(2.0) * al0, -d2 > mid), q, flat);
    let sum = al + ar;
    return real(0.5) * sum + pw.x * (ar - al) + pw.y * (real(6.0) * q - real(3.0) * sum);
}

// The value `row_shift` gives a cell from the six columns' values it reads
// (`shift_col`), in order.
fn shift_sum$(rs: RowShift, v0: T, v1: T, v2: T, v3: T, v4: T, v5: T) -> T {
    return rs.w0.x * v0 + rs.w0.y * v1 + rs.w0.z * v2 + rs.w1.x * v3 + rs.w1.y * v4
        + rs.w1.z * v5;
}

// end generic<T>

