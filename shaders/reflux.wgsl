// reflux.wgsl — the multirate step's refluxing (Berger & Colella 1989; `reflux` in
// src/hydro/reference/multirate.rs). Once the finer rows beside a band face have taken
// their two steps, the face's coarse row c gets what crossed the face in them less
// what crossed it in its own step (`crossed`: written by `transport`, and by `source`
// for the viscous stress's angular momentum), so what left
// one side is what the other received, to round-off: ±1/(r_c Δr) of it per unit area,
// ℓ0(r_c) taken off the angular momenta (only δℓ is stored). The radial stage is the
// only one that crosses a radial face, and the azimuthal stages have since moved row c
// by its uniform motion, so the correction is moved by it too (`row_shift`, which keeps
// the row's sum). First the rows the finer steps left blended (ghost_rows.wgsl) get
// their end of step back from `held`. One invocation per column of every member, over
// the level's restored rows (list 2) and every band face whose coarse side is this
// step's level (two faces may share a coarse row).

// The mend of a column of the coarse row: (fine − coarse) × scale, ℓ less `off` per
// unit mass (Σ, Σv_r⁻, Σv_r⁺, Σδℓ⁻ in q, Σδℓ⁺ in l).
struct Mend {
    q: vec4<real>,
    l: real,
}

// The viscous stress's at the corner on a column's left face goes to the column's
// Σδℓ⁻ and to its left neighbour's Σδℓ⁺: each cell holds a copy of both its faces'
// δℓ, and the angular momentum counts their mean.
fn mend(b: u32, slot: u32, col: u32, scale: real, off: real) -> Mend {
    let np = grid.nphi;
    let at = register_at(b, slot, 0u, col);
    let right = register_at(b, slot, 0u, select(col + 1u, 0u, col + 1u == np));
    let dx = crossed[at + 2u * np] - crossed[at];
    let dy = crossed[at + 3u * np] - crossed[at + np];
    let dv = crossed[right + 3u * np].y - crossed[right + np].y;
    var o: Mend;
    o.q = scale * vec4<real>(dx.x, dx.y, dx.z, dx.w + dy.y - off * dx.x);
    o.l = scale * (dy.x + dv - off * dx.x);
    return o;
}

@compute @workgroup_size(WG)
fn reflux(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.z;
    let i = gid.x;
    if (i >= grid.nphi) {
        return;
    }
    for (var n = 0u; n < listed_count(2u); n++) {
        let c = cell(b, listed_row(2u, n), i);
        cons[c] = held[c];
        cons_l[c] = held_l[c];
    }
    for (var slot = 0u; slot < grid.nslot; slot++) {
        let jf = slot_face(slot);
        let lo = row_level(jf - 1u);
        let hi = row_level(jf);
        if (max(lo, hi) != step.level) {
            continue;
        }
        // the coarse row, and the sign of what crosses the face into it
        let up = hi > lo;
        let c = select(jf - 1u, jf, up);
        let scale = select(real(-1.0), real(1.0), up) / (prof(b, P_RC, c) * grid_dr());
        // the register's ℓ is from ℓ0(r_{jf−1}); ℓ0(r_c) is that plus this
        let off = select(real(0.0), prof(b, P_DL0, jf), up);
        let sh = row_shift(motion[b * grid.nr + c]);
        let m0 = mend(b, slot, shift_col(sh, i, 0u), scale, off);
        let m1 = mend(b, slot, shift_col(sh, i, 1u), scale, off);
        let m2 = mend(b, slot, shift_col(sh, i, 2u), scale, off);
        let m3 = mend(b, slot, shift_col(sh, i, 3u), scale, off);
        let m4 = mend(b, slot, shift_col(sh, i, 4u), scale, off);
        let m5 = mend(b, slot, shift_col(sh, i, 5u), scale, off);
        let dq = shift_sum4(sh, m0.q, m1.q, m2.q, m3.q, m4.q, m5.q);
        let dl = shift_sum(sh, m0.l, m1.l, m2.l, m3.l, m4.l, m5.l);
        // the mended row in `held` too: a coarser level's refluxing may put it back
        let cc = cell(b, c, i);
        let q = cons[cc] + dq;
        let l = cons_l[cc] + dl;
        cons[cc] = q;
        cons_l[cc] = l;
        held[cc] = q;
        held_l[cc] = l;
    }
}
