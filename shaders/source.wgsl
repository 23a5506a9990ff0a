// source.wgsl — the source step: every force on the gas, one kernel.
//
// From the transported momenta at the start of the step it forms the face
// velocities (FARGO3D's mass-weighted mean of the two cells sharing a face,
// Benítez-Llambay & Masset 2016 §3.4), then the new velocities from
//   pressure      −∇(c_s² Σ)/Σ                      (locally isothermal)
//   gravity       star (in the host's background term), planets' softened potential
//                 (finite differences of Φ at cell centres, as FARGO3D), indirect term
//   curvature     v̄_φ²/r on v_r (angular momentum transport carries the rest)
//   viscosity     the full stress tensor, ν = α c_s H or constant (FARGO3D visctensor_cyl)
//   artificial    von Neumann–Richtmyer, q = C² Σ (Δv)² on compressive zones
// and relaxes Σ, v_r, δv in the wave-killing zones (de Val-Borro et al. 2006).
// All terms use the velocities at the start of the step (unsplit), so the source
// step is one pass. Folded in: the disc's pull on every planet and passive particle
// (torque and power per unit body mass), summed along the thread's run of cells in
// index order, so the bits never depend on scheduling; and the CFL measure.
//
// Marching: a thread owns a run of SEG cells of one row and walks along φ, keeping
// the columns it still needs (rows j−1, j, j+1) in registers, so every value is read
// once and no thread waits for another (no barriers: a software adapter pays dearly
// for them). Walls at r_min, r_max reflect (v_r = 0); ghost rows carry Σ as the
// initial power law (fargo) or a copy (closed), and the initial rotation (δv = 0).

// One column (φ index c) around row j: rows j−1, j, j+1 in x, y, z.
struct Col {
    s: vec3<real>,      // Σ
    vr: vec3<real>,     // v_r on the inner faces of the three rows
    dv: vec3<real>,     // δv on the column's left face
    lp: vec3<real>,     // Σ δℓ⁺, for the next column's δv
    k: vec2<real>,      // τ_rφ at the left corners of faces j and j+1
}

// What the row's thread needs of the radial profiles, read once: rows j−1, j, j+1
// (x, y, z) and faces j, j+1.
struct RowC {
    rc: vec3<real>,         // cell-centre radii (ghost rows extrapolated)
    nu_c: vec2<real>,       // ν at the centres of rows j−1, j
    rf: vec2<real>,         // radii of faces j, j+1
    nu_f: vec2<real>,       // ν at faces j, j+1
    shear0: vec2<real>,     // r ∂(v_φ0/r)/∂r at faces j, j+1
    ghost: vec2<real>,      // Σ ghost ratios inside, outside
    // Reciprocals, so that the per-cell work multiplies instead of dividing:
    inv_rc: vec3<real>,     // 1/r of rows j−1, j, j+1
    inv_rfdphi: vec2<real>, // 1/(r_f Δφ) of faces j, j+1
    inv_dr: real,
    inv_dphi: real,
}

fn row_consts(b: u32, j: i32) -> RowC {
    var k: RowC;
    k.rc = vec3<real>(rc_of(b, j - 1), rc_of(b, j), rc_of(b, j + 1));
    k.nu_c = vec2<real>(prof(b, P_NUC, u32(max(j - 1, 0))), prof(b, P_NUC, u32(j)));
    let dr = grid_dr();
    let last = grid.nr - 1u;
    k.rf.x = prof(b, P_RF, u32(j));
    k.nu_f.x = prof(b, P_NUF, u32(j));
    k.shear0.x = prof(b, P_SHEAR0, u32(j));
    if (j + 1 >= i32(grid.nr)) {
        k.rf.y = prof(b, P_RC, last) + real(0.5) * dr;
        k.nu_f.y = prof(b, P_MISC, 4u);
        k.shear0.y = prof(b, P_MISC, 3u);
    } else {
        k.rf.y = prof(b, P_RF, u32(j + 1));
        k.nu_f.y = prof(b, P_NUF, u32(j + 1));
        k.shear0.y = prof(b, P_SHEAR0, u32(j + 1));
    }
    k.ghost = vec2<real>(prof(b, P_MISC, 0u), prof(b, P_MISC, 1u));
    k.inv_rc = real(1.0) / k.rc;
    k.inv_rfdphi = real(1.0) / (k.rf * grid_dphi());
    k.inv_dr = real(1.0) / dr;
    k.inv_dphi = real(1.0) / grid_dphi();
    return k;
}

fn rc_of(b: u32, j: i32) -> real {
    let n = i32(grid.nr);
    if (j < 0) {
        return prof(b, P_RC, 0u) + real(f32(j)) * grid_dr();
    }
    if (j >= n) {
        return prof(b, P_RC, grid.nr - 1u) + real(f32(j - n + 1)) * grid_dr();
    }
    return prof(b, P_RC, u32(j));
}

// Row j + d of column c, clamped to the grid (the caller masks rows outside).
fn cons_at(b: u32, j: i32, d: i32, c: u32) -> u32 {
    return cell(b, u32(clamp(j + d, 0, i32(grid.nr) - 1)), c);
}

// Σ and Σ δℓ⁺ of rows j−1, j, j+1 in column c (ghost rows: Σ extrapolated, δℓ = 0).
fn load_partial(b: u32, j: i32, c: u32, k: RowC) -> Col {
    let nr = i32(grid.nr);
    var col: Col;
    let below = j >= 1;
    let above = j + 1 < nr;
    let s0 = cons[cons_at(b, j, 0, c)].x;
    col.s = vec3<real>(
        select(s0 * k.ghost.x, cons[cons_at(b, j, -1, c)].x, below),
        s0,
        select(s0 * k.ghost.y, cons[cons_at(b, j, 1, c)].x, above),
    );
    col.lp = vec3<real>(
        select(real(0.0), cons_l[cons_at(b, j, -1, c)], below),
        cons_l[cons_at(b, j, 0, c)],
        select(real(0.0), cons_l[cons_at(b, j, 1, c)], above),
    );
    return col;
}

// Column c with its face velocities; `prev` is column c−1 (its Σ, Σ δℓ⁺ and v_r).
fn load_col(b: u32, j: i32, c: u32, prev: Col, k: RowC) -> Col {
    let nr = i32(grid.nr);
    let below = j >= 1;
    let above = j + 1 < nr;
    // Four vec4 and three scalar loads: rows j−2..j+1 of (Σ, Σv_r⁻, Σv_r⁺, Σδℓ⁻),
    // rows j−1..j+1 of Σδℓ⁺.
    let q2 = cons[cons_at(b, j, -2, c)];
    let q1 = cons[cons_at(b, j, -1, c)];
    let q0 = cons[cons_at(b, j, 0, c)];
    let q3 = cons[cons_at(b, j, 1, c)];
    var col: Col;
    col.s = vec3<real>(select(q0.x * k.ghost.x, q1.x, below), q0.x, select(q0.x * k.ghost.y, q3.x, above));
    col.lp = vec3<real>(
        select(real(0.0), cons_l[cons_at(b, j, -1, c)], below),
        cons_l[cons_at(b, j, 0, c)],
        select(real(0.0), cons_l[cons_at(b, j, 1, c)], above),
    );
    // v_r on faces j−1, j, j+1: (Σv_r⁺ below + Σv_r⁻ above)/(Σ below + Σ above); walls 0.
    col.vr = vec3<real>(
        select(real(0.0), (q2.z + q1.y) / (q2.x + col.s.x), j - 1 >= 1),
        select(real(0.0), (q1.z + q0.y) / (col.s.x + col.s.y), below),
        select(real(0.0), (q0.z + q3.y) / (col.s.y + col.s.z), above),
    );
    // δv on the left face: (Σδℓ⁺ of c−1 + Σδℓ⁻ of c)/(r (Σ of c−1 + Σ of c)); ghost rows 0.
    let lm = vec3<real>(select(real(0.0), q1.w, below), q0.w, select(real(0.0), q3.w, above));
    let real_row = vec3<real>(select(real(0.0), real(1.0), below), real(1.0), select(real(0.0), real(1.0), above));
    col.dv = real_row * (prev.lp + lm) / (k.rc * (prev.s + col.s));
    // τ_rφ at the corners on this column's left edge (faces j and j+1).
    col.k = vec2<real>(
        corner_stress(k, 0u, col.s.y + col.s.x + prev.s.y + prev.s.x, col.dv.y, col.dv.x, col.vr.y, prev.vr.y),
        corner_stress(k, 1u, col.s.z + col.s.y + prev.s.z + prev.s.y, col.dv.z, col.dv.y, col.vr.z, prev.vr.z),
    );
    return col;
}

// At the centre of row j + d (d = 0: row j−1, d = 1: row j): (τ_rr, τ_φφ, q_r, q_φ) —
// viscous stresses and the von Neumann–Richtmyer pressures — from the face
// velocities around the cell.
fn centre_stress(k: RowC, d: u32, s: real, vin: real, vout: real, dvi: real, dvo: real) -> vec4<real> {
    let dr = grid_dr();
    let rc = k.rc[d];
    let inv_rc = k.inv_rc[d];
    let nu = k.nu_c[d];
    let rin = rc - real(0.5) * dr;
    let rout = rc + real(0.5) * dr;
    let dvr = vout - vin;
    let dvp = dvo - dvi;
    let dvp_r = dvp * inv_rc * k.inv_dphi;
    let div = (rout * vout - rin * vin) * inv_rc * k.inv_dr + dvp_r;
    let trr = real(2.0) * s * nu * (dvr * k.inv_dr - div * real(1.0 / 3.0));
    let tpp = real(2.0) * s * nu * (dvp_r + real(0.5) * (vin + vout) * inv_rc - div * real(1.0 / 3.0));
    let c2 = real(grid.cvnr * grid.cvnr);
    let qr = c2 * s * min(dvr, real(0.0)) * min(dvr, real(0.0));
    let qp = c2 * s * min(dvp, real(0.0)) * min(dvp, real(0.0));
    return vec4<real>(trr, tpp, qr, qp);
}

// τ_rφ at the corner (r_{J−1/2}, φ_{i−1/2}) of face J = j + f (f = 0, 1): the four
// cells' Σ summed, δv above and below, v_r right and left.
fn corner_stress(k: RowC, f: u32, s4: real, dv_up: real, dv_dn: real, vr_here: real, vr_left: real) -> real {
    let shear = k.shear0[f] + k.rf[f] * (dv_up * k.inv_rc[f + 1u] - dv_dn * k.inv_rc[f]) * k.inv_dr;
    return k.nu_f[f] * real(0.25) * s4 * (shear + (vr_here - vr_left) * k.inv_rfdphi[f]);
}

@compute @workgroup_size(WG_SIZE)
fn source(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!run_valid(gid)) {
        return;
    }
    let me = run_of(gid);
    let b = me.b;
    let ju = me.j;
    let run = me.run;
    let i0 = me.i0;
    let i1 = me.i1;
    let j = i32(ju);
    let dt = step_dt();
    let dr = grid_dr();
    let dphi = grid_dphi();
    let rc = prof(b, P_RC, ju);
    let rf = prof(b, P_RF, ju);
    let rk = row_consts(b, j);
    let rcm = rk.rc.x;
    let cs2 = prof(b, P_CS2, ju);
    let cs2m = prof(b, P_CS2, max(ju, 1u) - 1u);
    // Wave-killing zones: q ← (q τ + q0 dt)/(τ + dt), i.e. q ← q + (q0 − q) k/(1 + k).
    let kc = dt * prof(b, P_DAMPC, ju);
    let kr = dt * prof(b, P_DAMPF, ju);
    let damp_c = kc / (real(1.0) + kc);
    let damp_r = kr / (real(1.0) + kr);
    let inv_dr = rk.inv_dr;
    let inv_rf = real(1.0) / rf;
    let inv_rdphi = rk.inv_rc.y * rk.inv_dphi;
    let inv_rfdr = inv_rf * inv_dr;
    let inv_rfdphi = rk.inv_rfdphi.x;
    let inv_rc2dr = rk.inv_rc.y * rk.inv_rc.y * inv_dr;
    let sig0 = prof(b, P_SIG0, ju);
    let vbar0 = prof(b, P_VBAR0, ju);
    let a0f = prof(b, P_A0F, ju);
    let dxmin = min(f32(dr), f32(rc * dphi));
    // CFL terms fixed for the row: sound speed and viscosity.
    let c1 = sqrt(f32(cs2)) / dxmin;
    let c7 = 4.0 * f32(rk.nu_c.y) / (dxmin * dxmin);
    let cfl_static = c1 * c1 + c7 * c7;
    let nobj = NOBJ;
    let obase = step.slot * grid.nmem * MAXOBJ + b * MAXOBJ;

    // The bodies at this step, held in registers for the whole march.
    var objs: array<Object, NOBJ>;
    for (var k = 0u; k < nobj; k++) {
        objs[k] = objects[obase + k];
    }
    // Warm-up: columns i0−2 (partial) and i0−1, and the potential at i0−1.
    var prev = load_col(b, j, wrap(i32(i0) - 1), load_partial(b, j, wrap(i32(i0) - 2), rk), rk);
    var phi_left: array<real, NOBJ>;
    {
        let t = angles[wrap(i32(i0) - 1)];
        for (var k = 0u; k < nobj; k++) {
            let o = objs[k];
            let dx = rc * t.x - real(o.x);
            let dy = rc * t.y - real(o.y);
            phi_left[k] = -real(o.mu) / sqrt(dx * dx + dy * dy + real(o.eps2));
        }
    }
    var c_left = vec4<real>(0.0);    // centre stresses of row j, column c−2
    var s_left = real(0.0);          // Σ of row j, column c−2
    var acc_t: array<real, NOBJ>;
    var acc_p: array<real, NOBJ>;
    for (var k = 0u; k < nobj; k++) {
        acc_t[k] = real(0.0);
        acc_p[k] = real(0.0);
    }
    var inv_max = 0.0;

    for (var c = i0; c <= i1; c++) {
        let next = load_col(b, j, wrap(i32(c)), prev, rk);
        // centre stresses of the column left of `next`, now that its right face is known
        let cm = select(vec4<real>(0.0),
            centre_stress(rk, 0u, prev.s.x, prev.vr.x, prev.vr.y, prev.dv.x, next.dv.x), j >= 1);
        let c0 = centre_stress(rk, 1u, prev.s.y, prev.vr.y, prev.vr.z, prev.dv.y, next.dv.y);
        if (c > i0) {
            // ---- update cell (j, i), i = c − 1: `cur` is column i, `next` column i+1
            let cur = prev;
            let i = c - 1u;
            let ci = cell(b, ju, i);
            let ang = angles[i];
            let tc = ang.xy;
            let tf = ang.zw;
            let s = cur.s.y;
            let s_jm = cur.s.x;
            let s_im = s_left;
            let xc = rc * tc.x;
            let yc = rc * tc.y;
            let mcell = s * rc * dr * dphi;
            var ar = real(0.0);
            var ap = real(0.0);
            for (var k = 0u; k < nobj; k++) {
                let o = objs[k];
                let dx = xc - real(o.x);
                let dy = yc - real(o.y);
                let d2 = dx * dx + dy * dy + real(o.eps2);
                let invd = real(1.0) / sqrt(d2);
                if (o.mu > 0.0) {
                    let phi0 = -real(o.mu) * invd;
                    let dxm = rcm * tc.x - real(o.x);
                    let dym = rcm * tc.y - real(o.y);
                    let phim = -real(o.mu) / sqrt(dxm * dxm + dym * dym + real(o.eps2));
                    if (j > 0) {
                        ar -= (phi0 - phim) * inv_dr;
                    }
                    ap -= (phi0 - phi_left[k]) * inv_rdphi;
                    phi_left[k] = phi0;
                    // Indirect term μ (r·r_p)/|r_p|³: a uniform acceleration −μ r_p/|r_p|³.
                    let gx = -real(o.ind) * real(o.x);
                    let gy = -real(o.ind) * real(o.y);
                    ar += gx * tc.x + gy * tc.y;
                    ap += -gx * tf.y + gy * tf.x;
                }
                // Pull of this cell on the body, with the gas's own softening (PHYSICS.md).
                let inv3 = invd * invd * invd * mcell * o.present;
                let fx = dx * inv3;
                let fy = dy * inv3;
                acc_t[k] += real(o.x) * fy - real(o.y) * fx;
                acc_p[k] += real(o.vx) * fx + real(o.vy) * fy;
            }

            let sc = c0;
            var vr_new = real(0.0);
            if (j > 0) {
                let inv_rho_f = real(2.0) / (s + s_jm);
                let dbar = real(0.25) * (cur.dv.y + next.dv.y + cur.dv.x + next.dv.x);
                var a = a0f + (real(2.0) * vbar0 * dbar + dbar * dbar) * inv_rf;
                let visc = (rc * sc.x - rcm * cm.x) * inv_rfdr
                    + (next.k.x - cur.k.x) * inv_rfdphi
                    - real(0.5) * (sc.y + cm.y) * inv_rf;
                // pressure, viscous stress and artificial pressure, per unit face density
                a += (visc - (cs2 * s - cs2m * s_jm + sc.z - cm.z) * inv_dr) * inv_rho_f;
                vr_new = cur.vr.y + dt * (a + ar);
                vr_new = vr_new - vr_new * damp_r;
            }
            let inv_rho_p = real(2.0) / (s + s_im);
            let rout = rc + real(0.5) * dr;
            let viscp = (rout * rout * cur.k.y - rf * rf * cur.k.x) * inv_rc2dr + (sc.y - c_left.y) * inv_rdphi;
            let apt = (viscp - (cs2 * (s - s_im) + sc.w - c_left.w) * inv_rdphi) * inv_rho_p;
            var dv_new = cur.dv.y + dt * (apt + ap);
            // Wave-killing zones, q0 = Σ0, 0, 0 (de Val-Borro et al. 2006).
            dv_new = dv_new - dv_new * damp_c;
            let s_new = s + (sig0 - s) * damp_c;
            star[ci] = vec4<real>(s_new, vr_new, dv_new, real(0.0));

            // CFL inverse time (FARGO3D's cfl.c terms combined in quadrature).
            let c2 = abs(f32(cur.dv.y)) * f32(inv_rdphi);
            let c3 = abs(f32(cur.vr.y)) * f32(inv_dr);
            let dvr = f32(cur.vr.z - cur.vr.y);
            let dvp = f32(next.dv.y - cur.dv.y);
            let c5 = 4.0 * grid.cvnr * grid.cvnr * max(max(-dvr * f32(inv_dr), -dvp * f32(inv_rdphi)), 0.0);
            inv_max = max(inv_max, c2 * c2 + c3 * c3 + c5 * c5);
        }
        s_left = prev.s.y;
        c_left = c0;
        prev = next;
    }

    // This run's share of row j, accumulated over the interval (Kahan-compensated).
    let tp = torque_plane();
    for (var k = 0u; k < nobj; k++) {
        let t = torque_index(b, k, ju, run);
        let vt = acc_t[k];
        let vp = acc_p[k];
        if ((step.flags & 1u) != 0u) {
            torque[t] = vt;
            torque[t + tp] = vp;
        }
        let yt = vt * dt - torque[t + 4u * tp];
        let st = torque[t + 2u * tp] + yt;
        torque[t + 4u * tp] = (st - torque[t + 2u * tp]) - yt;
        torque[t + 2u * tp] = st;
        let yp = vp * dt - torque[t + 5u * tp];
        let sp = torque[t + 3u * tp] + yp;
        torque[t + 5u * tp] = (sp - torque[t + 3u * tp]) - yp;
        torque[t + 3u * tp] = sp;
    }
    // Positive floats order like their bits: atomicMax gives the exact maximum.
    atomicMax(&status[1u + b], bitcast<u32>(sqrt(cfl_static + inv_max) / grid.cfl));
}
