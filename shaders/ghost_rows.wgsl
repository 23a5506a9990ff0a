// ghost_rows.wgsl — the multirate step's ghost rows (docs/physics.md, "Multirate
// stepping"; `at_time` in src/hydro/reference/multirate.rs). While the rows of a level
// step from t, each coarser row near them (`is_ghost`) stands at t, interpolated
// between its own step's start (`before`) and end (`cons`), each end first moved along
// the row's uniform motion s to where it is at t:
//   (1 − w) T(w s) U_start + w T((w − 1) s) U_end,
// w the fraction of the row's step gone, T the row shift (`row_shift`): exact to sixth
// order for a row that only moves with its uniform motion, second order in time
// otherwise (Berger & Colella 1989). `hold_ghosts` keeps each ghost row's end in
// `held`, `blend_ghosts` writes the blend into `cons`, `restore_ghosts` puts the end
// back once the level has stepped. One invocation per cell of the rows `source` covers.

struct GhostCell {
    b: u32,
    j: u32,
    i: u32,
    ok: bool,
}

fn ghost_cell(gid: vec3<u32>) -> GhostCell {
    var g: GhostCell;
    g.b = gid.z;
    g.j = step.source_lo + gid.x / grid.nphi;
    g.i = gid.x % grid.nphi;
    g.ok = g.j < step.source_hi && is_ghost(g.j);
    return g;
}

@compute @workgroup_size(WG)
fn hold_ghosts(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = ghost_cell(gid);
    if (!g.ok) {
        return;
    }
    let c = cell(g.b, g.j, g.i);
    held[c] = cons[c];
    held_l[c] = cons_l[c];
}

@compute @workgroup_size(WG)
fn blend_ghosts(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = ghost_cell(gid);
    if (!g.ok) {
        return;
    }
    // The fraction of the row's step of 2^L dt0 gone at this step's start.
    let period = 1u << row_level(g.j);
    let w = real(f32(step.substep & (period - 1u))) / real(f32(period));
    let s = motion[g.b * grid.nr + g.j];
    let t0 = row_shift(w * s);
    let t1 = row_shift((w - real(1.0)) * s);
    var q0 = vec4<real>(0.0);
    var l0 = real(0.0);
    var q1 = vec4<real>(0.0);
    var l1 = real(0.0);
    for (var k = 0; k < 6; k++) {
        let a = cell(g.b, g.j, shift_source(t0, g.i, k));
        q0 += t0.w[k] * before[a];
        l0 += t0.w[k] * before_l[a];
        let e = cell(g.b, g.j, shift_source(t1, g.i, k));
        q1 += t1.w[k] * held[e];
        l1 += t1.w[k] * held_l[e];
    }
    let c = cell(g.b, g.j, g.i);
    cons[c] = (real(1.0) - w) * q0 + w * q1;
    cons_l[c] = (real(1.0) - w) * l0 + w * l1;
}

@compute @workgroup_size(WG)
fn restore_ghosts(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = ghost_cell(gid);
    if (!g.ok) {
        return;
    }
    let c = cell(g.b, g.j, g.i);
    cons[c] = held[c];
    cons_l[c] = held_l[c];
}
