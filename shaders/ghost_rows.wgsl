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
    let c0 = cell(b, j, shift_col(rs, i, 0u));
    let c1 = cell(b, j, shift_col(rs, i, 1u));
    let c2 = cell(b, j, shift_col(rs, i, 2u));
    let c3 = cell(b, j, shift_col(rs, i, 3u));
    let c4 = cell(b, j, shift_col(rs, i, 4u));
    let c5 = cell(b, j, shift_col(rs, i, 5u));
    var o: Shifted;
    o.q = rs.w0.x * before[c0] + rs.w0.y * before[c1] + rs.w0.z * before[c2]
        + rs.w1.x * before[c3] + rs.w1.y * before[c4] + rs.w1.z * before[c5];
    o.l = rs.w0.x * before_l[c0] + rs.w0.y * before_l[c1] + rs.w0.z * before_l[c2]
        + rs.w1.x * before_l[c3] + rs.w1.y * before_l[c4] + rs.w1.z * before_l[c5];
    return o;
}

fn shifted_held(b: u32, j: u32, i: u32, rs: RowShift) -> Shifted {
    let c0 = cell(b, j, shift_col(rs, i, 0u));
    let c1 = cell(b, j, shift_col(rs, i, 1u));
    let c2 = cell(b, j, shift_col(rs, i, 2u));
    let c3 = cell(b, j, shift_col(rs, i, 3u));
    let c4 = cell(b, j, shift_col(rs, i, 4u));
    let c5 = cell(b, j, shift_col(rs, i, 5u));
    var o: Shifted;
    o.q = rs.w0.x * held[c0] + rs.w0.y * held[c1] + rs.w0.z * held[c2]
        + rs.w1.x * held[c3] + rs.w1.y * held[c4] + rs.w1.z * held[c5];
    o.l = rs.w0.x * held_l[c0] + rs.w0.y * held_l[c1] + rs.w0.z * held_l[c2]
        + rs.w1.x * held_l[c3] + rs.w1.y * held_l[c4] + rs.w1.z * held_l[c5];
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
