// spectral_shift.wgsl — the row-uniform part of the orbital advection with
// `subcell_remap = "spectral"`: each row, after `transport`'s radial and residual
// stages, is moved by its uniform motion s_j = u_j Δt/(r_j Δφ) = n_j + c_j cells: the
// fraction c_j ∈ [−½, ½] by shifting the row's trigonometric interpolant (every Fourier
// mode k, |k| < N/2, times e^{−2πi k c/N}, N = nφ), flux-corrected where that would
// empty a cell, then the whole cells n_j by re-indexing on write.
//
// Why: a shift of the interpolant is exact, so shifts compose, T(a)·T(b) = T(a + b),
// whatever the fractions. A planet drifting over the grid then sees the gas moved by
// the same operator whatever Ω_f and whatever dt: a grid turned by ΔΩ t only adds a
// shift common to every row, which commutes with the rest of the step up to that
// step's own discretisation. The piecewise remaps (PPM, WENO) lose a little of a
// feature each time, by an amount that depends on the fraction, hence on dt and on the
// frame; a local stencil of any practical width loses the grid-scale part of a
// planet's wake (a 12-cell Lagrange shift moved A's drifting torque by 9% at 192×320).
// - The Nyquist mode k = N/2 cannot be shifted by a fraction and stay real: it is
//   removed in every row every step (the operator stays a group: T(a)P·T(b)P =
//   T(a + b)P). It is the grid-scale zig-zag along φ, which no scheme resolves.
// - The limiter (`limit_row`): the exact shift rings next to a jump (Gibbs), and next
//   to a Jupiter-mass planet's gap edge that empties cells. So the shift is written as
//   face fluxes, F_f = W(φ_f) − W(φ_f − c) of the interpolant's primitive W, and
//   corrected (Zalesak 1979) against the donor-cell flux c·Σ_upwind, which is
//   monotone for |c| ≤ 1: no cell falls below SHIFT_FLOOR of its donor-cell value,
//   and the momenta follow the limited mass fluxes. A row the exact shift leaves
//   above the floor everywhere (every resolved row) keeps the exact shift, bit for
//   bit. Mass and momenta stay exactly conservative either way (a flux leaves one
//   cell as it enters the next), and a uniform velocity stays uniform.
//
// One invocation per row: on a software adapter a lane runs one row's transforms in
// its own memory, with no barrier and no shared memory; a workgroup of rows runs as
// one SIMD group, every lane at the same index. The FFT: Stockham autosort stages
// S_1..S_K (natural order in and out; Govindaraju et al. 2008) of the radices the host
// chose for N (`FFT_STAGES`: 8 while it divides, then 4, 2, then N's odd prime factors,
// any size), between two rows of private memory; the inverse is the adjoint,
// S_Kᴴ..S_1ᴴ, over N. Twiddles e^{−2πi m/N} are the host's `angles` (f64 where the
// kernels are: no transcendental function on `real`); the fractional phase comes from
// `phase`, a polynomial good to 1e-16 on |θ| ≤ π/2. Three complex signals per row,
// one after the other: (Σv_r⁻, Σv_r⁺), (Σδℓ⁻, Σδℓ⁺), (Σ, 0). The shift is
// complex-linear and maps real rows to real rows, so packing two real fields into one
// complex signal moves each exactly as alone; the momenta are paired with each other,
// not with Σ, because the FFT's round-off is relative to the larger.
//
// `spectrum` and `spectrum_l` hold the row in transform, then the shifted row, then the
// limited one; `spectrum_l`'s last two slots the limiter's antidiffusive mass fluxes
// and ratios.

// Three complex signals per cell: a = (Σv_r⁻ + iΣv_r⁺, Σδℓ⁻ + iΣδℓ⁺), l = Σ + i·0.
struct Z3 {
    a: vec4<real>,
    l: vec2<real>,
}


fn cmul(z: vec2<real>, w: vec2<real>) -> vec2<real> {
    return vec2<real>(z.x * w.x - z.y * w.y, z.x * w.y + z.y * w.x);
}

fn zmul(z: Z3, w: vec2<real>) -> Z3 {
    return Z3(vec4<real>(cmul(z.a.xy, w), cmul(z.a.zw, w)), cmul(z.l, w));
}

fn zadd(z: Z3, y: Z3) -> Z3 {
    return Z3(z.a + y.a, z.l + y.l);
}

fn zsub(z: Z3, y: Z3) -> Z3 {
    return Z3(z.a - y.a, z.l - y.l);
}

fn zneg(z: Z3) -> Z3 {
    return Z3(-z.a, -z.l);
}

// −i z and +i z
fn zmi(z: Z3) -> Z3 {
    return Z3(vec4<real>(z.a.y, -z.a.x, z.a.w, -z.a.z), vec2<real>(z.l.y, -z.l.x));
}

fn zpi(z: Z3) -> Z3 {
    return Z3(vec4<real>(-z.a.y, z.a.x, -z.a.w, z.a.z), vec2<real>(-z.l.y, z.l.x));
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
    return Z3(spectrum[s], spectrum_l[s].xy);
}

fn z_store(b: u32, j: u32, i: u32, z: Z3) {
    let s = slot(b, j, i);
    spectrum[s] = z.a;
    spectrum_l[s] = vec4<real>(z.l, real(0.0), real(0.0));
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

fn q5_scale(a: Q5, x: real) -> Q5 {
    return Q5(a.m * x, a.mq * x);
}

// b where `pick`, else a (`select` for Q5).
fn q5_select(a: Q5, b: Q5, pick: bool) -> Q5 {
    return Q5(select(a.m, b.m, pick), select(a.mq, b.mq, vec4<bool>(pick)));
}

// The row as transport left it (column i of row j, member b).
fn row_cell(b: u32, j: u32, i: u32) -> Q5 {
    let c = cell(b, j, i);
    let q = cons[c];
    return Q5(q.x, vec4<real>(q.yzw, cons_l[c]));
}

// Where row j's cell i sits in `spectrum` and `spectrum_l` (and, for the limiter's
// face velocities, in `star`, free once `transport` has read it).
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

// The antidiffusive mass flux through face i and the specific momenta it carries,
// and the limiter's R of cell i.
struct Anti {
    m: real,
    u: vec4<real>,
}

fn anti_load(b: u32, j: u32, i: u32) -> Anti {
    let s = slot(b, j, i);
    return Anti(spectrum_l[s].z, star[s]);
}

fn anti_store(b: u32, j: u32, i: u32, a: real, u: vec4<real>) {
    let s = slot(b, j, i);
    spectrum_l[s].z = a;
    star[s] = u;
}

fn ratio_load(b: u32, j: u32, i: u32) -> real {
    return spectrum_l[slot(b, j, i)].w;
}

fn ratio_store(b: u32, j: u32, i: u32, r: real) {
    spectrum_l[slot(b, j, i)].w = r;
}

// The flux-corrected shift of row j by the fraction c (see the file's head). Face f is
// the left face of cell f. The exact shift's mass fluxes follow from the shifted row
// Σ′: F_f = P_f − ⟨P⟩ + c⟨Σ⟩ with P_f = Σ_{i<f} (Σ_i − Σ′_i), so that Σ′_i = Σ_i −
// F_{i+1} + F_i; the mean of F over the faces is c⟨Σ⟩ because every mode k ≠ 0 of the
// interpolant's primitive averages to zero over them. The donor-cell flux is
// L_f = c Σ_{f−1} (c > 0) or c Σ_f, the antidiffusive flux A_f = F_f − L_f. Cell i may
// lose to the A at most (1 − floor) of its donor-cell mass m_i = Σ_i − L_{i+1} + L_i:
// R_i = min(1, (1 − floor) m_i / P_i), P_i what the A take out of it; face f keeps
// C_f A_f, C_f the R of the cell its A takes from. In such a row the momenta follow
// the mass (consistent transport, as the residual stage): each face carries its
// limited mass flux times the specific momenta of the cell that flux leaves, so a cell
// keeps its own velocities for what stays and takes its neighbours' for what comes in,
// and no velocity rings where Σ is small. Result in place of the shifted row; returns
// the faces limited.
fn limit_row(b: u32, j: u32, c: real) -> u32 {
    let inv_n = real(1.0) / real(f32(NPHI));
    // ⟨P⟩ and ⟨q⟩, in one pass (P as it will be recomputed, in the same order).
    var p = Q5(real(0.0), vec4<real>(real(0.0)));
    var p_sum = p;
    var q_sum = p;
    for (var i = 0u; i < NPHI; i++) {
        p_sum = q5_add(p_sum, p);
        let q = row_cell(b, j, i);
        q_sum = q5_add(q_sum, q);
        p = q5_add(p, q5_sub(q, shifted_load(b, j, i)));
    }
    let base = q5_sub(q5_scale(q_sum, c * inv_n), q5_scale(p_sum, inv_n));
    let pos = c > real(0.0);
    // Pass 2: the exact fluxes F_f, kept as the antidiffusive mass flux A_f and the
    // specific momenta F_q/F_m they carry; R_{f−1} once A_f is known.
    p = Q5(real(0.0), vec4<real>(real(0.0)));
    let q_last = row_cell(b, j, NPHI - 1u);
    var q_prev = q_last;
    var low_prev = real(0.0);
    var anti_prev = real(0.0);
    var low0 = real(0.0);
    var anti0 = real(0.0);
    let keep = real(1.0) - real(SHIFT_FLOOR);
    for (var f = 0u; f < NPHI; f++) {
        let q = row_cell(b, j, f);
        let high = q5_add(base, p);
        let low = c * select(q.m, q_prev.m, pos);
        let anti = high.m - low;
        anti_store(b, j, f, anti, face_velocity(high, q_prev, q));
        if (f == 0u) {
            low0 = low;
            anti0 = anti;
        } else {
            ratio_store(b, j, f - 1u, ratio(q_prev.m - low + low_prev, anti, anti_prev, keep));
        }
        p = q5_add(p, q5_sub(q, shifted_load(b, j, f)));
        q_prev = q;
        low_prev = low;
        anti_prev = anti;
    }
    let r_last = ratio(q_last.m - low0 + low_prev, anti0, anti_prev, keep);
    ratio_store(b, j, NPHI - 1u, r_last);
    // Pass 3: the limited fluxes and the update, F_N = F_0 (so exactly conservative).
    var limited = 0u;
    let q_first = row_cell(b, j, 0u);
    let f0 = limited_flux(q_last, q_first, ratio_load(b, j, 0u), r_last, anti_load(b, j, 0u), c);
    limited += u32(f0.limited);
    var f_left = f0.f;
    var q = q_first;
    var r_i = ratio_load(b, j, 0u);
    for (var i = 0u; i < NPHI; i++) {
        var f_right = f0.f;
        var q_next = q_first;
        var r_next = r_i;
        if (i + 1u < NPHI) {
            q_next = row_cell(b, j, i + 1u);
            r_next = ratio_load(b, j, i + 1u);
            let fr = limited_flux(q, q_next, r_next, r_i, anti_load(b, j, i + 1u), c);
            limited += u32(fr.limited);
            f_right = fr.f;
        }
        shifted_store(b, j, i, q5_add(q5_sub(q, f_right), f_left));
        f_left = f_right;
        q = q_next;
        r_i = r_next;
    }
    return limited;
}

// The specific momenta the exact flux `high` carries through the face between cells l
// and r, F_q/F_m, held within the range of the two cells' own (where F_m is near zero
// the ratio means nothing; where it is not, an exact shift of resolved rows stays in
// that range).
fn face_velocity(high: Q5, l: Q5, r: Q5) -> vec4<real> {
    let ql = l.mq / l.m;
    let qr = r.mq / r.m;
    let u = high.mq / high.m;
    let inside = abs(high.m) > real(0.0);
    return clamp(select(select(qr, ql, high.m > real(0.0)), u, vec4<bool>(inside)), min(ql, qr), max(ql, qr));
}

struct Face {
    f: Q5,
    limited: bool,
}

// The flux through the face between cells l and r (their R: `r_r`, `r_l`): the mass
// L + C A, C the R of the cell A takes from, and the momenta at the face's specific
// value (`face_velocity`).
fn limited_flux(l: Q5, r: Q5, r_r: real, r_l: real, a: Anti, c: real) -> Face {
    let cf = select(r_r, r_l, a.m > real(0.0));
    let m = c * select(r.m, l.m, c > real(0.0)) + cf * a.m;
    var o: Face;
    o.f = Q5(m, a.u * m);
    o.limited = cf < real(1.0);
    return o;
}

// R of a cell: of its donor-cell mass `low`, (1 − floor) may go to the antidiffusive
// fluxes through its right face (`right` > 0 leaves) and its left face (`left` < 0).
fn ratio(low: real, right: real, left: real, keep: real) -> real {
    let out = max(right, real(0.0)) + max(-left, real(0.0));
    let room = keep * low;
    return select(real(1.0), room / out, out > room);
}

// Whether the row needs the flux correction: the exact shift takes some cell below
// SHIFT_FLOOR of its donor-cell value m_i = Σ_i − L_{i+1} + L_i (L_f = c Σ_upwind of
// face f); or, where Σ changes by more than a factor 2 within the cell and its two
// neighbours (a gap edge or a spike, not a resolved wave), puts a specific momentum
// outside their range by more than that range (plus 1e-3 of its size: round-off).
// There the shift's ringing in Σq over a nearly empty cell is a velocity without
// bound, and next to a planet of μ = 1e-2 it stops the run within an orbit. A
// planet's wake at 2.5 cells per H rings too, harmlessly (Σ varies by per cents from
// cell to cell): limiting it there moved A's torque by 17% at 192×320, so it is not.
fn needs_limit(b: u32, j: u32, c: real) -> bool {
    let pos = c > real(0.0);
    let first = row_cell(b, j, 0u);
    var prev = row_cell(b, j, NPHI - 1u);
    var here = first;
    var low_left = c * select(here.m, prev.m, pos);
    var bad = false;
    for (var i = 0u; i < NPHI; i++) {
        var next = first;
        if (i + 1u < NPHI) {
            next = row_cell(b, j, i + 1u);
        }
        let low_right = c * select(next.m, here.m, pos);
        let m_low = here.m - low_right + low_left;
        let q = shifted_load(b, j, i);
        bad = bad || q.m < real(SHIFT_FLOOR) * m_low;
        let vp = prev.mq / prev.m;
        let vh = here.mq / here.m;
        let vn = next.mq / next.m;
        let lo = min(min(vp, vh), vn);
        let hi = max(max(vp, vh), vn);
        let room = (hi - lo) + real(1e-3) * max(abs(lo), abs(hi));
        let v = q.mq / max(q.m, real(SHIFT_FLOOR) * m_low);
        let steep = max(max(prev.m, here.m), next.m) > real(2.0) * min(min(prev.m, here.m), next.m);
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
    let j = gid.x;
    if (j >= grid.nr) {
        return;
    }
    // s_j in cells, as `transport`'s row_motion: whole cells brought into [0, N).
    let nt = row_speed(b, j) * row_dt_rdphi(b, j);
    let whole = floor(nt + real(0.5));
    let n = whole_cells(whole);
    let c = nt - whole;
    // The exact shift by c (`fft_shift`, generated for N) into `spectrum`, then the flux
    // correction where the row needs it.
    fft_shift(b, j, c);
    if (needs_limit(b, j, c)) {
        let limited = limit_row(b, j, c);
        atomicAdd(&status[1u + grid.nmem + b], limited);
    }
    // Stage 3: the whole cells, a re-indexing on write.
    for (var i = 0u; i < NPHI; i++) {
        let q = shifted_load(b, j, i);
        let dest = i + n - select(0u, NPHI, i + n >= NPHI);
        let cc = cell(b, j, dest);
        cons[cc] = vec4<real>(q.m, q.mq.xyz);
        cons_l[cc] = q.mq.w;
        check_cell(q.m, b, j, dest);
    }
}
