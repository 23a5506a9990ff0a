// ghost_rows.wgsl — the multirate step's ghost rows (docs/physics.md, "Multirate
// stepping"; `at_time` in src/hydro/reference/multirate.rs). While the rows of a level
// step from t, each coarser row near them (`ghost_row`) stands at t, interpolated
// between its own step's start (`before`) and end (`cons`), each end first moved along
// the row's uniform motion s to where it is at t:
//   (1 − w) T(w s) U_start + w T((w − 1) s) U_end,
// w the fraction of the row's step gone, T the row shift (`row_shift`): exact to sixth
// order for a row that only moves with its uniform motion, second order in time
// otherwise (Berger & Colella 1989). `hold_ghosts` keeps the end of a level's rows that
// finer levels blend in `held` once the level has stepped, `blend_ghosts` writes the
// blend into `cons` before each finer step; `reflux` puts the ends back once the finer
// steps are done. One invocation per cell of the listed rows.

struct GhostCell {
    b: u32,
    j: u32,
    i: u32,
    ok: bool,
}

// Cell gid.x of the rows of this step's level's list `list` (`listed_row`).
fn ghost_cell(gid: vec3<u32>, list: u32) -> GhostCell {
    var g: GhostCell;
    let n = gid.x / grid.nphi;
    g.b = gid.z;
    g.ok = n < listed_count(list);
    g.j = listed_row(list, select(0u, n, g.ok));
    g.i = gid.x - n * grid.nphi;
    return g;
}

@compute @workgroup_size(WG)
fn hold_ghosts(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = ghost_cell(gid, 1u);
    if (!g.ok) {
        return;
    }
    let c = cell(g.b, g.j, g.i);
    held[c] = cons[c];
    held_l[c] = cons_l[c];
}

// One end of the blend: the row's cells in `q`, `l` (`before` or `held`) moved by
// `rs`, at column i: Σ_k w_k of the six columns.
struct Shifted {
    q: vec4<real>,
    l: real,
}

fn shifted_before(b: u32, j: u32, i: u32, rs: RowShift) -> Shifted {
    let c = shift_cells(b, j, i, rs);
    var o: Shifted;
    o.q = shift_sum4(rs, before[c[0]], before[c[1]], before[c[2]], before[c[3]],
        before[c[4]], before[c[5]]);
    o.l = shift_sum(rs, before_l[c[0]], before_l[c[1]], before_l[c[2]], before_l[c[3]],
        before_l[c[4]], before_l[c[5]]);
    return o;
}

fn shifted_held(b: u32, j: u32, i: u32, rs: RowShift) -> Shifted {
    let c = shift_cells(b, j, i, rs);
    var o: Shifted;
    o.q = shift_sum4(rs, held[c[0]], held[c[1]], held[c[2]], held[c[3]], held[c[4]],
        held[c[5]]);
    o.l = shift_sum(rs, held_l[c[0]], held_l[c[1]], held_l[c[2]], held_l[c[3]],
        held_l[c[4]], held_l[c[5]]);
    return o;
}

@compute @workgroup_size(WG)
fn blend_ghosts(@builtin(global_invocation_id) gid: vec3<u32>) {
    let g = ghost_cell(gid, 0u);
    if (!g.ok) {
        return;
    }
    // The fraction of the row's step of 2^L dt0 gone at this step's start.
    let period = 1u << row_level(g.j);
    let w = real(f32(step.substep & (period - 1u))) / real(f32(period));
    let s = motion[g.b * grid.nr + g.j];
    let e0 = shifted_before(g.b, g.j, g.i, row_shift(w * s));
    let e1 = shifted_held(g.b, g.j, g.i, row_shift((w - real(1.0)) * s));
    let c = cell(g.b, g.j, g.i);
    cons[c] = (real(1.0) - w) * e0.q + w * e1.q;
    cons_l[c] = (real(1.0) - w) * e0.l + w * e1.l;
}
