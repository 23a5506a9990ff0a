// reflux.wgsl — the multirate step's refluxing (Berger & Colella 1989; `reflux` in
// src/hydro/reference/multirate.rs). Once the finer rows beside a band face have taken
// their two steps, the face's coarse row c gets what crossed the face in them less
// what crossed it in its own step (`crossed`, written by `transport`), so what left
// one side is what the other received, to round-off: ±1/(r_c Δr) of it per unit area,
// ℓ0(r_c) taken off the angular momenta (only δℓ is stored). The radial stage is the
// only one that crosses a radial face, and the azimuthal stages have since moved row c
// by its uniform motion, so the correction is moved by it too (`row_shift`, which keeps
// the row's sum). One invocation per column of every member, over every band face
// whose coarse side is this step's level (two faces may share a coarse row).

@compute @workgroup_size(WG)
fn reflux(@builtin(global_invocation_id) gid: vec3<u32>) {
    let b = gid.z;
    let i = gid.x;
    if (i >= grid.nphi) {
        return;
    }
    let np = grid.nphi;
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
        var dq = vec4<real>(0.0);
        var dl = real(0.0);
        for (var k = 0; k < 6; k++) {
            let at = register_at(b, slot, 0u, shift_source(sh, i, k));
            let dx = crossed[at + 2u * np] - crossed[at];
            let dy = crossed[at + 3u * np].x - crossed[at + np].x;
            let m = scale * vec4<real>(dx.x, dx.y, dx.z, dx.w - off * dx.x);
            dq += sh.w[k] * m;
            dl += sh.w[k] * (scale * (dy - off * dx.x));
        }
        let cc = cell(b, c, i);
        cons[cc] += dq;
        cons_l[cc] += dl;
    }
}
