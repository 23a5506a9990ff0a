// source.wgsl — the source step: every force on the gas, one kernel.
//
// From the transported momenta at the start of the step it forms the face
// velocities (FARGO3D's mass-weighted mean of the two cells sharing a face,
// Benítez-Llambay & Masset 2016 §3.4), then the new velocities from the terms, one
// function each, named as in src/hydro/reference/source.rs and summed in one flat list in
// `source_row` (a new force is one function and one line there):
//   pressure      −∇(c_s² Σ)/Σ                      (locally isothermal)
//   rotation      the star's pull and curvature v̄_φ²/r on v_r
//   viscosity     the full stress tensor, ν = α c_s H or constant (FARGO3D visctensor_cyl)
//   artificial    von Neumann–Richtmyer, q = C² Σ (Δv)² on compressive zones
//   planets       softened potentials (differences of Φ at cell centres, as FARGO3D)
//                 and the indirect term
// and `damping` relaxes Σ, v_r, δv in the wave-killing zones (de Val-Borro et al.
// 2006). All terms use the state at the start of the step (unsplit), so the source
// step is one pass. Folded in: the disc's pull on every planet and passive particle
// (torque and power per unit body mass), summed along the thread's run of cells in
// index order, so the bits never depend on scheduling; the CFL measure; and each
// run's sum of the new δv, from which the transport forms the rows' means.
//
// Marching: a thread owns a run of `seg_len` cells of two rows, j0 and j0 + 1, and walks
// along φ, keeping the columns it still needs in registers, so no thread waits for
// another (no barriers: a software adapter pays dearly for them). A column is read
// once for both rows (rows j0−2..j0+2): a software adapter pays per load
// instruction, and the two rows share their face velocities and corner stresses; the
// second reuses the first's planet potential and centre stresses. Walls at r_min,
// r_max reflect and ghost rows lie outside (common.wgsl, "radial boundaries").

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
    // Reciprocals, so that the per-cell work multiplies instead of dividing:
    ghost: vec2<real>,      // Σ ghost ratios inside, outside
    inv_rc: vec3<real>,     // 1/r of rows j−1, j, j+1
    inv_rfdphi: vec2<real>, // 1/(r_f Δφ) of faces j, j+1
    inv_dr: real,
    inv_dphi: real,
    cvnr2: real,            // C² of the artificial viscosity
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
        k.nu_f.y = prof(b, P_MISC, M_NU_OUT);
        k.shear0.y = prof(b, P_MISC, M_SHEAR_OUT);
    } else {
        k.rf.y = prof(b, P_RF, u32(j + 1));
        k.nu_f.y = prof(b, P_NUF, u32(j + 1));
        k.shear0.y = prof(b, P_SHEAR0, u32(j + 1));
    }
    k.ghost = ghost_ratios(b);
    k.inv_rc = real(1.0) / k.rc;
    k.inv_rfdphi = real(1.0) / (k.rf * grid_dphi());
    k.inv_dr = real(1.0) / dr;
    k.inv_dphi = real(1.0) / grid_dphi();
    let cvnr = prof(b, P_MISC, M_CVNR);
    k.cvnr2 = cvnr * cvnr;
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

// One column of the state around rows j0, j0 + 1: (Σ, Σv_r⁻, Σv_r⁺, Σδℓ⁻) of rows
// j0−2..j0+2 and Σδℓ⁺ of rows j0−1..j0+2, in nine loads.
struct Fetch {
    qm2: vec4<real>,
    qm1: vec4<real>,
    q0: vec4<real>,
    qp1: vec4<real>,
    qp2: vec4<real>,
    lm1: real,
    l0: real,
    lp1: real,
    lp2: real,
}

fn fetch(b: u32, j0: i32, c: u32) -> Fetch {
    var f: Fetch;
    f.qm2 = cons[cons_at(b, j0, -2, c)];
    f.qm1 = cons[cons_at(b, j0, -1, c)];
    f.q0 = cons[cons_at(b, j0, 0, c)];
    f.qp1 = cons[cons_at(b, j0, 1, c)];
    f.qp2 = cons[cons_at(b, j0, 2, c)];
    f.lm1 = cons_l[cons_at(b, j0, -1, c)];
    f.l0 = cons_l[cons_at(b, j0, 0, c)];
    f.lp1 = cons_l[cons_at(b, j0, 1, c)];
    f.lp2 = cons_l[cons_at(b, j0, 2, c)];
    return f;
}

// Columns of rows j0 and j0 + 1 from one fetch, sharing what the rows have in common
// (the v_r of faces j0, j0+1, the δv of rows j0, j0+1 and the corner stress of face
// j0+1): each row gets what it would compute on its own, bit for bit.
struct ColPair {
    c0: Col,
    c1: Col,
}

fn col_pair(f: Fetch, j0: i32, prev0: Col, prev1: Col, k0: RowC, k1: RowC) -> ColPair {
    let nr = i32(grid.nr);
    let ok_m1 = in_grid(j0 - 1);
    let ok_p1 = in_grid(j0 + 1);
    let ok_p2 = in_grid(j0 + 2);
    // Σ of rows j0−1..j0+2 (ghost rows outside) and Σδℓ⁺ (0 in ghost rows)
    let s_m1 = select(f.q0.x * k0.ghost.x, f.qm1.x, ok_m1);
    let s_0 = f.q0.x;
    let s_p1 = select(f.q0.x * k0.ghost.y, f.qp1.x, ok_p1);
    let s_p2 = select(f.qp1.x * k0.ghost.y, f.qp2.x, ok_p2);
    let l_m1 = select(real(0.0), f.lm1, ok_m1);
    let l_p1 = select(real(0.0), f.lp1, ok_p1);
    let l_p2 = select(real(0.0), f.lp2, ok_p2);
    // v_r on faces j0−1..j0+2: (Σv_r⁺ below + Σv_r⁻ above)/(Σ below + Σ above); walls 0.
    let v_m1 = select(real(0.0), (f.qm2.z + f.qm1.y) / (f.qm2.x + s_m1), vr_face_open(j0 - 1));
    let v_0 = select(real(0.0), (f.qm1.z + f.q0.y) / (s_m1 + s_0), vr_face_open(j0));
    let v_p1 = select(real(0.0), (f.q0.z + f.qp1.y) / (s_0 + s_p1), vr_face_open(j0 + 1));
    let v_p2 = select(real(0.0), (f.qp1.z + f.qp2.y) / (s_p1 + s_p2), vr_face_open(j0 + 2));
    // δv on the left face of rows j0−1..j0+2 (0 in ghost rows).
    let lm = vec4<real>(select(real(0.0), f.qm1.w, ok_m1), f.q0.w, select(real(0.0), f.qp1.w, ok_p1),
        select(real(0.0), f.qp2.w, ok_p2));
    let real_row = vec4<real>(select(real(0.0), real(1.0), ok_m1), real(1.0), select(real(0.0), real(1.0), ok_p1),
        select(real(0.0), real(1.0), ok_p2));
    let ps = vec4<real>(prev0.s, prev1.s.z);
    let pl = vec4<real>(prev0.lp, prev1.lp.z);
    let rc = vec4<real>(k0.rc, k1.rc.z);
    let dv = real_row * (pl + lm) / (rc * (ps + vec4<real>(s_m1, s_0, s_p1, s_p2)));
    // τ_rφ at the left corners of faces j0, j0+1, j0+2.
    let k_0 = corner_stress(k0, 0u, s_0 + s_m1 + prev0.s.y + prev0.s.x, dv.y, dv.x, v_0, prev0.vr.y);
    let k_p1 = corner_stress(k0, 1u, s_p1 + s_0 + prev0.s.z + prev0.s.y, dv.z, dv.y, v_p1, prev0.vr.z);
    let k_p2 = corner_stress(k1, 1u, s_p2 + s_p1 + prev1.s.z + prev1.s.y, dv.w, dv.z, v_p2, prev1.vr.z);
    var o: ColPair;
    o.c0.s = vec3<real>(s_m1, s_0, s_p1);
    o.c0.lp = vec3<real>(l_m1, f.l0, l_p1);
    o.c0.vr = vec3<real>(v_m1, v_0, v_p1);
    o.c0.dv = dv.xyz;
    o.c0.k = vec2<real>(k_0, k_p1);
    o.c1.s = vec3<real>(s_0, s_p1, s_p2);
    o.c1.lp = vec3<real>(f.l0, l_p1, l_p2);
    o.c1.vr = vec3<real>(v_0, v_p1, v_p2);
    o.c1.dv = dv.yzw;
    o.c1.k = vec2<real>(k_p1, k_p2);
    return o;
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
    let c2 = k.cvnr2;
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

// Everything one row's update needs that is fixed along the row.
struct RowS {
    k: RowC,
    j: i32,
    rc: real,
    rf: real,
    cs2: real,
    cs2m: real,
    damp: real,             // wave-killing zones: k/(1 + k), k = Δt/τ (`damping`)
    sig0: real,
    vbar0: real,
    a0f: real,
    inv_rf: real,
    inv_rdphi: real,
    inv_rfdr: real,
    inv_rc2dr: real,
    cfl_static: f32,        // CFL terms fixed for the row: sound speed and viscosity
    band: vec2<u32>,        // the band slots of the row's inner and outer face (`stress_slot`)
}

fn row_source(b: u32, j: i32) -> RowS {
    var r: RowS;
    let ju = u32(j);
    let dt = step_dt();
    let dr = grid_dr();
    let dphi = grid_dphi();
    r.k = row_consts(b, j);
    r.j = j;
    r.rc = prof(b, P_RC, ju);
    r.rf = prof(b, P_RF, ju);
    r.cs2 = prof(b, P_CS2, ju);
    r.cs2m = prof(b, P_CS2, max(ju, 1u) - 1u);
    let kc = dt * prof(b, P_DAMP, ju) * term(T_DAMPING);
    r.damp = kc / (real(1.0) + kc);
    r.sig0 = prof(b, P_SIG0, ju);
    r.vbar0 = prof(b, P_VBAR0, ju);
    r.a0f = prof(b, P_A0F, ju);
    r.inv_rf = real(1.0) / r.rf;
    r.inv_rdphi = r.k.inv_rc.y * r.k.inv_dphi;
    r.inv_rfdr = r.inv_rf * r.k.inv_dr;
    r.inv_rc2dr = r.k.inv_rc.y * r.k.inv_rc.y * r.k.inv_dr;
    let dxmin = min(f32(dr), f32(r.rc * dphi));
    let c1 = sqrt(f32(r.cs2)) / dxmin;
    let c7 = 4.0 * f32(r.k.nu_c.y) / (dxmin * dxmin);
    r.cfl_static = c1 * c1 + c7 * c7;
    r.band = vec2<u32>(stress_slot(ju, ju), stress_slot(ju, ju + 1u));
    return r;
}

// The band slot of face jf of row j where this step registers what the viscous stress
// carries across it (`band_stress`): a face between levels, in the multirate step, of
// a row the step advances; NO_SLOT elsewhere.
fn stress_slot(j: u32, jf: u32) -> u32 {
    if (!multirate_on() || !steps_row(j) || jf == 0u || jf >= grid.nr) {
        return NO_SLOT;
    }
    return face_slot(jf);
}

// The multirate step's register of the angular momentum the viscous stress carries
// across row j's band faces at column i's left corners, −Δt r_f² τ_rφ per unit Δφ
// (`viscosity`'s r_f² τ_rφ difference: the only term that moves angular momentum from
// row to row), in part 1's and 3's .y of `crossed` (`reference::source`'s `stressed`):
// the coarse side's in its step, the fine side's summed over its steps (`transport`
// clears that sum in the coarse side's step, after this). `reflux` mends the coarse
// row by the difference, as it does what the radial stage carried.
// Loops of at most one trip, not branches: a software adapter runs a masked branch's
// every load, and a loop no lane enters not at all.
fn band_stress(b: u32, rs: RowS, i: u32, k: vec2<real>) {
    let a = -term(T_VISCOSITY) * step_dt();
    let rout = rs.rc + real(0.5) * grid_dr();
    for (var n = select(1u, 0u, rs.band.x != NO_SLOT); n < 1u; n++) {
        stress_face(b, rs.band.x, u32(rs.j), i, a * rs.rf * rs.rf * k.x);
    }
    for (var n = select(1u, 0u, rs.band.y != NO_SLOT); n < 1u; n++) {
        stress_face(b, rs.band.y, u32(rs.j) + 1u, i, a * rout * rout * k.y);
    }
}

fn stress_face(b: u32, slot: u32, jf: u32, i: u32, v: real) {
    let at = register_at(b, slot, 0u, i);
    if (max(row_level(jf - 1u), row_level(jf)) == step.level) {
        crossed[at + grid.nphi].y = v;
    } else {
        crossed[at + 3u * grid.nphi].y += v;
    }
}

// What a row's march carries from one column to the next.
struct RowState {
    prev: Col,                      // column c−1
    s_left: real,                   // Σ of column c−2
    c_left: vec4<real>,             // centre stresses of column c−2
    phi_left: array<real, NOBJ>,    // each planet's potential at column c−2
    phi_here: array<real, NOBJ>,    // ... and at the cell just updated (row j0 + 1 reuses it)
    acc_t: array<real, NOBJ>,       // Σ over the run: torque on each body
    acc_p: array<real, NOBJ>,       // ... and power
    dv_sum: real,                   // Σ over the run of the new δv*, for the row mean
    inv_max: f32,                   // CFL: largest squared inverse time
}

// The softened potential of body o at (x, y), rounded as `source_row` rounds it.
fn potential(o: Object, x: real, y: real) -> real {
    let dx = x - real(o.x);
    let dy = y - real(o.y);
    return -real(o.mu) * (real(1.0) / sqrt(dx * dx + dy * dy + real(o.eps2)));
}

fn row_start(b: u32, rs: RowS, prev: Col, objs: array<Object, NOBJ>, t: vec4<real>) -> RowState {
    var st: RowState;
    st.prev = prev;
    st.s_left = real(0.0);
    st.c_left = vec4<real>(0.0);
    for (var k = 0u; k < NOBJ; k++) {
        st.phi_left[k] = potential(objs[k], rs.rc * t.x, rs.rc * t.y);
        st.acc_t[k] = real(0.0);
        st.acc_p[k] = real(0.0);
    }
    st.dv_sum = real(0.0);
    st.inv_max = 0.0;
    return st;
}

// What the source terms of cell (j, i) read: the cell's column (`cur`) and the next
// one's (`next`), Σ of the cell and of its neighbours below and to the left, the
// centre stresses (τ_rr, τ_φφ, q_r, q_φ) of the cell and of those neighbours, and the
// mean density on the cell's v_r face (inner) and δv face (left).
struct Around {
    cur: Col,
    next: Col,
    s: real,
    s_jm: real,
    s_im: real,
    sc: vec4<real>,
    cm: vec4<real>,
    cl: vec4<real>,
    inv_rho_r: real,
    inv_rho_p: real,
}

// Each term below is the acceleration it gives the two velocities of cell (j, i):
// (on v_r of the inner face, on δv of the left face).

// −∇(c_s² Σ)/Σ, locally isothermal.
fn pressure(rs: RowS, a: Around) -> vec2<real> {
    let fr = -(rs.cs2 * a.s - rs.cs2m * a.s_jm) * rs.k.inv_dr * a.inv_rho_r;
    let fp = -rs.cs2 * (a.s - a.s_im) * rs.inv_rdphi * a.inv_rho_p;
    return vec2<real>(fr, fp);
}

// The rotation balance on v_r: the background's v̄_φ0²/r and the star's pull (host
// profile P_A0F), and curvature of the residual, (2 v̄_φ0 δv̄ + δv̄²)/r with δv̄ the
// mean of the four δv around the face. Its azimuthal part is carried by the angular
// momentum transport.
fn rotation(rs: RowS, a: Around) -> vec2<real> {
    let dbar = real(0.25) * (a.cur.dv.y + a.next.dv.y + a.cur.dv.x + a.next.dv.x);
    return vec2<real>(rs.a0f + (real(2.0) * rs.vbar0 * dbar + dbar * dbar) * rs.inv_rf, real(0.0));
}

// The divergence of the viscous stress tensor (FARGO3D visctensor_cyl).
fn viscosity(rs: RowS, a: Around) -> vec2<real> {
    let k = rs.k;
    let rc = rs.rc;
    let rf = rs.rf;
    let fr = (rc * a.sc.x - k.rc.x * a.cm.x) * rs.inv_rfdr
        + (a.next.k.x - a.cur.k.x) * k.inv_rfdphi.x
        - real(0.5) * (a.sc.y + a.cm.y) * rs.inv_rf;
    let rout = rc + real(0.5) * grid_dr();
    let fp = (rout * rout * a.cur.k.y - rf * rf * a.cur.k.x) * rs.inv_rc2dr
        + (a.sc.y - a.cl.y) * rs.inv_rdphi;
    return vec2<real>(fr * a.inv_rho_r, fp * a.inv_rho_p);
}

// von Neumann–Richtmyer artificial pressure on compressive zones.
fn artificial(rs: RowS, a: Around) -> vec2<real> {
    let fr = -(a.sc.z - a.cm.z) * rs.k.inv_dr * a.inv_rho_r;
    let fp = -(a.sc.w - a.cl.w) * rs.inv_rdphi * a.inv_rho_p;
    return vec2<real>(fr, fp);
}

// The planets' softened potentials, differenced between cell centres (as FARGO3D),
// each body where it is at the step's start, plus the indirect term μ (r·r_p)/|r_p|³.
// On the way, each body's potential here is kept for the next cell and the row above
// (`phi_here`, `phi_left`), and the cell's pull on every body (torque and power per
// unit body mass, with the gas's own softening, docs/physics.md) joins the run's sums.
fn planets(st: ptr<function, RowState>, rs: RowS, phim: array<real, NOBJ>, objs: array<Object, NOBJ>,
           ang: vec4<real>, s: real) -> vec2<real> {
    let tc = ang.xy;
    let tf = ang.zw;
    let rc = rs.rc;
    let xc = rc * tc.x;
    let yc = rc * tc.y;
    let mcell = s * rc * grid_dr() * grid_dphi();
    var ar = real(0.0);
    var ap = real(0.0);
    for (var n = 0u; n < NOBJ; n++) {
        let o = objs[n];
        let dx = xc - real(o.x);
        let dy = yc - real(o.y);
        let d2 = dx * dx + dy * dy + real(o.eps2);
        let invd = real(1.0) / sqrt(d2);
        let phi0 = -real(o.mu) * invd;
        (*st).phi_here[n] = phi0;
        if (o.mu > 0.0) {
            ar -= (phi0 - phim[n]) * rs.k.inv_dr;
            ap -= (phi0 - (*st).phi_left[n]) * rs.inv_rdphi;
            // The indirect term: a uniform acceleration −μ r_p/|r_p|³.
            let gx = -real(o.ind) * real(o.x);
            let gy = -real(o.ind) * real(o.y);
            ar += gx * tc.x + gy * tc.y;
            ap += -gx * tf.y + gy * tf.x;
        }
        (*st).phi_left[n] = phi0;
        let inv3 = invd * invd * invd * mcell * o.present;
        let fx = dx * inv3;
        let fy = dy * inv3;
        (*st).acc_t[n] += real(o.x) * fy - real(o.y) * fx;
        (*st).acc_p[n] += real(o.vx) * fx + real(o.vy) * fy;
    }
    return vec2<real>(ar, ap);
}

// Wave-killing zones: q relaxes towards q0 (Σ0, 0, 0) at the rate 1/τ, implicitly
// (de Val-Borro et al. 2006).
fn damping(rs: RowS, q: real, q0: real) -> real {
    return q + (q0 - q) * rs.damp;
}

// CFL inverse time squared of the cell: FARGO3D's cfl.c terms combined in quadrature
// — the residual azimuthal and the radial speed on either face, and the artificial
// viscosity's 4 C |Δv|/Δx of either direction.
fn cfl_cell(rs: RowS, a: Around) -> f32 {
    let inv_rdphi = f32(rs.inv_rdphi);
    let inv_dr = f32(rs.k.inv_dr);
    let c2 = max(abs(f32(a.cur.dv.y)), abs(f32(a.next.dv.y))) * inv_rdphi;
    let c3 = max(abs(f32(a.cur.vr.y)), abs(f32(a.cur.vr.z))) * inv_dr;
    let dvr = abs(f32(a.cur.vr.z - a.cur.vr.y)) * inv_dr;
    let dvp = abs(f32(a.next.dv.y - a.cur.dv.y)) * inv_rdphi;
    let c5 = 4.0 * grid.cvnr * max(dvr, dvp);
    return c2 * c2 + c3 * c3 + c5 * c5;
}

// One column step of one row: `next` is column c; if `update`, cell (j, c − 1) gets
// its new Σ*, v_r*, δv* (written if `write`) and the pull on every body. `cm` is the
// centre stress of row j−1, column c−1, and `phim` the potential of row j−1 at
// column c−1. Returns this row's centre stress at column c−1 (row j0+1's `cm`).
fn source_row(st: ptr<function, RowState>, rs: RowS, next: Col, cm: vec4<real>, phim: array<real, NOBJ>,
              objs: array<Object, NOBJ>, ang: vec4<real>, b: u32, i: u32, update: bool, write: bool) -> vec4<real> {
    let cur = (*st).prev;
    let c0 = centre_stress(rs.k, 1u, cur.s.y, cur.vr.y, cur.vr.z, cur.dv.y, next.dv.y);
    if (update) {
        var a: Around;
        a.cur = cur;
        a.next = next;
        a.s = cur.s.y;
        a.s_jm = cur.s.x;
        a.s_im = (*st).s_left;
        a.sc = c0;
        a.cm = cm;
        a.cl = (*st).c_left;
        a.inv_rho_r = real(2.0) / (a.s + a.s_jm);
        a.inv_rho_p = real(2.0) / (a.s + a.s_im);
        // The source terms, unsplit: each from the state at the step's start.
        var acc = term(T_PRESSURE) * pressure(rs, a);
        acc += term(T_ROTATION) * rotation(rs, a);
        acc += term(T_VISCOSITY) * viscosity(rs, a);
        acc += term(T_ARTIFICIAL) * artificial(rs, a);
        acc += term(T_PLANETS) * planets(st, rs, phim, objs, ang, a.s);
        let dt = step_dt();
        // v_r of row 0's inner face is the wall's: 0.
        let vr_new = select(real(0.0), damping(rs, cur.vr.y + dt * acc.x, real(0.0)), rs.j > 0);
        let dv_new = damping(rs, cur.dv.y + dt * acc.y, real(0.0));
        let s_new = damping(rs, a.s, rs.sig0);
        (*st).dv_sum += dv_new;
        if (write) {
            sourced[cell(b, u32(rs.j), i)] = vec4<real>(s_new, vr_new, dv_new, real(0.0));
            if (MULTIRATE != 0u) {
                band_stress(b, rs, i, cur.k);
            }
        }
        (*st).inv_max = max((*st).inv_max, cfl_cell(rs, a));
    }
    (*st).s_left = cur.s.y;
    (*st).c_left = c0;
    (*st).prev = next;
    return c0;
}

// This run's share of row j, accumulated over the interval (Kahan-compensated).
fn flush_torques(st: RowState, b: u32, j: u32, run: u32) {
    let tp = torque_plane();
    let dt = step_dt();
    for (var k = 0u; k < NOBJ; k++) {
        let t = torque_index(b, k, j, run);
        let vt = st.acc_t[k];
        let vp = st.acc_p[k];
        if ((step.flags & STEP_FIRST) != 0u) {
            torque[t + TQ_TORQUE * tp] = vt;
            torque[t + TQ_POWER * tp] = vp;
        }
        let yt = vt * dt - torque[t + TQ_TORQUE_C * tp];
        let s = torque[t + TQ_TORQUE_DT * tp] + yt;
        torque[t + TQ_TORQUE_C * tp] = (s - torque[t + TQ_TORQUE_DT * tp]) - yt;
        torque[t + TQ_TORQUE_DT * tp] = s;
        let yp = vp * dt - torque[t + TQ_POWER_C * tp];
        let sp = torque[t + TQ_POWER_DT * tp] + yp;
        torque[t + TQ_POWER_C * tp] = (sp - torque[t + TQ_POWER_DT * tp]) - yp;
        torque[t + TQ_POWER_DT * tp] = sp;
    }
}

@compute @workgroup_size(WG)
fn source(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (!run_valid(gid, step.source_lo, step.source_hi)) {
        return;
    }
    let me = run_of(gid, step.source_lo);
    let b = me.b;
    let i0 = me.i0;
    let i1 = me.i1;
    let j0 = i32(me.j);
    let has1 = me.has1;
    let j1 = i32(me.j1);
    let r0 = row_source(b, j0);
    let r1 = row_source(b, j1);
    let obase = step.slot * grid.nmem * MAXOBJ + b * MAXOBJ;

    // The bodies at this step, held in registers for the whole march.
    var objs: array<Object, NOBJ>;
    for (var k = 0u; k < NOBJ; k++) {
        objs[k] = objects[obase + k];
    }
    // Warm-up: columns i0−2 (only its Σ and Σδℓ⁺ are used: they feed column i0−1's
    // δv) and i0−1, and the potentials at i0−1.
    var none: Col;
    let pw = col_pair(fetch(b, j0, wrap(i32(i0) - 2)), j0, none, none, r0.k, r1.k);
    let fp = fetch(b, j0, wrap(i32(i0) - 1));
    let tw = angles[wrap(i32(i0) - 1)];
    let cw = col_pair(fp, j0, pw.c0, pw.c1, r0.k, r1.k);
    var st0 = row_start(b, r0, cw.c0, objs, tw);
    var st1 = row_start(b, r1, cw.c1, objs, tw);

    for (var c = i0; c <= i1; c++) {
        let f = fetch(b, j0, wrap(i32(c)));
        let cp = col_pair(f, j0, st0.prev, st1.prev, r0.k, r1.k);
        let next0 = cp.c0;
        let next1 = cp.c1;
        let i = wrap(i32(c) - 1);
        let update = c > i0;
        let ang = angles[i];
        // Row j0 − 1 at column c − 1: its centre stress and each planet's potential.
        let p0 = st0.prev;
        let cm0 = select(vec4<real>(0.0),
            centre_stress(r0.k, 0u, p0.s.x, p0.vr.x, p0.vr.y, p0.dv.x, next0.dv.x), j0 >= 1);
        var phim0: array<real, NOBJ>;
        for (var k = 0u; k < NOBJ; k++) {
            phim0[k] = potential(objs[k], r0.k.rc.x * ang.x, r0.k.rc.x * ang.y);
        }
        let cm1 = source_row(&st0, r0, next0, cm0, phim0, objs, ang, b, i, update, true);
        source_row(&st1, r1, next1, cm1, st0.phi_here, objs, ang, b, i, update, has1);
    }

    // Only the rows this step advances pull on the bodies (each row's pull summed
    // over its own steps) and limit the step; the other rows of the dispatch are
    // sourced for their neighbours' transport only.
    let steps0 = steps_row(u32(j0));
    let steps1 = has1 && steps_row(u32(j1));
    if (steps0) {
        flush_torques(st0, b, u32(j0), me.run);
    }
    rowsum[(b * grid.nr + u32(j0)) * grid.nchunk + me.run] = st0.dv_sum;
    var inv = select(0.0, sqrt(r0.cfl_static + st0.inv_max), steps0);
    if (has1) {
        if (steps1) {
            flush_torques(st1, b, u32(j1), me.run);
        }
        rowsum[(b * grid.nr + u32(j1)) * grid.nchunk + me.run] = st1.dv_sum;
        inv = max(inv, select(0.0, sqrt(r1.cfl_static + st1.inv_max), steps1));
    }
    // A row of level L steps 2^{L − top} of the multirate step: its limit, over that,
    // limits the multirate step (a power of two: exact).
    let scale = f32(1u << step.level) / f32(1u << grid.top);
    // Positive floats order like their bits: atomicMax gives the exact maximum.
    atomicMax(&status[status_cfl(b)], bitcast<u32>(inv / grid.cfl * scale));
}
