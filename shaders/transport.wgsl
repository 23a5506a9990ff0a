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
// Orbital advection (Masset 2000): row j moves by n_j = round(v_φ0 dt / (r Δφ)) whole
// cells, a pure re-indexing done on write; the rest, w = δv + (v_φ0 − n_j rΔφ/dt),
// is transported with van Leer (|w dt/(rΔφ)| ≤ 1/2 + the CFL residual term < 1), so
// a shift of any size is exact and dt does not feel the Keplerian speed.
//
// Marching: a thread owns a run of cells of row j and walks along φ: it loads one
// column (rows j−2..j+2) per cell, finishes that column's radial update one cell
// later (it needs the right neighbour's δv), and the azimuthal update two cells
// after that (it needs the radial results of two neighbours on each side). Bad
// cells (Σ ≤ 0 or NaN) are recorded in `status`.

// Rows j−2..j+2 of one column after the source step.
struct TCol {
    s: vec4<real>,      // Σ*, rows j−2..j+1
    s4: real,           //     row j+2
    vr: vec4<real>,     // v_r* on the inner faces of rows j−2..j+1 (0 on walls)
    vr4: vec2<real>,    //     rows j+2, j+3
    dv: vec4<real>,     // δv* on the left face, rows j−2..j+1
    dv4: real,          //     row j+2
}

// Radial result of one column: Σ', the four specific quantities, δv*(j) on its left
// face, and (once both neighbours are known) the azimuthal van Leer slopes of Σ', q.
struct RCol {
    s: real,
    q: vec4<real>,
    w: real,
    ss: real,
    qs: vec4<real>,
}

// One vec4 load per row (Σ*, v_r*, δv*), and v_r* alone for row j+3.
fn load_tcol(b: u32, j: i32, c: u32) -> TCol {
    let nr = i32(grid.nr);
    var t: TCol;
    for (var d = 0; d < 5; d++) {
        let row = j + d - 2;
        let q = star[cell(b, u32(clamp(row, 0, nr - 1)), c)];
        let v = select(real(0.0), q.y, row > 0 && row < nr);
        if (d < 4) {
            t.s[d] = q.x;
            t.vr[d] = v;
            t.dv[d] = q.z;
        } else {
            t.s4 = q.x;
            t.vr4.x = v;
            t.dv4 = q.z;
        }
    }
    let row = j + 3;
    t.vr4.y = select(real(0.0), star[cell(b, u32(clamp(row, 0, nr - 1)), c)].y, row < nr);
    return t;
}

// Radial profiles of rows j−2..j+2 and faces j, j+1, read once per thread.
struct RowT {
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

fn row_t(b: u32, j: i32) -> RowT {
    let nr = i32(grid.nr);
    var k: RowT;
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
    k.dt_dr = dt / dr;
    k.flux = k.rf * dphi * dt / (k.rc.z * dr * dphi);
    k.dt_rdphi = dt / (k.rc.z * dphi);
    return k;
}

fn van_leer4(qm: vec4<real>, q0: vec4<real>, qp: vec4<real>) -> vec4<real> {
    let a = q0 - qm;
    let b = qp - q0;
    let ab = a * b;
    return select(vec4<real>(0.0), real(2.0) * ab / (a + b), ab > vec4<real>(0.0));
}

// Radial transport of cell (j, column of `t`): fluxes through its inner face (j)
// and outer face (j+1); `dvr` is δv* of the right neighbour column, rows j−2..j+2.
fn radial_update(k: RowT, j: i32, t: TCol, dvr: vec4<real>, dvr4: real) -> RCol {
    let nr = i32(grid.nr);
    let dr = grid_dr();
    let rc0 = k.rc.x;
    let rc1 = k.rc.y;
    let rc2 = k.rc.z;
    let rc3 = k.rc.w;
    let rc4 = k.rc4;
    let q0 = vec4<real>(t.vr.x, t.vr.y, rc0 * t.dv.x, rc0 * dvr.x);
    let q1 = vec4<real>(t.vr.y, t.vr.z, rc1 * t.dv.y, rc1 * dvr.y);
    let q2 = vec4<real>(t.vr.z, t.vr.w, rc2 * t.dv.z, rc2 * dvr.z);
    let q3 = vec4<real>(t.vr.w, t.vr4.x, rc3 * t.dv.w, rc3 * dvr.w);
    let q4 = vec4<real>(t.vr4.x, t.vr4.y, rc4 * t.dv4, rc4 * dvr4);
    // slopes of rows j−1, j, j+1; first order in the rows next to the walls
    let in1 = j - 1 > 0 && j - 1 < nr - 1;
    let in2 = j > 0 && j < nr - 1;
    let in3 = j + 1 > 0 && j + 1 < nr - 1;
    let ss1 = select(real(0.0), van_leer(t.s.x, t.s.y, t.s.z), in1);
    let ss2 = select(real(0.0), van_leer(t.s.y, t.s.z, t.s.w), in2);
    let ss3 = select(real(0.0), van_leer(t.s.z, t.s.w, t.s4), in3);
    let qs1 = select(vec4<real>(0.0), van_leer4(q0, q1, q2), in1);
    let qs2 = select(vec4<real>(0.0), van_leer4(q1, q2, q3), in2);
    let qs3 = select(vec4<real>(0.0), van_leer4(q2, q3, q4), in3);
    let lsl1 = k.lslope.x;
    let lsl2 = k.lslope.y;
    let lsl3 = k.lslope.z;
    var m = t.s.z;
    var mq = q2 * t.s.z;
    // inner face j: upwind row j−1 (v > 0) or j; the wall (j = 0) carries nothing
    if (j > 0) {
        let v = t.vr.z;
        let pos = v > real(0.0);
        let frac = select(-real(0.5) * (real(1.0) + v * k.dt_dr), real(0.5) * (real(1.0) - v * k.dt_dr), pos);
        let sf = select(t.s.z + frac * ss2, t.s.y + frac * ss1, pos);
        var qf = select(q2 + frac * qs2, q1 + frac * qs1, vec4<bool>(pos));
        // ℓ0 at the face relative to ℓ0 of this row: only the residual is stored.
        let l0 = select(frac * dr * lsl2, frac * dr * lsl1 - k.dl0.x, pos);
        qf.z += l0;
        qf.w += l0;
        let flux = v * sf * k.flux.x;
        m += flux;
        mq += flux * qf;
    }
    // outer face j+1: upwind row j (v > 0) or j+1
    if (j + 1 < nr) {
        let v = t.vr.w;
        let pos = v > real(0.0);
        let frac = select(-real(0.5) * (real(1.0) + v * k.dt_dr), real(0.5) * (real(1.0) - v * k.dt_dr), pos);
        let sf = select(t.s.w + frac * ss3, t.s.z + frac * ss2, pos);
        var qf = select(q3 + frac * qs3, q2 + frac * qs2, vec4<bool>(pos));
        let l0 = select(frac * dr * lsl3 + k.dl0.y, frac * dr * lsl2, pos);
        qf.z += l0;
        qf.w += l0;
        let flux = v * sf * k.flux.y;
        m -= flux;
        mq -= flux * qf;
    }
    var out: RCol;
    out.s = m;
    out.q = mq * (real(1.0) / m);
    out.w = t.dv.z;
    return out;
}

@compute @workgroup_size(WG_SIZE)
fn transport(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!run_valid(gid, 1u)) {
        return;
    }
    let me = run_of(gid, 1u);
    let b = me.b;
    let ju = me.j;
    let j = i32(ju);
    let i0 = i32(me.i0);
    let i1 = i32(me.i1);
    let n = i32(grid.nphi);
    // The whole-cell shift, brought into [0, nφ) once: it may be any size.
    let shift = ((i32(aux[2u * (b * grid.nr + ju)]) % n) + n) % n;
    let wfrac = real(aux[2u * (b * grid.nr + ju) + 1u]);
    let rk = row_t(b, j);

    var prev = load_tcol(b, j, wrap(i0 - 2));
    var w0: RCol;
    var w1: RCol;
    var w2: RCol;
    var w3: RCol;
    var w4: RCol;
    for (var c = i0 - 1; c <= i1 + 2; c++) {
        let col = load_tcol(b, j, wrap(c));
        // radial result of column c − 1 joins the window (columns c−5..c−1)
        w0 = w1;
        w1 = w2;
        w2 = w3;
        w3 = w4;
        w4 = radial_update(rk, j, prev, col.dv, col.dv4);
        // w3 now has both neighbours: its azimuthal slopes, computed once per column
        w3.ss = van_leer(w2.s, w3.s, w4.s);
        w3.qs = van_leer4(w2.q, w3.q, w4.q);
        prev = col;
        let x = c - 3;
        if (x >= i0 && x < i1) {
            // ---- azimuthal update of column x (= w2), then the whole-cell shift on write
            var ma = w2.s;
            var mqa = w2.q * ma;
            // left face: between w1 and w2
            {
                let cour = (w2.w + wfrac) * rk.dt_rdphi;
                let pos = cour > real(0.0);
                let frac = select(-real(0.5) * (real(1.0) + cour), real(0.5) * (real(1.0) - cour), pos);
                let sf = select(w2.s + frac * w2.ss, w1.s + frac * w1.ss, pos);
                let qf = select(w2.q + frac * w2.qs, w1.q + frac * w1.qs, vec4<bool>(pos));
                let flux = cour * sf;
                ma += flux;
                mqa += flux * qf;
            }
            // right face: between w2 and w3
            {
                let cour = (w3.w + wfrac) * rk.dt_rdphi;
                let pos = cour > real(0.0);
                let frac = select(-real(0.5) * (real(1.0) + cour), real(0.5) * (real(1.0) - cour), pos);
                let sf = select(w3.s + frac * w3.ss, w2.s + frac * w2.ss, pos);
                let qf = select(w3.q + frac * w3.qs, w2.q + frac * w2.qs, vec4<bool>(pos));
                let flux = cour * sf;
                ma -= flux;
                mqa -= flux * qf;
            }
            let dest = cell(b, ju, wrap(x + shift));
            cons[dest] = vec4<real>(ma, mqa.x, mqa.y, mqa.z);
            cons_l[dest] = mqa.w;
            let bits = bitcast<u32>(f32(ma));
            if (!(ma > real(0.0)) || (bits & 0x7f800000u) == 0x7f800000u) {
                // atomicMax of the complement = the first step, then the first cell (cleared to 0).
                atomicMax(&status[0], 0xffffffffu - step.slot);
                atomicMax(&status[1u + grid.nmem + step.slot],
                    0xffffffffu - ((b * grid.nr + ju) * grid.nphi + u32(x)));
            }
        }
    }
}
