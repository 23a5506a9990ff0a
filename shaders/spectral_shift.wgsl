// spectral_shift.wgsl — the row-uniform part of the orbital advection with
// `subcell_remap = "spectral"`: each row within `numerics.spectral_reach` of a body
// (P_SPECTRAL), after `transport`'s radial and residual stages, is moved by its
// uniform motion s_j = u_j Δt/(r_j Δφ) = n_j + c_j cells: the
// fraction c_j ∈ [−½, ½] by shifting the row's trigonometric interpolant (every Fourier
// mode k, |k| < N/2, times e^{−2πi k c/N}, N = nφ), or with PPM where that shift is not
// to be trusted, then the whole cells n_j by re-indexing on write.
//
// Why: a shift of the interpolant is exact, so shifts compose, T(a)·T(b) = T(a + b),
// whatever the fractions. A planet drifting over the grid then sees the gas moved by
// the same operator whatever Ω_f and whatever dt: a grid turned by ΔΩ t only adds a
// shift common to every row, which commutes with the rest of the step up to that
// step's own discretisation. The piecewise remaps (PPM, WENO) lose a little of a
// feature each time, by an amount that depends on the fraction, hence on dt and on the
// frame; a local stencil of any practical width loses the grid-scale part of a
// planet's wake (a 12-cell Lagrange shift in place of this one moves A's drifting
// torque by 9% at 192×320).
// - The Nyquist mode k = N/2 cannot be shifted by a fraction and stay real: it is
//   removed in every row every step (the operator stays a group: T(a)P·T(b)P =
//   T(a + b)P). It is the grid-scale zig-zag along φ, which no scheme resolves.
// - The fallback (`needs_fallback`, `ppm_row`): the exact shift rings next to a jump
//   (Gibbs); next to a Jupiter-mass planet's gap edge that empties cells and rings
//   the velocities where Σ is small. A row whose exact shift takes a cell below
//   SHIFT_FLOOR of its donor-cell value, or rings a velocity next to a jump in Σ, is
//   moved with PPM instead this step: monotone, conservative, FARGO3D's own. Every
//   other row (on the paper's planets, every row) keeps the exact shift, bit for bit.
//   Not flux correction against the donor-cell flux (Zalesak 1979): that keeps Σ
//   positive but lets a nearly empty cell lose half its mass every step: a brown
//   dwarf's run (μ = 1e-2, 192×320) with it stops at orbit 6.
//
// One invocation per row; a workgroup of rows runs as one SIMD group of a software
// adapter, every lane at the same index. The FFT is a four-step transform (Bailey
// 1990; `fft_shift`, written out by the host for N, in place in `spectrum`): column
// DFTs of length n1, twiddles, row DFTs of length n2 with the modes' factors between
// them and their inverses, then the columns' adjoint, Σ's first (the check reads
// it), the momenta's after (`untwiddled_momenta`): straight into the row at its
// whole-cell offset where the row keeps the exact shift, which spares a software
// adapter a pass over the row (it walks the lanes one by one for every value loaded
// or stored, so those are what a row costs). Twiddles e^{−2πi m/N} are the
// host's `angles` (f64 where the kernels are: no transcendental function on `real`);
// the fractional phase comes from `phase`, a polynomial good to 1e-16 on |θ| ≤ π/2.
//
// Three complex signals per cell: a = (Σv_r⁻ + iΣv_r⁺, Σδℓ⁻ + iΣδℓ⁺), l = Σ + i·0. The
// shift is complex-linear and maps real rows to real rows, so packing two real fields
// into one complex signal moves each exactly as alone; the momenta are paired with
// each other, not with Σ, because the FFT's round-off is relative to the larger.
struct Z3 {
    a: vec4<real>,
    l: vec2<real>,
}

fn cmul(z: vec2<real>, w: vec2<real>) -> vec2<real> {
    return vec2<real>(z.x * w.x - z.y * w.y, z.x * w.y + z.y * w.x);
}

// The DFTs' helpers for each kind of signal (`Signal` in spectral_shift.rs): z for
// Z3, l for Σ alone, a for the momenta alone; −i z and +i z are `mi` and `pi`.
fn ladd(z: vec2<real>, y: vec2<real>) -> vec2<real> {
    return z + y;
}

fn lsub(z: vec2<real>, y: vec2<real>) -> vec2<real> {
    return z - y;
}

fn lmul(z: vec2<real>, w: vec2<real>) -> vec2<real> {
    return cmul(z, w);
}

fn lscale(z: vec2<real>, k: real) -> vec2<real> {
    return z * k;
}

fn lneg(z: vec2<real>) -> vec2<real> {
    return -z;
}

fn lmi(z: vec2<real>) -> vec2<real> {
    return vec2<real>(z.y, -z.x);
}

fn lpi(z: vec2<real>) -> vec2<real> {
    return vec2<real>(-z.y, z.x);
}

fn aadd(z: vec4<real>, y: vec4<real>) -> vec4<real> {
    return z + y;
}

fn asub(z: vec4<real>, y: vec4<real>) -> vec4<real> {
    return z - y;
}

fn amul(z: vec4<real>, w: vec2<real>) -> vec4<real> {
    return vec4<real>(cmul(z.xy, w), cmul(z.zw, w));
}

fn ascale(z: vec4<real>, k: real) -> vec4<real> {
    return z * k;
}

fn aneg(z: vec4<real>) -> vec4<real> {
    return -z;
}

fn ami(z: vec4<real>) -> vec4<real> {
    return vec4<real>(lmi(z.xy), lmi(z.zw));
}

fn api(z: vec4<real>) -> vec4<real> {
    return vec4<real>(lpi(z.xy), lpi(z.zw));
}

fn zadd(z: Z3, y: Z3) -> Z3 {
    return Z3(aadd(z.a, y.a), ladd(z.l, y.l));
}

fn zsub(z: Z3, y: Z3) -> Z3 {
    return Z3(asub(z.a, y.a), lsub(z.l, y.l));
}

fn zmul(z: Z3, w: vec2<real>) -> Z3 {
    return Z3(amul(z.a, w), lmul(z.l, w));
}

fn zscale(z: Z3, k: real) -> Z3 {
    return Z3(ascale(z.a, k), lscale(z.l, k));
}

fn zneg(z: Z3) -> Z3 {
    return Z3(aneg(z.a), lneg(z.l));
}

fn zmi(z: Z3) -> Z3 {
    return Z3(ami(z.a), lmi(z.l));
}

fn zpi(z: Z3) -> Z3 {
    return Z3(api(z.a), lpi(z.l));
}

// e^{−2πi m/N}, 0 ≤ m < N, from the cosine and sine of the face angle mΔφ.
fn root(m: u32) -> vec2<real> {
    let t = angles[m];
    return vec2<real>(t.z, -t.w);
}

// e^{+2πi m/N}.
fn root_conj(m: u32) -> vec2<real> {
    let t = angles[m];
    return vec2<real>(t.z, t.w);
}

// Cell i of row j, where the transform runs in place.
fn z_load(b: u32, j: u32, i: u32) -> Z3 {
    let s = slot(b, j, i);
    return Z3(spectrum[s], spectrum_l[s]);
}

fn z_store(b: u32, j: u32, i: u32, z: Z3) {
    let s = slot(b, j, i);
    spectrum[s] = z.a;
    spectrum_l[s] = z.l;
}

// The row's cell i as a Z3.
fn row_z(b: u32, j: u32, i: u32) -> Z3 {
    let c = cell(b, j, i);
    let q = cons[c];
    return Z3(vec4<real>(q.yzw, cons_l[c]), vec2<real>(q.x, real(0.0)));
}

// e^{iθ} for |θ| ≤ π/2: Taylor series to θ²⁰ (remainder below 3e-16).
fn phase(x: real) -> vec2<real> {
    let y = x * x;
    // sin θ / θ and cos θ, Horner in θ², 1/((2k)(2k+1)) and 1/((2k−1)(2k)) per factor
    var s = real(1.0) - y * real(1.0 / 420.0);
    s = real(1.0) - y * s * real(1.0 / 342.0);
    s = real(1.0) - y * s * real(1.0 / 272.0);
    s = real(1.0) - y * s * real(1.0 / 210.0);
    s = real(1.0) - y * s * real(1.0 / 156.0);
    s = real(1.0) - y * s * real(1.0 / 110.0);
    s = real(1.0) - y * s * real(1.0 / 72.0);
    s = real(1.0) - y * s * real(1.0 / 42.0);
    s = real(1.0) - y * s * real(1.0 / 20.0);
    s = real(1.0) - y * s * real(1.0 / 6.0);
    var c = real(1.0) - y * real(1.0 / 380.0);
    c = real(1.0) - y * c * real(1.0 / 306.0);
    c = real(1.0) - y * c * real(1.0 / 240.0);
    c = real(1.0) - y * c * real(1.0 / 182.0);
    c = real(1.0) - y * c * real(1.0 / 132.0);
    c = real(1.0) - y * c * real(1.0 / 90.0);
    c = real(1.0) - y * c * real(1.0 / 56.0);
    c = real(1.0) - y * c * real(1.0 / 30.0);
    c = real(1.0) - y * c * real(1.0 / 12.0);
    c = real(1.0) - y * c * real(0.5);
    return vec2<real>(c, x * s);
}

// Mode k's factor e^{−2πi k c/N} over N (k signed, |k c| ≤ N/4: |θ| ≤ π/2); 0 for the
// Nyquist mode.
fn mode_factor(k: u32, c: real) -> vec2<real> {
    let inv_n = real(1.0) / real(f32(NPHI));
    let ks = select(real(f32(k)), real(f32(k)) - real(f32(NPHI)), 2u * k > NPHI);
    let keep = select(inv_n, real(0.0), 2u * k == NPHI);
    return phase(-real(2.0) * real(3.141592653589793) * ks * c * inv_n) * keep;
}

// Σ and the momenta (Σv_r⁻, Σv_r⁺, Σδℓ⁻, Σδℓ⁺) of one cell, or a flux of them.
struct Q5 {
    m: real,
    mq: vec4<real>,
}

fn q5_add(a: Q5, b: Q5) -> Q5 {
    return Q5(a.m + b.m, a.mq + b.mq);
}

fn q5_sub(a: Q5, b: Q5) -> Q5 {
    return Q5(a.m - b.m, a.mq - b.mq);
}

// The row as transport left it (column i of row j, member b).
fn row_cell(b: u32, j: u32, i: u32) -> Q5 {
    let c = cell(b, j, i);
    let q = cons[c];
    return Q5(q.x, vec4<real>(q.yzw, cons_l[c]));
}

// Where row j's cell i sits in `spectrum` and `spectrum_l`.
fn slot(b: u32, j: u32, i: u32) -> u32 {
    return (b * grid.nr + j) * NPHI + i;
}

// The shifted row (Σ, momenta), then the limited one.
fn shifted_load(b: u32, j: u32, i: u32) -> Q5 {
    let s = slot(b, j, i);
    return Q5(spectrum_l[s].x, spectrum[s]);
}

fn shifted_store(b: u32, j: u32, i: u32, q: Q5) {
    let s = slot(b, j, i);
    spectrum[s] = q.mq;
    spectrum_l[s].x = q.m;
}

// Row j moved by the fraction c with PPM (Colella & Woodward 1984, FARGO3D's PPA; the
// functions `transport` uses), where the exact shift is not to be trusted: PPM is
// monotone, so it makes no new minimum and keeps Σ positive. Face f is the left face
// of cell f; its flux is c times the mean of the upwind cell's limited parabola over
// the fraction. The fluxes go to `spectrum` first, then the update replaces them
// (F_N = F_0 kept aside, so exactly conservative).
fn ppm_row(b: u32, j: u32, c: real) {
    let pw = ppm_weights(c);
    let pos = c > real(0.0);
    for (var f = 0u; f < NPHI; f++) {
        // The upwind cell u and its neighbours u − 2..u + 2.
        let u = select(f, f + NPHI - 1u, pos);
        var q: array<Q5, 5>;
        q[0] = row_cell(b, j, (u + NPHI - 2u) % NPHI);
        q[1] = row_cell(b, j, (u + NPHI - 1u) % NPHI);
        q[2] = row_cell(b, j, u % NPHI);
        q[3] = row_cell(b, j, (u + 1u) % NPHI);
        q[4] = row_cell(b, j, (u + 2u) % NPHI);
        let dm = ppm_slope(q[0].m, q[1].m, q[2].m);
        let d0 = ppm_slope(q[1].m, q[2].m, q[3].m);
        let dp = ppm_slope(q[2].m, q[3].m, q[4].m);
        let dqm = ppm_slope4(q[0].mq, q[1].mq, q[2].mq);
        let dq0 = ppm_slope4(q[1].mq, q[2].mq, q[3].mq);
        let dqp = ppm_slope4(q[2].mq, q[3].mq, q[4].mq);
        let m = ppm_mean(q[2].m, ppm_face(q[1].m, q[2].m, dm, d0), ppm_face(q[2].m, q[3].m, d0, dp), pw);
        let mq = ppm_mean4(q[2].mq, ppm_face4(q[1].mq, q[2].mq, dqm, dq0),
            ppm_face4(q[2].mq, q[3].mq, dq0, dqp), pw);
        shifted_store(b, j, f, Q5(c * m, c * mq));
    }
    let f0 = shifted_load(b, j, 0u);
    for (var i = 0u; i < NPHI; i++) {
        let left = shifted_load(b, j, i);
        var right = f0;
        if (i + 1u < NPHI) {
            right = shifted_load(b, j, i + 1u);
        }
        shifted_store(b, j, i, q5_add(q5_sub(row_cell(b, j, i), right), left));
    }
}

// Whether the row needs the fallback: the exact shift takes some cell below
// SHIFT_FLOOR of its donor-cell value m_i = Σ_i − L_{i+1} + L_i (L_f = c Σ_upwind of
// face f); or, where Σ changes by more than a factor STEEP_RATIO within the cell and its two
// neighbours (a gap edge or a spike, not a resolved wave), puts a specific momentum
// outside their range by more than that range (plus RING_ROOM of its size: round-off).
// There the shift's ringing in Σq over a nearly empty cell is a velocity without
// bound, and next to a planet of μ = 1e-2 it stops the run within an orbit. A
// planet's wake at 2.5 cells per H rings too, harmlessly (Σ varies by per cents from
// cell to cell): limiting it there would move A's torque by 17% at 192×320.
// Two sweeps: `floor_or_steep` reads Σ alone (its answer is fs); `velocity_rings`
// reads the momenta and runs only for a row with a steep cell (a loop of no trips
// costs a software adapter nothing, a masked branch its every load).
fn needs_fallback(b: u32, j: u32, c: real, fs: vec2<bool>) -> bool {
    let len = select(0u, NPHI, fs.y && !fs.x);
    return fs.x || velocity_rings(b, j, c, len);
}

// (some cell below the floor, some cell steep), from Σ before and after the shift.
fn floor_or_steep(b: u32, j: u32, c: real) -> vec2<bool> {
    let pos = c > real(0.0);
    let first = cons[cell(b, j, 0u)].x;
    var prev = cons[cell(b, j, NPHI - 1u)].x;
    var here = first;
    var low_left = c * select(here, prev, pos);
    var below = false;
    var steep = false;
    for (var i = 0u; i < NPHI; i++) {
        var next = first;
        if (i + 1u < NPHI) {
            next = cons[cell(b, j, i + 1u)].x;
        }
        let low_right = c * select(next, here, pos);
        below = below || spectrum_l[slot(b, j, i)].x < real(SHIFT_FLOOR) * (here - low_right + low_left);
        steep = steep || max(max(prev, here), next) > real(STEEP_RATIO) * min(min(prev, here), next);
        low_left = low_right;
        prev = here;
        here = next;
    }
    return vec2<bool>(below, steep);
}

// Whether, at some steep cell among the first `len`, the shift puts a specific
// momentum out of the cell's and its neighbours' range by more than that range.
fn velocity_rings(b: u32, j: u32, c: real, len: u32) -> bool {
    if (len == 0u) {
        return false;
    }
    let pos = c > real(0.0);
    let first = row_cell(b, j, 0u);
    var prev = row_cell(b, j, NPHI - 1u);
    var here = first;
    var low_left = c * select(here.m, prev.m, pos);
    var bad = false;
    for (var i = 0u; i < len; i++) {
        var next = first;
        if (i + 1u < NPHI) {
            next = row_cell(b, j, i + 1u);
        }
        let low_right = c * select(next.m, here.m, pos);
        let m_low = here.m - low_right + low_left;
        let q = shifted_load(b, j, i);
        let vp = prev.mq / prev.m;
        let vh = here.mq / here.m;
        let vn = next.mq / next.m;
        let lo = min(min(vp, vh), vn);
        let hi = max(max(vp, vh), vn);
        let room = (hi - lo) + real(RING_ROOM) * max(abs(lo), abs(hi));
        let v = q.mq / max(q.m, real(SHIFT_FLOOR) * m_low);
        let steep = max(max(prev.m, here.m), next.m) > real(STEEP_RATIO) * min(min(prev.m, here.m), next.m);
        bad = bad || (steep && (any(v < lo - room) || any(v > hi + room)));
        low_left = low_right;
        prev = here;
        here = next;
    }
    return bad;
}

@compute @workgroup_size(SPECTRAL_WG)
fn spectral_shift(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.z;
    let j = step.transport_lo + gid.x;
    // Rows far from every body take PPM in `transport` (P_SPECTRAL, spectral_rows);
    // the multirate step shifts only the rows of its level.
    if (j >= step.transport_hi || prof(b, P_SPECTRAL, j) < real(0.5) || !steps_row(j)) {
        return;
    }
    // s_j in cells, as `transport`'s row_motion: whole cells brought into [0, N).
    let nt = row_speed(b, j) * row_dt_rdphi(b, j);
    let whole = floor(nt + real(0.5));
    let n = whole_cells(whole);
    let c = nt - whole;
    // The exact shift by c (`fft_shift`, generated for N): Σ shifted into
    // `spectrum_l`, the momenta still in transform in `spectrum`.
    fft_shift(b, j, c);
    // A row with no cell below the floor and no steep cell keeps the exact shift: its
    // momenta go straight into the row, n whole cells on. Every other row keeps them
    // in `spectrum` for the check, then PPM instead where the row needs it, then the
    // whole cells. Loops whose lengths say which rows run them, not branches: a
    // software adapter runs a masked branch's every load.
    let fs = floor_or_steep(b, j, c);
    let kept = fs.x || fs.y;
    let cols = grid.nphi / N1;
    untwiddled_momenta(b, j, n, select(cols, 0u, kept));
    untwiddled_momenta_kept(b, j, select(0u, cols, kept));
    if (needs_fallback(b, j, c, fs)) {
        ppm_row(b, j, c);
        atomicAdd(&status[status_fallback(b)], NPHI);
    }
    for (var i = 0u; i < select(0u, NPHI, kept); i++) {
        shifted_to_row(b, j, i, n, shifted_load(b, j, i));
    }
}

// Stage 3: cell i of the shifted row into the row n whole cells on, a re-indexing
// on write.
fn shifted_to_row(b: u32, j: u32, i: u32, n: u32, q: Q5) {
    let dest = i + n - select(0u, NPHI, i + n >= NPHI);
    let cc = cell(b, j, dest);
    cons[cc] = vec4<real>(q.m, q.mq.xyz);
    cons_l[cc] = q.mq.w;
    check_cell(q.m, b, j, dest);
}
