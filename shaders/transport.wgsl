// transport.wgsl — conservative transport of mass and momenta, radial then azimuthal,
// with FARGO orbital advection, one kernel.
//
// Transported: Σ and four specific quantities, each the value at one of the cell's
// faces — v_r at the inner and outer face, δℓ = r δv at the left and right face —
// carried by the mass flux with van Leer's second-order upwind interpolation
// (consistent transport, FARGO3D; Benítez-Llambay & Masset 2016). The rotation curve's
// own angular momentum ℓ0(r) = r v_φ0 is interpolated exactly (host profiles), so only
// the residual δℓ is stored.
//
// Azimuthal transport in three stages, as FARGO3D's (Masset 2000): row j moves with
// its current mean velocity over the grid u_j = v_φ0 − Ω_f r + ⟨δv*⟩_j (`row_motion`),
// split into n_j = round(u_j dt/(rΔφ)) whole cells and a row-uniform fraction
// c_j ∈ [−1/2, 1/2]; what is left on each face, δv* − ⟨δv*⟩_j, is the residual.
//   1. the residual, with van Leer (`residual_face`), as the radial step;
//   2. the uniform fraction, a remap by c_j: with the piecewise parabolic method
//      (`ppm_mean`, FARGO3D's PPA) or with a fifth-order semi-Lagrangian
//      WENO (`uniform_face`), whose error per cell moved hardly depends on c (PPM's
//      does), so that the torque on a planet moving over the grid does not depend on
//      dt once the planet's potential spans a few cells;
//   3. the whole-cell shift, a re-indexing on write.
// A shift of any size is exact, so dt does not feel the Keplerian speed. With
// `subcell_remap = "spectral"` this kernel stops after stage 1 on the rows near a
// body (`P_SPECTRAL`) and `spectral_shift` moves each of them by its whole uniform
// motion, fraction and whole cells at once; the rows beyond take PPM here.
//
// Marching: a thread owns a run of cells of rows j0 and j0 + 1 and walks along φ: it
// loads one column (rows j0−2..j0+3, seven loads for both rows: a software adapter
// pays per load instruction) per cell, finishes that column's radial update one cell
// later (it needs the right neighbour's δv), its residual stage two cells after that
// (the radial results of two neighbours on each side) and its uniform stage three
// more cells later (PPM's parabola, or WENO's reconstruction, of each face's upwind
// cell reaches two cells beyond it). Bad cells (Σ ≤ 0 or NaN) are recorded in `status`.

// Radial result of one column: Σ', the four specific quantities, δv*(j) on its left
// face, and (once both neighbours are known) the azimuthal van Leer slopes of Σ', q.
struct RCol {
    s: real,
    q: vec4<real>,
    dv: real,
    ss: real,
    qs: vec4<real>,
}

// One column after the source step around rows j0, j0 + 1: (Σ*, v_r*, δv*) of rows
// j0−2..j0+3 and v_r* of row j0+4, v_r* already 0 on the walls.
struct TFetch {
    q0: vec4<real>,
    q1: vec4<real>,
    q2: vec4<real>,
    q3: vec4<real>,
    q4: vec4<real>,
    q5: vec4<real>,
    vr6: real,
}

// Row j0 + d of column c: (Σ*, v_r* (0 on the walls), δv*).
fn star_row(b: u32, j0: i32, d: i32, c: u32) -> vec4<real> {
    let nr = i32(grid.nr);
    let row = j0 + d;
    let q = sourced[cell(b, u32(clamp(row, 0, nr - 1)), c)];
    return vec4<real>(q.x, select(real(0.0), q.y, vr_face_open(row)), q.z, real(0.0));
}

fn fetch_t(b: u32, j0: i32, c: u32) -> TFetch {
    let nr = i32(grid.nr);
    var f: TFetch;
    f.q0 = star_row(b, j0, -2, c);
    f.q1 = star_row(b, j0, -1, c);
    f.q2 = star_row(b, j0, 0, c);
    f.q3 = star_row(b, j0, 1, c);
    f.q4 = star_row(b, j0, 2, c);
    f.q5 = star_row(b, j0, 3, c);
    let row = j0 + 4;
    f.vr6 = select(real(0.0), sourced[cell(b, u32(clamp(row, 0, nr - 1)), c)].y, vr_face_open(row));
    return f;
}

// Radial profiles of rows j−2..j+2 and faces j, j+1, read once per thread.
struct RowProfiles {
    rc: vec4<real>,         // rows j−2..j+1
    rc4: real,              // row j+2
    lslope: vec3<real>,     // dℓ0/dr, rows j−1, j, j+1
    dl0: vec2<real>,        // ℓ0 jumps across faces j, j+1
    rf: vec2<real>,         // face radii j, j+1
    // This step's constants of the row (multiplied, not divided, per cell):
    dt_dr: real,            // Δt/Δr
    flux: vec2<real>,       // Δt r_f Δφ / (r_j Δr Δφ), faces j, j+1
    dt_rdphi: real,         // Δt/(r_j Δφ)
}

fn row_profiles(b: u32, j: i32) -> RowProfiles {
    let nr = i32(grid.nr);
    var k: RowProfiles;
    k.rc = vec4<real>(
        prof(b, P_RC, u32(clamp(j - 2, 0, nr - 1))),
        prof(b, P_RC, u32(clamp(j - 1, 0, nr - 1))),
        prof(b, P_RC, u32(j)),
        prof(b, P_RC, u32(clamp(j + 1, 0, nr - 1))),
    );
    k.rc4 = prof(b, P_RC, u32(clamp(j + 2, 0, nr - 1)));
    k.lslope = vec3<real>(
        prof(b, P_LSLOPE, u32(max(j - 1, 0))),
        prof(b, P_LSLOPE, u32(j)),
        prof(b, P_LSLOPE, u32(min(j + 1, nr - 1))),
    );
    let jp = u32(min(j + 1, nr - 1));
    k.dl0 = vec2<real>(prof(b, P_DL0, u32(j)), prof(b, P_DL0, jp));
    k.rf = vec2<real>(prof(b, P_RF, u32(j)), prof(b, P_RF, jp));
    let dt = step_dt();
    let dr = grid_dr();
    let dphi = grid_dphi();
    let radial = term(T_RADIAL);
    k.dt_dr = radial * dt / dr;
    k.flux = radial * k.rf * dphi * dt / (k.rc.z * dr * dphi);
    k.dt_rdphi = row_dt_rdphi(b, u32(j));
    return k;
}

// One row of a column ready for radial transport: Σ*, the four specific quantities
// q = (v_r⁻, v_r⁺, δℓ⁻, δℓ⁺) and their radial van Leer slopes (0 next to the walls:
// first order there). Built once per column for rows j0−1..j0+2 and shared by the
// thread's two rows.
struct Slab {
    s: real,
    q: vec4<real>,
    ss: real,
    qs: vec4<real>,
}

// q of one row of column c−1 (`p`): v_r* on its two faces, δℓ* = r δv* on its left
// face and on its right face (`dv_right`, δv* of column c).
fn q_of(p: vec4<real>, vr_up: real, rc: real, dv_right: real) -> vec4<real> {
    return vec4<real>(p.y, vr_up, rc * p.z, rc * dv_right);
}

fn slab(sm: real, s: real, sp: real, qm: vec4<real>, q: vec4<real>, qp: vec4<real>, row: i32) -> Slab {
    let inside = row > 0 && row < i32(grid.nr) - 1;
    var o: Slab;
    o.s = s;
    o.q = q;
    o.ss = select(real(0.0), van_leer(sm, s, sp), inside);
    o.qs = select(vec4<real>(0.0), van_leer4(qm, q, qp), inside);
    return o;
}

// What crosses a radial face in a step per unit face length and Δt/Δr: v Σ_f and
// v Σ_f q_f, upwind from the slab below (lo, v > 0) or above (hi), with ℓ0 at the face
// relative to ℓ0 of the upwind row (`l0_lo`, `l0_hi`: dℓ0/dr of the two rows). Shared by
// the two rows on either side of the face.
struct RFace {
    m: real,
    mq: vec4<real>,
    from_below: bool,
}

fn radial_face(v: real, dt_dr: real, lo: Slab, hi: Slab, l0_lo: real, l0_hi: real) -> RFace {
    let pos = v > real(0.0);
    let frac = select(-real(0.5) * (real(1.0) + v * dt_dr), real(0.5) * (real(1.0) - v * dt_dr), pos);
    let sf = select(hi.s + frac * hi.ss, lo.s + frac * lo.ss, pos);
    let qf = select(hi.q + frac * hi.qs, lo.q + frac * lo.qs, vec4<bool>(pos));
    let l0 = frac * grid_dr() * select(l0_hi, l0_lo, pos);
    var f: RFace;
    f.m = v * sf;
    f.mq = f.m * (qf + vec4<real>(real(0.0), real(0.0), l0, l0));
    f.from_below = pos;
    return f;
}

// Radial transport of cell j: what its inner face (`fin`) brings and its outer face
// (`fout`) takes, each scaled by the face's area over the cell's; only the residual
// δℓ is stored, so ℓ0 carried from the row below loses the jump ℓ0(r_j) − ℓ0(r_{j−1})
// and from the row above gains the next one. The walls carry nothing. `dv` is δv* on
// the cell's left face, carried on to the azimuthal step.
fn radial_row(k: RowProfiles, j: i32, mid: Slab, fin: RFace, fout: RFace, dv: real) -> RCol {
    let nr = i32(grid.nr);
    var m = mid.s;
    var mq = mid.q * mid.s;
    if (j > 0) {
        let jump = select(real(0.0), -k.dl0.x, fin.from_below);
        m += k.flux.x * fin.m;
        mq += k.flux.x * (fin.mq + fin.m * vec4<real>(real(0.0), real(0.0), jump, jump));
    }
    if (j + 1 < nr) {
        let jump = select(k.dl0.y, real(0.0), fout.from_below);
        m -= k.flux.y * fout.m;
        mq -= k.flux.y * (fout.mq + fout.m * vec4<real>(real(0.0), real(0.0), jump, jump));
    }
    var out: RCol;
    out.s = m;
    out.q = mq * (real(1.0) / m);
    out.dv = dv;
    return out;
}

// Mass and mass × q per unit cell area: what crosses a face in a step, what a cell
// holds after the residual stage (Σ, Σq), or stage 2's slope, interface value or
// mean of those.
struct MassQ {
    m: real,
    mq: vec4<real>,
}

// Stage 1: the face between columns l and r, δv* on it (r.dv) less the row's uniform
// part (`vres`): van Leer's upwind value of Σ and q times the Courant number.
fn residual_face(l: RCol, r: RCol, vres: real, dt_rdphi: real) -> MassQ {
    let cour = (r.dv + vres) * dt_rdphi;
    let pos = cour > real(0.0);
    let frac = select(-real(0.5) * (real(1.0) + cour), real(0.5) * (real(1.0) - cour), pos);
    let sf = select(r.s + frac * r.ss, l.s + frac * l.ss, pos);
    let qf = select(r.q + frac * r.qs, l.q + frac * l.qs, vec4<bool>(pos));
    var f: MassQ;
    f.m = cour * sf;
    f.mq = f.m * qf;
    return f;
}

// The row-uniform part of row j's azimuthal motion in this step.
struct RowMotion {
    spectral: bool,         // moved by `spectral_shift`: this kernel leaves the uniform part
    shift: i32,             // whole cells, brought into [0, nφ)
    cells: real,            // the whole motion in cells, n + c (the multirate step's `motion`)
    vres: real,             // added to δv* on a face: its residual over the grid
    c: real,                // the fraction of a cell moved by the uniform stage, |c| ≤ 1/2
    ppm: vec2<real>,        // c's weights in `ppm_mean`
    weno: WenoRow,          // c's weights in `weno_mean`
}

fn row_motion(b: u32, j: i32, k: RowProfiles) -> RowMotion {
    let v0 = prof(b, P_VROW0, u32(j));
    let u = row_speed(b, u32(j));
    let nt = u * k.dt_rdphi;
    let n = floor(nt + real(0.5));
    var m: RowMotion;
    // The spectral remap moves the whole uniform part of its rows in its own kernel.
    m.spectral = SUBCELL_REMAP == REMAP_SPECTRAL && prof(b, P_SPECTRAL, u32(j)) > real(0.5);
    m.shift = select(i32(whole_cells(n)), 0, m.spectral);
    m.vres = v0 - u;
    m.c = nt - n;
    m.cells = n + m.c;
    m.ppm = ppm_weights(m.c);
    m.weno = weno_row(m.c);
    return m;
}

// Stage 2 with `subcell_remap = "ppm"`: `ppm_slope`, `ppm_face` and `ppm_mean` in
// common.wgsl (the spectral shift falls back to them).

// Stage 2 with `subcell_remap = "weno"`: a semi-Lagrangian WENO remap (Qiu & Christlieb
// 2010) of a row-uniform fraction c: what crosses a face is the mean over the fraction
// |c| of the upwind cell at that face of a fifth-order reconstruction from the cell and
// two neighbours on each side, blended from the three quadratics through three of those
// five cells with WENO-Z weights (Borges et al. 2008). A fraction of a cell carried n
// times is then nearly the same as n·c carried once: the remap's error per cell moved
// hardly depends on c, hence on dt (PPM's, at 10 cells per wavelength, loses 38–43% of
// a wave over 50 cells, more at smaller c; this, 5%). A pure remap: Σ and the momenta
// Σq are each reconstructed (the weights are of degree 0 in the values, so a uniform q
// stays uniform); one copy of each formula for the scalar, one for vec4.
//
// v = (v₋₂, v₋₁, v₀, v₁, v₂): the upwind cell v₀ and its neighbours, numbered from the
// face inwards. `WenoRow` holds the row's linear weights γ_k(|c|), which make the
// blend fifth order for that fraction, and the fraction's moments of a quadratic.
struct WenoRow {
    g: vec3<real>,          // γ_k = ((1+y)(2+y)/20, (3−y)(2+y)/10, (2−y)(3−y)/20), y = |c|
    p: vec2<real>,          // mean over the fraction of ξ and ξ² − 1/12 (ξ ∈ [−½, ½])
}

fn weno_row(c: real) -> WenoRow {
    let y = abs(c);
    var wr: WenoRow;
    wr.g = vec3<real>((real(1.0) + y) * (real(2.0) + y) * real(0.05),
        (real(3.0) - y) * (real(2.0) + y) * real(0.1),
        (real(2.0) - y) * (real(3.0) - y) * real(0.05));
    wr.p = vec2<real>(real(0.5) * (real(1.0) - y), real(1.0 / 6.0) - y * (real(0.5) - y * real(1.0 / 3.0)));
    return wr;
}

// generic<T>
fn weno_mean$(vm2: T, vm1: T, v0: T, v1: T, v2: T, wr: WenoRow) -> T {
    // Each quadratic as v₀ + b ξ + d (ξ² − 1/12) on the upwind cell.
    let b0 = real(0.5) * (vm2 - real(4.0) * vm1 + real(3.0) * v0);
    let d0 = real(0.5) * (vm2 - real(2.0) * vm1 + v0);
    let b1 = real(0.5) * (v1 - vm1);
    let d1 = real(0.5) * (v1 - real(2.0) * v0 + vm1);
    let b2 = real(0.5) * (real(4.0) * v1 - real(3.0) * v0 - v2);
    let d2 = real(0.5) * (v0 - real(2.0) * v1 + v2);
    // Jiang & Shu's smoothness indicators, β = b² + 13/3 d², and WENO-Z's weights.
    let be0 = b0 * b0 + real(13.0 / 3.0) * d0 * d0;
    let be1 = b1 * b1 + real(13.0 / 3.0) * d1 * d1;
    let be2 = b2 * b2 + real(13.0 / 3.0) * d2 * d2;
    let tau = abs(be0 - be2);
    let eps = T(real(WENO_EPS));
    let a0 = wr.g.x * (T(1.0) + tau / (be0 + eps));
    let a1 = wr.g.y * (T(1.0) + tau / (be1 + eps));
    let a2 = wr.g.z * (T(1.0) + tau / (be2 + eps));
    let bb = a0 * b0 + a1 * b1 + a2 * b2;
    let dd = a0 * d0 + a1 * d1 + a2 * d2;
    return v0 + (bb * wr.p.x + dd * wr.p.y) / (a0 + a1 + a2);
}
// end generic<T>

// Stage 2's flux through the face between e2 and e3 of the window e0..e5 (stage-1
// results of six neighbouring columns): c times the upwind mean, from e2 and its
// neighbours for c > 0, from e3 and its neighbours, numbered the other way, for c < 0.
fn uniform_face(e0: MassQ, e1: MassQ, e2: MassQ, e3: MassQ, e4: MassQ, e5: MassQ, c: real,
                wr: WenoRow) -> MassQ {
    var f: MassQ;
    if (c > real(0.0)) {
        f.m = weno_mean(e0.m, e1.m, e2.m, e3.m, e4.m, wr);
        f.mq = weno_mean4(e0.mq, e1.mq, e2.mq, e3.mq, e4.mq, wr);
    } else {
        f.m = weno_mean(e5.m, e4.m, e3.m, e2.m, e1.m, wr);
        f.mq = weno_mean4(e5.mq, e4.mq, e3.mq, e2.mq, e1.mq, wr);
    }
    f.m *= c;
    f.mq *= c;
    return f;
}

// What one row's march carries: the radial results of columns c−5..c−1; stage 1's
// flux through the left face of column c−3; the stage-1 results of columns c−8..c−3;
// PPM's slope of column c−5, its interface value on the left face of column c−5 and
// its upwind mean of column c−6; and stage 2's flux through the left face of column
// c−6.
struct RowMarch {
    w0: RCol,
    w1: RCol,
    w2: RCol,
    w3: RCol,
    w4: RCol,
    f_res: MassQ,
    e0: MassQ,
    e1: MassQ,
    e2: MassQ,
    e3: MassQ,
    e4: MassQ,
    e5: MassQ,
    d_prev: MassQ,
    a_prev: MassQ,
    u_prev: MassQ,
    f_left: MassQ,
}

// One column step of row j: the radial result of column c − 1 joins the window; stage
// 1 on column x = c − 3; stage 2's flux through the right face of m = x − 3; and, if m
// is in the run [i0, i1), m's update and write, shifted by whole cells (stage 3, if
// `write`).
fn transport_row(st: ptr<function, RowMarch>, rk: RowProfiles, mo: RowMotion, radial: RCol, b: u32, j: i32, c: i32,
                 i0: i32, i1: i32, write: bool) {
    (*st).w0 = (*st).w1;
    (*st).w1 = (*st).w2;
    (*st).w2 = (*st).w3;
    (*st).w3 = (*st).w4;
    (*st).w4 = radial;
    // w3 now has both neighbours: its azimuthal slopes, computed once per column
    (*st).w3.ss = van_leer((*st).w2.s, (*st).w3.s, (*st).w4.s);
    (*st).w3.qs = van_leer4((*st).w2.q, (*st).w3.q, (*st).w4.q);
    // Stage 1 on column x (w2): its left face's flux is the previous column's right.
    let w2 = (*st).w2;
    let fl = (*st).f_res;
    let fr = residual_face(w2, (*st).w3, mo.vres, rk.dt_rdphi);
    (*st).f_res = fr;
    var e: MassQ;
    e.m = w2.s + fl.m - fr.m;
    e.mq = w2.q * w2.s + fl.mq - fr.mq;
    (*st).e0 = (*st).e1;
    (*st).e1 = (*st).e2;
    (*st).e2 = (*st).e3;
    (*st).e3 = (*st).e4;
    (*st).e4 = (*st).e5;
    (*st).e5 = e;
    // Stage 2: the flux through the face between m = x − 3 (e2) and x − 2 (e3).
    var fu: MassQ;
    if (mo.spectral) {
        fu.m = real(0.0);
        fu.mq = vec4<real>(real(0.0));
    } else if (SUBCELL_REMAP == REMAP_WENO) {
        fu = uniform_face((*st).e0, (*st).e1, (*st).e2, (*st).e3, (*st).e4, e, mo.c, mo.weno);
    } else {
        // PPM (also the rows `spectral_shift` leaves): slope of x − 1, interface value
        // between x − 2 and x − 1, the parabola of x − 2, and the flux from upwind.
        let e3 = (*st).e3;
        let e4 = (*st).e4;
        var d: MassQ;
        d.m = ppm_slope(e3.m, e4.m, e.m);
        d.mq = ppm_slope4(e3.mq, e4.mq, e.mq);
        var a: MassQ;
        a.m = ppm_face(e3.m, e4.m, (*st).d_prev.m, d.m);
        a.mq = ppm_face4(e3.mq, e4.mq, (*st).d_prev.mq, d.mq);
        var u: MassQ;
        u.m = ppm_mean(e3.m, (*st).a_prev.m, a.m, mo.ppm);
        u.mq = ppm_mean4(e3.mq, (*st).a_prev.mq, a.mq, mo.ppm);
        let pos = mo.c > real(0.0);
        fu.m = mo.c * select(u.m, (*st).u_prev.m, pos);
        fu.mq = mo.c * select(u.mq, (*st).u_prev.mq, vec4<bool>(pos));
        (*st).u_prev = u;
        (*st).a_prev = a;
        (*st).d_prev = d;
    }
    let m = c - 6;
    if (write && m >= i0 && m < i1) {
        let em = (*st).e2;
        let ma = em.m - fu.m + (*st).f_left.m;
        let mqa = em.mq - fu.mq + (*st).f_left.mq;
        let dest = cell(b, u32(j), wrap(m + mo.shift));
        if ((grid.flags & GRID_MULTIRATE) != 0u) {
            // the row at its step's start, for the finer levels' ghost rows
            before[dest] = cons[dest];
            before_l[dest] = cons_l[dest];
        }
        cons[dest] = vec4<real>(ma, mqa.x, mqa.y, mqa.z);
        cons_l[dest] = mqa.w;
        check_cell(ma, b, u32(j), u32(m));
    }
    (*st).f_left = fu;
}

// The multirate step's register of band face jf (between rows jf − 1 and jf) at
// column `col`: what crossed it in this step, v Σ_f Δt r_f per unit Δφ and that times
// each carried quantity, ℓ from ℓ0 of row jf − 1 (the same on both sides of the face),
// as `reference::transport`'s `Crossed`. In the step of the face's coarse side it
// replaces the coarse half and clears the fine half; in a step of its fine side it is
// added to the fine half.
fn band_face(b: u32, jf: i32, f: RFace, rf: real, dl0: real, col: u32) {
    if (jf <= 0 || jf >= i32(grid.nr)) {
        return;
    }
    let slot = face_slot(u32(jf));
    if (slot == NO_SLOT) {
        return;
    }
    let lo = row_level(u32(jf) - 1u);
    let hi = row_level(u32(jf));
    let a = term(T_RADIAL) * step_dt() * rf;
    // ℓ0 at the face is relative to the upwind row's: from above, add ℓ0(r_jf) − ℓ0(r_jf−1)
    let jump = select(dl0, real(0.0), f.from_below);
    let x = a * vec4<real>(f.m, f.mq.x, f.mq.y, f.mq.z + f.m * jump);
    let y = vec4<real>(a * (f.mq.w + f.m * jump), real(0.0), real(0.0), real(0.0));
    let at = register_at(b, slot, 0u, col);
    let np = grid.nphi;
    if (max(lo, hi) == step.level) {
        crossed[at] = x;
        // .y is the viscous stress's, registered by this step's `source`
        crossed[at + np] = vec4<real>(y.x, crossed[at + np].y, real(0.0), real(0.0));
        crossed[at + 2u * np] = vec4<real>(0.0);
        crossed[at + 3u * np] = vec4<real>(0.0);
    } else if (min(lo, hi) == step.level) {
        crossed[at + 2u * np] += x;
        crossed[at + 3u * np] += y;
    }
}

@compute @workgroup_size(WG)
fn transport(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!run_valid(gid, step.transport_lo, step.transport_hi)) {
        return;
    }
    let me = run_of(gid, step.transport_lo);
    let b = me.b;
    let j0 = i32(me.j);
    let i0 = i32(me.i0);
    let i1 = i32(me.i1);
    let has1 = me.has1;
    let j1 = i32(me.j1);
    let rk0 = row_profiles(b, j0);
    let rk1 = row_profiles(b, j1);
    let mo0 = row_motion(b, j0, rk0);
    let mo1 = row_motion(b, j1, rk1);
    // The rows this step advances (both at single rate); in the multirate step each
    // keeps its motion for its ghost rows and its refluxing.
    let write0 = steps_row(u32(j0));
    let write1 = has1 && steps_row(u32(j1));
    let multirate = (grid.flags & GRID_MULTIRATE) != 0u;
    if (multirate && me.run == 0u) {
        if (write0) {
            motion[b * grid.nr + u32(j0)] = mo0.cells;
        }
        if (write1) {
            motion[b * grid.nr + u32(j1)] = mo1.cells;
        }
    }

    // Radii of rows j0−2..j0+3.
    let rc0 = rk0.rc.x;
    let rc1 = rk0.rc.y;
    let rc2 = rk0.rc.z;
    let rc3 = rk0.rc.w;
    let rc4 = rk0.rc4;
    let rc5 = rk1.rc4;
    // The first column written, i0, needs the residual stage of i0−3..i0+3, hence the
    // radial results from i0−5.
    var pf = fetch_t(b, j0, wrap(i0 - 5));
    var st0: RowMarch;
    var st1: RowMarch;
    for (var c = i0 - 4; c <= i1 + 5; c++) {
        let f = fetch_t(b, j0, wrap(c));
        // Radial step of column c − 1 (`pf`), which needs δv* of column c on its right.
        let q0 = q_of(pf.q0, pf.q1.y, rc0, f.q0.z);
        let q1 = q_of(pf.q1, pf.q2.y, rc1, f.q1.z);
        let q2 = q_of(pf.q2, pf.q3.y, rc2, f.q2.z);
        let q3 = q_of(pf.q3, pf.q4.y, rc3, f.q3.z);
        let q4 = q_of(pf.q4, pf.q5.y, rc4, f.q4.z);
        let q5 = q_of(pf.q5, pf.vr6, rc5, f.q5.z);
        let s1 = slab(pf.q0.x, pf.q1.x, pf.q2.x, q0, q1, q2, j0 - 1);
        let s2 = slab(pf.q1.x, pf.q2.x, pf.q3.x, q1, q2, q3, j0);
        let s3 = slab(pf.q2.x, pf.q3.x, pf.q4.x, q2, q3, q4, j0 + 1);
        let s4 = slab(pf.q3.x, pf.q4.x, pf.q5.x, q3, q4, q5, j0 + 2);
        // Faces j0, j0 + 1 (shared by both rows) and j0 + 2.
        let fa = radial_face(pf.q2.y, rk0.dt_dr, s1, s2, rk0.lslope.x, rk0.lslope.y);
        let fb = radial_face(pf.q3.y, rk0.dt_dr, s2, s3, rk0.lslope.y, rk0.lslope.z);
        let fc = radial_face(pf.q4.y, rk0.dt_dr, s3, s4, rk1.lslope.y, rk1.lslope.z);
        let r0 = radial_row(rk0, j0, s2, fa, fb, pf.q2.z);
        let r1 = radial_row(rk1, j0 + 1, s3, fb, fc, pf.q3.z);
        if (multirate && c - 1 >= i0 && c - 1 < i1) {
            band_face(b, j0, fa, rk0.rf.x, rk0.dl0.x, wrap(c - 1));
            band_face(b, j0 + 1, fb, rk0.rf.y, rk0.dl0.y, wrap(c - 1));
        }
        pf = f;
        transport_row(&st0, rk0, mo0, r0, b, j0, c, i0, i1, write0);
        transport_row(&st1, rk1, mo1, r1, b, j1, c, i0, i1, write1);
    }
}
