// spectral_shift.wgsl — the row-uniform part of the orbital advection with
// `subcell_remap = "spectral"`: each row, after `transport`'s radial and residual
// stages, is moved by its whole uniform motion s_j = u_j Δt/(r_j Δφ) cells (whole cells
// and fraction at once) by shifting its trigonometric interpolant: every Fourier mode
// k of the row is multiplied by e^{−2πi k s/N} (N = nφ, k signed, |k| < N/2).
//
// Why: a shift of the interpolant is exact, so shifts compose, T(a)·T(b) = T(a + b),
// whatever the fractions. A planet drifting over the grid then sees the gas moved by
// the same operator whatever Ω_f and whatever dt: a grid turned by ΔΩ t only adds a
// shift common to every row, which commutes with the rest of the step up to that
// step's own discretisation (the residual's limiter, the potential at cell centres).
// The piecewise remaps (PPM, WENO) lose a little of a feature each time, by an amount
// that depends on the fraction, hence on dt and on the frame.
// - Mass and momenta: mode 0 (each row's total) is multiplied by 1, so the scheme is
//   conservative; nothing is limited, so nothing is clipped.
// - The Nyquist mode k = N/2 cannot be shifted by a fraction and stay real: it is
//   removed in every row every step (the operator stays a group: T(a)P·T(b)P =
//   T(a + b)P). It is the grid-scale zig-zag along φ, which no scheme resolves.
// - The FFT: Stockham autosort stages S_1..S_K (natural order in and out; Govindaraju
//   et al. 2008), radices 8, 4, 2, 3, 5, 7 (`FFT_RADIX`, fixed per pipeline), one
//   workgroup per row, a storage barrier between stages. The inverse is the adjoint,
//   S_1ᴴ..S_Kᴴ in reverse order, over N: S_K, the shift of the modes and S_Kᴴ are one
//   pass (the modes stay in registers), so a row takes 2K − 1 passes over memory. The
//   row is read from and written to `cons`; in between, the two halves of `spectrum`
//   take turns. Twiddles e^{−2πi m/N} are the host's `angles` (f64 where the kernels
//   are: no transcendental function on `real`), one per butterfly, raised to the
//   powers it needs; the fractional phase comes from `phase`, a polynomial good to
//   1e-16 on |θ| ≤ π/2.
//
// Three complex signals per cell: z.a = (Σv_r⁻ + iΣv_r⁺, Σδℓ⁻ + iΣδℓ⁺), z.l = Σ + i·0.
// The shift is complex-linear and maps real rows to real rows, so packing two real
// fields into one complex signal moves each exactly as alone; the momenta are paired
// with each other, not with Σ, because the FFT's round-off is relative to the larger.
struct Z3 {
    a: vec4<real>,
    l: vec2<real>,
}

fn cmul(z: vec2<real>, w: vec2<real>) -> vec2<real> {
    return vec2<real>(z.x * w.x - z.y * w.y, z.x * w.y + z.y * w.x);
}

fn zmul(z: Z3, w: vec2<real>) -> Z3 {
    var o: Z3;
    o.a = vec4<real>(cmul(z.a.xy, w), cmul(z.a.zw, w));
    o.l = cmul(z.l, w);
    return o;
}

fn zadd(z: Z3, y: Z3) -> Z3 {
    var o: Z3;
    o.a = z.a + y.a;
    o.l = z.l + y.l;
    return o;
}

fn zsub(z: Z3, y: Z3) -> Z3 {
    var o: Z3;
    o.a = z.a - y.a;
    o.l = z.l - y.l;
    return o;
}

// −i z
fn zmi(z: Z3) -> Z3 {
    var o: Z3;
    o.a = vec4<real>(z.a.y, -z.a.x, z.a.w, -z.a.z);
    o.l = vec2<real>(z.l.y, -z.l.x);
    return o;
}

fn zconj(z: Z3) -> Z3 {
    var o: Z3;
    o.a = vec4<real>(z.a.x, -z.a.y, z.a.z, -z.a.w);
    o.l = vec2<real>(z.l.x, -z.l.y);
    return o;
}

// The values of one butterfly (up to RADIX_MAX = 8). Every loop over them runs to
// the radix, a constant once `fft_pass` is inlined, so the compiler unrolls it and
// keeps the values in registers (a radix of 16 spills them: four times slower on a
// software adapter).
const RADIX_MAX: u32 = 8u;
alias Bfly = array<Z3, RADIX_MAX>;

// e^{−2πi m/N}, 0 ≤ m < N, from the cosine and sine of the face angle mΔφ.
fn root(m: u32) -> vec2<real> {
    let t = angles[m];
    return vec2<real>(t.z, -t.w);
}

// e^{−2πi m/p} for the odd radices (m < p).
fn odd_root(p: u32, m: u32) -> vec2<real> {
    if (p == 3u) {
        return array<vec2<real>, 3>(vec2<real>(1.0, 0.0), vec2<real>(-0.5, -0.86602540378443864676),
            vec2<real>(-0.5, 0.86602540378443864676))[m];
    }
    if (p == 5u) {
        return array<vec2<real>, 5>(vec2<real>(1.0, 0.0),
            vec2<real>(0.30901699437494742410, -0.95105651629515357212),
            vec2<real>(-0.80901699437494742410, -0.58778525229247312917),
            vec2<real>(-0.80901699437494742410, 0.58778525229247312917),
            vec2<real>(0.30901699437494742410, 0.95105651629515357212))[m];
    }
    return array<vec2<real>, 7>(vec2<real>(1.0, 0.0),
        vec2<real>(0.62348980185873353053, -0.78183148246802980871),
        vec2<real>(-0.22252093395631440429, -0.97492791218182360702),
        vec2<real>(-0.90096886790241912624, -0.43388373911755812048),
        vec2<real>(-0.90096886790241912624, 0.43388373911755812048),
        vec2<real>(-0.22252093395631440429, 0.97492791218182360702),
        vec2<real>(0.62348980185873353053, 0.78183148246802980871))[m];
}

// Output q of an odd-radix DFT: Σ_r x_r e^{−2πi rq/p}, written out (no loop, so that
// it stays in registers).
fn odd_output(x: Bfly, p: u32, q: u32) -> Z3 {
    var acc = zadd(x[0], zmul(x[1], odd_root(p, q % p)));
    acc = zadd(acc, zmul(x[2], odd_root(p, (2u * q) % p)));
    if (p > 3u) {
        acc = zadd(acc, zmul(x[3], odd_root(p, (3u * q) % p)));
        acc = zadd(acc, zmul(x[4], odd_root(p, (4u * q) % p)));
    }
    if (p > 5u) {
        acc = zadd(acc, zmul(x[5], odd_root(p, (5u * q) % p)));
        acc = zadd(acc, zmul(x[6], odd_root(p, (6u * q) % p)));
    }
    return acc;
}

// The DFT of four values: X0 = a + b + c + d, X1 = a − ib − c + id, X2 = a − b + c − d,
// X3 = a + ib − c − id.
fn dft4(a: Z3, b: Z3, c: Z3, d: Z3) -> array<Z3, 4> {
    let s0 = zadd(a, c);
    let s1 = zsub(a, c);
    let t0 = zadd(b, d);
    let t1 = zmi(zsub(b, d));
    return array<Z3, 4>(zadd(s0, t0), zadd(s1, t1), zsub(s0, t0), zsub(s1, t1));
}

// The forward DFT of the first p values of x, written out: 2, 4; 8 as two DFTs of 4
// (even and odd inputs) and X_q = E_q ± e^{−2πi q/8} O_q; 3, 5, 7 directly.
fn dft(x: Bfly, p: u32) -> Bfly {
    var o: Bfly;
    if (p == 2u) {
        o[0] = zadd(x[0], x[1]);
        o[1] = zsub(x[0], x[1]);
    } else if (p == 4u) {
        let y = dft4(x[0], x[1], x[2], x[3]);
        o[0] = y[0];
        o[1] = y[1];
        o[2] = y[2];
        o[3] = y[3];
    } else if (p == 8u) {
        let e = dft4(x[0], x[2], x[4], x[6]);
        let f = dft4(x[1], x[3], x[5], x[7]);
        let h = real(0.70710678118654752440);
        let f1 = zmul(f[1], vec2<real>(h, -h));
        let f2 = zmi(f[2]);
        let f3 = zmul(f[3], vec2<real>(-h, -h));
        o[0] = zadd(e[0], f[0]);
        o[1] = zadd(e[1], f1);
        o[2] = zadd(e[2], f2);
        o[3] = zadd(e[3], f3);
        o[4] = zsub(e[0], f[0]);
        o[5] = zsub(e[1], f1);
        o[6] = zsub(e[2], f2);
        o[7] = zsub(e[3], f3);
    } else {
        o[0] = odd_output(x, p, 0u);
        o[1] = odd_output(x, p, 1u);
        o[2] = odd_output(x, p, 2u);
        if (p > 3u) {
            o[3] = odd_output(x, p, 3u);
            o[4] = odd_output(x, p, 4u);
        }
        if (p > 5u) {
            o[5] = odd_output(x, p, 5u);
            o[6] = odd_output(x, p, 6u);
        }
    }
    return o;
}

// The inverse DFT without the 1/p: the conjugate of the DFT of the conjugates.
fn idft(y: Bfly, p: u32) -> Bfly {
    var c: Bfly;
    for (var r = 0u; r < p; r++) {
        c[r] = zconj(y[r]);
    }
    let x = dft(c, p);
    var o: Bfly;
    for (var r = 0u; r < p; r++) {
        o[r] = zconj(x[r]);
    }
    return o;
}

// x_r times w^r, or times conj(w)^r (`adjoint`), for r < p.
fn twiddle(x: Bfly, w0: vec2<real>, p: u32, adjoint: bool) -> Bfly {
    let w = select(w0, vec2<real>(w0.x, -w0.y), adjoint);
    var o = x;
    var wr = w;
    for (var r = 1u; r < p; r++) {
        o[r] = zmul(x[r], wr);
        wr = cmul(wr, w);
    }
    return o;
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

// The row's motion this step as e^{−2πi k s/N} for mode k: whole cells from the root
// table, the fraction c ∈ [−½, ½] from `phase`; 0 for the Nyquist mode.
struct Shift {
    whole: u32,
    c: real,
}

fn mode_factor(k: u32, sh: Shift) -> vec2<real> {
    let n = grid.nphi;
    if (2u * k == n) {
        return vec2<real>(real(0.0));
    }
    // signed k for the fraction (|k c| ≤ N/4: |θ| ≤ π/2); any k for whole cells
    let ks = select(real(f32(k)), real(f32(k)) - real(f32(n)), 2u * k > n);
    let turn = phase(-real(2.0) * real(3.141592653589793) * ks * sh.c / real(f32(n)));
    return cmul(root((k * sh.whole) % n), turn);
}

// Where a pass reads and writes: bank 0 is the row itself (`cons`, `cons_l`, real),
// banks 1 and 2 the halves of `spectrum` and `spectrum_l`.
struct Pass {
    b: u32,
    j: u32,
    src: u32,
    dst: u32,
}

fn flat(g: Pass, i: u32) -> u32 {
    return (g.b * grid.nr + g.j) * grid.nphi + i;
}

fn load(g: Pass, i: u32) -> Z3 {
    var z: Z3;
    if (g.src == 0u) {
        let c = cell(g.b, g.j, i);
        let q = cons[c];
        z.a = vec4<real>(q.yzw, cons_l[c]);
        z.l = vec2<real>(q.x, real(0.0));
    } else {
        let k = (g.src - 1u) * plane() + flat(g, i);
        z.a = spectrum[k];
        z.l = spectrum_l[k];
    }
    return z;
}

// Into bank 0 goes the real part over N, with the bad-cell check.
fn store(g: Pass, i: u32, z: Z3) {
    if (g.dst == 0u) {
        let inv_n = real(1.0) / real(f32(grid.nphi));
        let c = cell(g.b, g.j, i);
        let s = z.l.x * inv_n;
        cons[c] = vec4<real>(s, z.a.xyz * inv_n);
        cons_l[c] = z.a.w * inv_n;
        check_cell(s, g.b, g.j, i);
    } else {
        let k = (g.dst - 1u) * plane() + flat(g, i);
        spectrum[k] = z.a;
        spectrum_l[k] = z.l;
    }
}

// The p values at i0 + r·step, r < p.
fn gather(g: Pass, i0: u32, step: u32, p: u32) -> Bfly {
    var x: Bfly;
    for (var r = 0u; r < p; r++) {
        x[r] = load(g, i0 + r * step);
    }
    return x;
}

fn scatter(g: Pass, i0: u32, step: u32, p: u32, x: Bfly) {
    for (var r = 0u; r < p; r++) {
        store(g, i0 + r * step, x[r]);
    }
}

// The modes f0 + q·step (q < p) times their shift factors.
fn shift_modes(y: Bfly, f0: u32, step: u32, p: u32, sh: Shift) -> Bfly {
    var o = y;
    for (var q = 0u; q < p; q++) {
        o[q] = zmul(y[q], mode_factor(f0 + q * step, sh));
    }
    return o;
}

// Stockham stage S of radix p: butterfly t reads the inputs t + r·m (m = N/p),
// twiddled by w^r, w = e^{−2πi k/(ns p)} (k = t mod ns, ns the length of the
// transforms before this stage), and writes the outputs (t − k)·p + k + q·ns.
// `kind`: 0 the forward stage; 1 the forward stage, the shift of the modes (its
// outputs are the spectrum) and the adjoint stage Sᴴ; 2 the adjoint stage Sᴴ alone,
// which reads where S writes, applies the inverse DFT and the conjugate twiddles, and
// writes where S reads.
fn fft_stage(g: Pass, lid: u32, p: u32, ns: u32, kind: u32, sh: Shift) {
    let n = grid.nphi;
    let m = n / p;
    let span = n / (ns * p);
    let pow2 = (ns & (ns - 1u)) == 0u;
    for (var t = lid; t < m; t += SPECTRAL_WG) {
        var k: u32;
        if (pow2) {
            k = t & (ns - 1u);
        } else {
            k = t % ns;
        }
        let d = (t - k) * p + k;
        let w = root(k * span);
        if (kind == 2u) {
            scatter(g, t, m, p, twiddle(idft(gather(g, d, ns, p), p), w, p, true));
        } else {
            let y = dft(twiddle(gather(g, t, m, p), w, p, false), p);
            if (kind == 0u) {
                scatter(g, d, ns, p, y);
            } else {
                let x = idft(shift_modes(y, d, ns, p, sh), p);
                scatter(g, t, m, p, twiddle(x, w, p, true));
            }
        }
    }
}

// Pass s of the 2 FFT_STAGES − 1 (s a constant at each call in `fft_passes`, so that
// every branch on it and on the radix folds away when the kernel is compiled: a
// software adapter would otherwise run every branch under a mask): S_1..S_{K−1},
// then S_K with the shift and S_Kᴴ, then S_{K−1}ᴴ..S_1ᴴ. Bank 0 in and out, banks 1
// and 2 between; K ≥ 2 (nφ is a multiple of 16), so no pass reads and writes bank 0.
fn fft_pass(b: u32, j: u32, lid: u32, sh: Shift, s: u32) {
    let k = FFT_STAGES;
    let last = 2u * k - 2u;
    var g: Pass;
    g.b = b;
    g.j = j;
    g.src = select((s - 1u) % 2u + 1u, 0u, s == 0u);
    g.dst = select(s % 2u + 1u, 0u, s == last);
    if (s + 1u < k) {
        fft_stage(g, lid, FFT_RADIX[s], FFT_NS[s], 0u, sh);
    } else if (s + 1u == k) {
        fft_stage(g, lid, FFT_RADIX[s], FFT_NS[s], 1u, sh);
    } else {
        let i = last - s;
        fft_stage(g, lid, FFT_RADIX[i], FFT_NS[i], 2u, sh);
    }
}

@compute @workgroup_size(SPECTRAL_WG)
fn spectral_shift(@builtin(workgroup_id) wid: vec3<u32>,
                  @builtin(local_invocation_index) lid: u32) {
    let b = wid.z;
    let j = wid.x;
    // s_j in cells, as `transport`'s row_motion: whole cells brought into [0, N).
    let nt = row_speed(b, j) * row_dt_rdphi(b, j);
    let whole = floor(nt + real(0.5));
    var sh: Shift;
    sh.whole = whole_cells(whole);
    sh.c = nt - whole;
    // The passes (`fft_passes`, unrolled by the host for this row length).
    fft_passes(b, j, lid, sh);
}
