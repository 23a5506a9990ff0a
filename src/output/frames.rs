//! Density-perturbation frames as PNG: the (φ, r) rectangle and the face-on disc.
//!
//! Pixels are set directly from the field (one colour per cell, no smoothing, so
//! what is seen is what was computed); plotters only adds text, markers and the
//! colour bar on top of the same RGB buffer, which is then PNG-encoded in memory and
//! written atomically.

use super::atomic::write_atomic;
use super::colormap::diverging;
use super::plot::{format_tick, register_font};
use crate::error::{Error, Result};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

/// A labelled point in the disc plane (a planet), in code units.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub name: String,
    pub x: f64,
    pub y: f64,
}

/// One frame of the polar grid.
#[derive(Debug, Clone)]
pub struct Frame<'a> {
    pub nr: usize,
    pub nphi: usize,
    pub r_min: f64,
    pub r_max: f64,
    /// Σ/Σ_init − 1, memory order j*nphi + i
    pub field: &'a [f32],
    pub markers: &'a [Marker],
    /// e.g. "t = 120.0 orbits"
    pub title: String,
    /// Symmetric colour limit; `None` = from the data (99th percentile of |field|,
    /// never 0).
    pub range: Option<f64>,
}

const BG: [u8; 3] = [255, 255, 255];
const EDGE: RGBColor = RGBColor(170, 170, 170);
/// The face-on frame's sizes `write_frames` draws (`output.frame_size`): below 200
/// pixels the title, colour bar and marker names do not fit.
pub const FRAME_SIZES: std::ops::RangeInclusive<u32> = 200..=4096;

/// The grid cell `(j, i)` (radial, azimuthal) containing the point `(x, y)`, or
/// `None` outside `[r_min, r_max]`. φ = atan2(y, x) taken in [0, 2π); the outer edge
/// r = r_max belongs to the last ring.
pub fn cell_at(
    x: f64,
    y: f64,
    nr: usize,
    nphi: usize,
    r_min: f64,
    r_max: f64,
) -> Option<(usize, usize)> {
    let r = x.hypot(y);
    if !(r >= r_min && r <= r_max) || nr == 0 || nphi == 0 {
        return None;
    }
    let phi = y.atan2(x).rem_euclid(TAU);
    let j = (((r - r_min) / (r_max - r_min) * nr as f64) as usize).min(nr - 1);
    let i = ((phi / TAU * nphi as f64) as usize).min(nphi - 1);
    Some((j, i))
}

/// Centre `(x, y)` of pixel `(px, py)` of a `side`×`side` square showing
/// [−extent, extent]² with +x to the right and +y up.
pub fn disc_pixel_to_xy(px: u32, py: u32, side: u32, extent: f64) -> (f64, f64) {
    let s = side as f64;
    let x = (2.0 * (px as f64 + 0.5) / s - 1.0) * extent;
    let y = (1.0 - 2.0 * (py as f64 + 0.5) / s) * extent;
    (x, y)
}

/// Inverse of [`disc_pixel_to_xy`] (continuous pixel coordinates).
pub fn disc_xy_to_pixel(x: f64, y: f64, side: u32, extent: f64) -> (f64, f64) {
    let s = side as f64;
    ((x / extent + 1.0) * 0.5 * s, (1.0 - y / extent) * 0.5 * s)
}

/// Colour limit from the data: the 99th percentile of |field| over finite values;
/// falls back to the maximum, then to 1, so it is never 0.
pub fn auto_range(field: &[f32]) -> f64 {
    let mut a: Vec<f32> = field
        .iter()
        .filter(|v| v.is_finite())
        .map(|v| v.abs())
        .collect();
    if a.is_empty() {
        return 1.0;
    }
    let k = ((a.len() - 1) as f64 * 0.99).round() as usize;
    let (_, p, _) = a.select_nth_unstable_by(k, f32::total_cmp);
    let p = *p as f64;
    if p > 0.0 {
        return p;
    }
    let m = a.iter().copied().fold(0.0_f32, f32::max) as f64;
    if m > 0.0 {
        m
    } else {
        1.0
    }
}

/// The radial rows `[j0, j1)` whose cell centres lie outside the wave-killing zones
/// `[r_min, zone_in)` and `(zone_out, r_max]` (`None`: no zones, every row). The
/// damping zones relax the gas to its initial state and the inner boundary ring is
/// where the largest |Σ/Σ_init − 1| of a run sits; a colour scale set there hides
/// the waves the run is about. All rows where the zones leave none.
pub fn rows_outside_zones(
    nr: usize,
    r_min: f64,
    r_max: f64,
    zones: Option<[f64; 2]>,
) -> std::ops::Range<usize> {
    let Some([zone_in, zone_out]) = zones else {
        return 0..nr;
    };
    let dr = (r_max - r_min) / nr as f64;
    let centre = |j: usize| r_min + (j as f64 + 0.5) * dr;
    let j0 = (0..nr).find(|&j| centre(j) >= zone_in).unwrap_or(nr);
    let j1 = (0..nr)
        .rev()
        .find(|&j| centre(j) <= zone_out)
        .map_or(0, |j| j + 1);
    if j0 < j1 {
        j0..j1
    } else {
        0..nr
    }
}

/// Colour limit of a frame: the level that 99% of the disc's area outside the
/// damping zones stays within, i.e. the 99th percentile of |field| over the rows
/// [`rows_outside_zones`] with each cell weighted by its area (∝ r on a uniform
/// grid), so that 1% of the face-on image saturates. Counted by cells instead, the
/// narrow rings near the inner edge (many cells, little area; where the waves
/// steepen on a coarse grid) would set the scale and hide the waves elsewhere.
/// Never 0: falls back to the largest |value|, then 1.
pub fn frame_range(
    field: &[f32],
    nr: usize,
    nphi: usize,
    r_min: f64,
    r_max: f64,
    zones: Option<[f64; 2]>,
) -> f64 {
    let rows = rows_outside_zones(nr, r_min, r_max, zones);
    let dr = (r_max - r_min) / nr as f64;
    let mut cells: Vec<(f32, f64)> = Vec::with_capacity(rows.len() * nphi);
    for j in rows {
        let r = r_min + (j as f64 + 0.5) * dr;
        for v in field.iter().skip(j * nphi).take(nphi) {
            if v.is_finite() {
                cells.push((v.abs(), r));
            }
        }
    }
    if cells.is_empty() {
        return 1.0;
    }
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = cells.iter().map(|c| c.1).sum();
    let mut acc = 0.0;
    let mut level = cells[cells.len() - 1].0;
    for (v, w) in &cells {
        acc += w;
        if acc >= 0.99 * total {
            level = *v;
            break;
        }
    }
    if level > 0.0 {
        return level as f64;
    }
    let m = cells[cells.len() - 1].0 as f64;
    if m > 0.0 {
        m
    } else {
        1.0
    }
}

fn check(frame: &Frame) -> Result<f64> {
    let bad = |m: String| Err(Error::Run(format!("frame `{}`: {m}", frame.title)));
    if frame.nr == 0 || frame.nphi == 0 {
        return bad(format!("empty grid {}×{}", frame.nr, frame.nphi));
    }
    if frame.field.len() != frame.nr * frame.nphi {
        return bad(format!(
            "field has {} values, grid {}×{} needs {}",
            frame.field.len(),
            frame.nr,
            frame.nphi,
            frame.nr * frame.nphi
        ));
    }
    if !(frame.r_min >= 0.0 && frame.r_max > frame.r_min && frame.r_max.is_finite()) {
        return bad(format!("radii [{}, {}]", frame.r_min, frame.r_max));
    }
    match frame.range {
        None => Ok(auto_range(frame.field)),
        Some(r) if r > 0.0 && r.is_finite() => Ok(r),
        Some(r) => bad(format!("colour range {r} (must be > 0)")),
    }
}

/// An RGB canvas: set pixels directly, then draw text and shapes with plotters.
struct Canvas {
    w: u32,
    h: u32,
    buf: Vec<u8>,
}

impl Canvas {
    fn new(w: u32, h: u32) -> Self {
        Canvas {
            w,
            h,
            buf: BG.repeat((w * h) as usize),
        }
    }
    fn set(&mut self, x: u32, y: u32, c: [u8; 3]) {
        let k = 3 * (y as usize * self.w as usize + x as usize);
        self.buf[k..k + 3].copy_from_slice(&c);
    }
    fn fill_rect(&mut self, x0: u32, y0: u32, w: u32, h: u32, c: [u8; 3]) {
        for y in y0..(y0 + h).min(self.h) {
            for x in x0..(x0 + w).min(self.w) {
                self.set(x, y, c);
            }
        }
    }
    /// Vertical colour bar from −range (bottom) to +range (top) with its limits.
    fn colour_bar(&mut self, x0: u32, y0: u32, w: u32, h: u32) {
        for y in 0..h {
            let v = 1.0 - 2.0 * (y as f64 + 0.5) / h as f64;
            let c = diverging(v, 1.0);
            self.fill_rect(x0, y0 + y, w, 1, c);
        }
    }
    fn draw<F>(&mut self, path: &Path, f: F) -> Result<()>
    where
        F: FnOnce(
            &DrawingArea<BitMapBackend, plotters::coord::Shift>,
        ) -> std::result::Result<(), String>,
    {
        register_font();
        let err = |e: String| Error::Run(format!("draw {}: {e}", path.display()));
        let root = BitMapBackend::with_buffer(&mut self.buf, (self.w, self.h)).into_drawing_area();
        f(&root).map_err(err)?;
        root.present().map_err(|e| err(e.to_string()))?;
        Ok(())
    }
    fn save(&self, path: &Path) -> Result<()> {
        use image::ImageEncoder;
        let mut png = Vec::new();
        image::codecs::png::PngEncoder::new(&mut png)
            .write_image(&self.buf, self.w, self.h, image::ExtendedColorType::Rgb8)
            .map_err(|e| Error::Run(format!("encode {}: {e}", path.display())))?;
        write_atomic(path, &png)
    }
}

fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().color(&BLACK)
}

fn text<DB: DrawingBackend>(
    a: &DrawingArea<DB, plotters::coord::Shift>,
    s: &str,
    at: (i32, i32),
    size: u32,
    h: HPos,
    v: VPos,
) -> std::result::Result<(), String> {
    a.draw(&Text::new(
        s.to_string(),
        at,
        font(size).pos(Pos::new(h, v)),
    ))
    .map_err(|e| e.to_string())
}

/// Colour bar limits and the quantity's name, right of a bar at `(x0, y0)`, `h` tall.
fn bar_labels<DB: DrawingBackend>(
    a: &DrawingArea<DB, plotters::coord::Shift>,
    x0: i32,
    bw: i32,
    y0: i32,
    h: i32,
    range: f64,
    size: u32,
) -> std::result::Result<(), String> {
    let lx = x0 + bw + 5;
    text(
        a,
        &format!("+{}", format_tick(range)),
        (lx, y0),
        size,
        HPos::Left,
        VPos::Center,
    )?;
    text(a, "0", (lx, y0 + h / 2), size, HPos::Left, VPos::Center)?;
    text(
        a,
        &format!("−{}", format_tick(range)),
        (lx, y0 + h),
        size,
        HPos::Left,
        VPos::Center,
    )?;
    text(
        a,
        "Σ/Σ₀ − 1",
        (x0 + bw / 2, y0 - 8),
        size,
        HPos::Center,
        VPos::Bottom,
    )?;
    a.draw(&Rectangle::new(
        [(x0 - 1, y0 - 1), (x0 + bw, y0 + h)],
        BLACK.stroke_width(1),
    ))
    .map_err(|e| e.to_string())
}

fn marker<DB: DrawingBackend>(
    a: &DrawingArea<DB, plotters::coord::Shift>,
    m: &Marker,
    at: (i32, i32),
    radius: i32,
    size: u32,
) -> std::result::Result<(), String> {
    a.draw(&Circle::new(at, radius, BLACK.stroke_width(2)))
        .map_err(|e| e.to_string())?;
    if !m.name.is_empty() {
        let at = (at.0 + radius + 3, at.1 - radius - 1);
        text(a, &m.name, at, size, HPos::Left, VPos::Bottom)?;
    }
    Ok(())
}

/// The (φ, r) rectangle: φ to the right from 0 to 2π, r up from r_min.
fn polar_png(path: &Path, f: &Frame, range: f64) -> Result<()> {
    let bw = 800_usize.div_ceil(f.nphi).max(1) as u32;
    let bh = bw.min(800_usize.div_ceil(f.nr).max(1) as u32);
    let (mw, mh) = (f.nphi as u32 * bw, f.nr as u32 * bh);
    let (left, right, top, bottom) = (64u32, 110u32, 44u32, 44u32);
    let mut c = Canvas::new(left + mw + right, top + mh + bottom);
    for j in 0..f.nr {
        let y0 = top + (f.nr - 1 - j) as u32 * bh;
        for i in 0..f.nphi {
            let v = f.field[j * f.nphi + i] as f64;
            c.fill_rect(left + i as u32 * bw, y0, bw, bh, diverging(v, range));
        }
    }
    let (bx, by, bwid) = (left + mw + 28, top + 20, 16u32);
    let bhgt = mh.saturating_sub(20).max(40);
    c.colour_bar(bx, by, bwid, bhgt);
    let (l, t, mw, mh) = (left as i32, top as i32, mw as i32, mh as i32);
    let cw = c.w as i32;
    c.draw(path, |a| {
        text(a, &f.title, (cw / 2, 8), 20, HPos::Center, VPos::Top)?;
        a.draw(&Rectangle::new(
            [(l - 1, t - 1), (l + mw, t + mh)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
        for (k, lab) in ["0", "π/2", "π", "3π/2", "2π"].iter().enumerate() {
            let x = l + (k as i32 * mw) / 4;
            a.draw(&PathElement::new(vec![(x, t + mh), (x, t + mh + 5)], BLACK))
                .map_err(|e| e.to_string())?;
            text(a, lab, (x, t + mh + 7), 14, HPos::Center, VPos::Top)?;
        }
        text(
            a,
            "φ",
            (l + mw / 2, t + mh + 24),
            15,
            HPos::Center,
            VPos::Top,
        )?;
        for k in 0..=4 {
            let r = f.r_min + (f.r_max - f.r_min) * k as f64 / 4.0;
            let y = t + mh - (k * mh) / 4;
            a.draw(&PathElement::new(vec![(l - 5, y), (l - 1, y)], BLACK))
                .map_err(|e| e.to_string())?;
            text(
                a,
                &format_tick(r),
                (l - 7, y),
                13,
                HPos::Right,
                VPos::Center,
            )?;
        }
        text(a, "r", (12, t + mh / 2), 15, HPos::Center, VPos::Center)?;
        for m in f.markers {
            let r = m.x.hypot(m.y);
            if !(r >= f.r_min && r <= f.r_max) {
                continue;
            }
            let phi = m.y.atan2(m.x).rem_euclid(TAU);
            let px = l + (phi / TAU * mw as f64).round() as i32;
            let py = t + mh - ((r - f.r_min) / (f.r_max - f.r_min) * mh as f64).round() as i32;
            marker(a, m, (px, py), 6, 14)?;
        }
        bar_labels(a, bx as i32, bwid as i32, by as i32, bhgt as i32, range, 13)
    })?;
    c.save(path)
}

/// Face-on disc, `size`×`size`: disc square left, colour bar right, title on top.
fn disc_png(path: &Path, f: &Frame, range: f64, size: u32) -> Result<()> {
    let title_h = (size / 20).max(30);
    let bar_region = (size / 8).max(100);
    let pad = 8;
    let avail_w = size - bar_region - 2 * pad;
    let avail_h = size - title_h - 2 * pad;
    let side = avail_w.min(avail_h);
    let ox = pad + (avail_w - side) / 2;
    let oy = title_h + pad + (avail_h - side) / 2;
    let mut c = Canvas::new(size, size);
    for py in 0..side {
        for px in 0..side {
            let (x, y) = disc_pixel_to_xy(px, py, side, f.r_max);
            if let Some((j, i)) = cell_at(x, y, f.nr, f.nphi, f.r_min, f.r_max) {
                let v = f.field[j * f.nphi + i] as f64;
                c.set(ox + px, oy + py, diverging(v, range));
            }
        }
    }
    let bwid = 16u32;
    let bx = size - bar_region + 14;
    let by = title_h + pad + 24;
    let bhgt = size.saturating_sub(by + pad + 30).max(40);
    c.colour_bar(bx, by, bwid, bhgt);
    let fs = (size / 60).clamp(12, 24);
    let centre = disc_xy_to_pixel(0.0, 0.0, side, f.r_max);
    let (cx, cy) = (ox as i32 + centre.0 as i32, oy as i32 + centre.1 as i32);
    let rad = |r: f64| (r / f.r_max * 0.5 * side as f64).round() as i32;
    let marker_r = (size as i32 / 120).max(5);
    c.draw(path, |a| {
        text(
            a,
            &f.title,
            (size as i32 / 2, 8),
            fs + 6,
            HPos::Center,
            VPos::Top,
        )?;
        for r in [f.r_min, f.r_max] {
            if r > 0.0 {
                a.draw(&Circle::new((cx, cy), rad(r), EDGE.stroke_width(1)))
                    .map_err(|e| e.to_string())?;
            }
        }
        for m in f.markers {
            let (px, py) = disc_xy_to_pixel(m.x, m.y, side, f.r_max);
            let at = (ox as i32 + px.round() as i32, oy as i32 + py.round() as i32);
            marker(a, m, at, marker_r, fs + 2)?;
        }
        let note = format!("r ∈ [{}, {}]", format_tick(f.r_min), format_tick(f.r_max));
        text(
            a,
            &note,
            (ox as i32, (oy + side) as i32),
            fs,
            HPos::Left,
            VPos::Bottom,
        )?;
        bar_labels(a, bx as i32, bwid as i32, by as i32, bhgt as i32, range, fs)
    })?;
    c.save(path)
}

/// One PNG of `images` (RGB PNG files of one height) side by side, left to right,
/// written atomically to `out`: panels drawn on different colour scales, each with
/// its own bar, seen next to each other.
pub fn side_by_side(images: &[PathBuf], out: &Path) -> Result<()> {
    let mut panels = Vec::with_capacity(images.len());
    for p in images {
        let img = image::open(p)
            .map_err(|e| Error::Run(format!("read {}: {e}", p.display())))?
            .to_rgb8();
        panels.push(img);
    }
    let h = panels.iter().map(|i| i.height()).max().unwrap_or(0);
    let w: u32 = panels.iter().map(|i| i.width()).sum();
    if w == 0 || h == 0 {
        return Err(Error::Run(format!(
            "{}: no images to put side by side",
            out.display()
        )));
    }
    let mut c = Canvas::new(w, h);
    let mut x0 = 0;
    for img in &panels {
        for (x, y, px) in img.enumerate_pixels() {
            c.set(x0 + x, y, px.0);
        }
        x0 += img.width();
    }
    c.save(out)
}

/// Writes `{dir}/{stem}_polar.png` (the (φ, r) rectangle, one pixel block per cell,
/// at least ~800 px wide) and `{dir}/{stem}_disc.png` (face-on, `size`×`size`,
/// markers circled and named); both with the title and a colour bar. Each file is
/// written atomically. Returns `[polar, disc]`.
pub fn write_frames(dir: &Path, stem: &str, frame: &Frame, size: u32) -> Result<[PathBuf; 2]> {
    let range = check(frame)?;
    if !FRAME_SIZES.contains(&size) {
        return Err(Error::field(
            "output.frame_size",
            size,
            &format!("{} to {} pixels", FRAME_SIZES.start(), FRAME_SIZES.end()),
        ));
    }
    let polar = dir.join(format!("{stem}_polar.png"));
    let disc = dir.join(format!("{stem}_disc.png"));
    polar_png(&polar, frame, range)?;
    disc_png(&disc, frame, range, size)?;
    Ok([polar, disc])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::atomic::test_dir;
    use std::f64::consts::PI;

    fn centre(j: usize, i: usize, nr: usize, nphi: usize, r0: f64, r1: f64) -> (f64, f64) {
        let r = r0 + (j as f64 + 0.5) * (r1 - r0) / nr as f64;
        let phi = (i as f64 + 0.5) * TAU / nphi as f64;
        (r * phi.cos(), r * phi.sin())
    }

    #[test]
    fn quarter_turn_at_mid_radius_is_cell_nphi_over_4() {
        let (nr, nphi, r0, r1) = (96, 160, 0.2, 4.0);
        let r_mid = r0 + (nr / 2) as f64 * (r1 - r0) / nr as f64 + 1e-9;
        let dphi = 0.25 * TAU / nphi as f64; // a quarter cell past φ = π/2
        let p = (PI / 2.0 + dphi, r_mid);
        let got = cell_at(p.1 * p.0.cos(), p.1 * p.0.sin(), nr, nphi, r0, r1);
        assert_eq!(got, Some((nr / 2, nphi / 4)));
        // +x axis, just above r_min: first cell; −y axis: three quarters round.
        assert_eq!(cell_at(0.2001, 0.0, nr, nphi, r0, r1), Some((0, 0)));
        assert_eq!(
            cell_at(0.0, -3.999, nr, nphi, r0, r1),
            Some((nr - 1, 3 * nphi / 4))
        );
        // Just below the x axis wraps to the last azimuthal cell.
        assert_eq!(cell_at(1.0, -1e-9, nr, nphi, r0, r1).unwrap().1, nphi - 1);
    }

    #[test]
    fn every_cell_centre_maps_to_its_cell_and_outside_is_none() {
        let (nr, nphi, r0, r1) = (7, 12, 0.5, 2.0);
        for j in 0..nr {
            for i in 0..nphi {
                let (x, y) = centre(j, i, nr, nphi, r0, r1);
                assert_eq!(cell_at(x, y, nr, nphi, r0, r1), Some((j, i)));
            }
        }
        assert_eq!(cell_at(0.0, 0.0, nr, nphi, r0, r1), None);
        assert_eq!(cell_at(0.4, 0.0, nr, nphi, r0, r1), None);
        assert_eq!(cell_at(0.0, 2.01, nr, nphi, r0, r1), None);
        assert_eq!(cell_at(f64::NAN, 1.0, nr, nphi, r0, r1), None);
        assert_eq!(cell_at(2.0, 0.0, nr, nphi, r0, r1), Some((nr - 1, 0)));
    }

    #[test]
    fn disc_pixels_put_plus_x_right_and_plus_y_up() {
        let side = 100;
        let (x, y) = disc_pixel_to_xy(99, 50, side, 4.0);
        assert!(x > 3.9 && y.abs() < 0.1, "{x} {y}");
        let (x, y) = disc_pixel_to_xy(50, 0, side, 4.0);
        assert!(y > 3.9 && x.abs() < 0.1, "{x} {y}");
        let (px, py) = disc_xy_to_pixel(x, y, side, 4.0);
        assert!((px - 50.5).abs() < 1e-9 && (py - 0.5).abs() < 1e-9);
    }

    #[test]
    fn auto_range_is_the_99th_percentile_and_never_zero() {
        let mut f: Vec<f32> = (1..=1000).map(|k| k as f32 * 1e-3).collect();
        f[0] = f32::NAN;
        f[1] = -50.0; // one outlier does not set the scale
        let r = auto_range(&f);
        assert!((r - 0.99).abs() < 0.02, "{r}");
        assert_eq!(auto_range(&[0.0; 100]), 1.0);
        assert_eq!(auto_range(&[]), 1.0);
        let mut sparse = vec![0.0_f32; 1000];
        sparse[3] = -0.25;
        assert_eq!(auto_range(&sparse), 0.25);
    }

    #[test]
    fn colour_range_comes_from_the_rows_outside_the_damping_zones() {
        // 10 rows on [0.2, 4.0] (Δr = 0.38, centres 0.39, 0.77, …, 3.81); zones end at
        // 0.5 and start at 3.5: rows 1..9 are outside.
        assert_eq!(rows_outside_zones(10, 0.2, 4.0, Some([0.5, 3.5])), 1..9);
        assert_eq!(rows_outside_zones(10, 0.2, 4.0, None), 0..10);
        // Zones that cover everything leave every row.
        assert_eq!(rows_outside_zones(10, 0.2, 4.0, Some([3.9, 0.3])), 0..10);
        // A ring of 0.8 in the inner zone, waves of ±0.02 elsewhere.
        let nphi = 16;
        let mut f = vec![0.0_f32; 10 * nphi];
        for (c, v) in f.iter_mut().enumerate() {
            *v = if c < nphi {
                0.8
            } else {
                0.02 * ((c % 4) as f32 - 1.5) / 1.5
            };
        }
        let zones = Some([0.5, 3.5]);
        let r = frame_range(&f, 10, nphi, 0.2, 4.0, zones);
        assert!((r - 0.02).abs() < 1e-7, "{r}");
        assert!(auto_range(&f) > 0.5, "the whole field is set by the ring");
        // Weighted by area: a strong inner ring of 2 rows just outside the zone (2.1%
        // of the outside cells by count, 0.4% by area) does not set the scale.
        let (nr, nphi) = (100, 8);
        let mut f = vec![0.01_f32; nr * nphi];
        for v in f.iter_mut().skip(6 * nphi).take(2 * nphi) {
            *v = -0.5;
        }
        let zones = Some([0.2 + 6.0 * 0.038, 4.0]);
        assert_eq!(rows_outside_zones(nr, 0.2, 4.0, zones), 6..100);
        assert_eq!(frame_range(&f, nr, nphi, 0.2, 4.0, zones), 0.01f32 as f64);
        let counted: Vec<f32> = f[6 * nphi..].to_vec();
        assert_eq!(
            auto_range(&counted),
            0.5,
            "counted by cells, the ring would win"
        );
        assert_eq!(frame_range(&[0.0; 16], 2, 8, 0.2, 4.0, None), 1.0);
    }

    #[test]
    fn side_by_side_keeps_every_panel_in_order() {
        let dir = crate::output::atomic::test_dir("side-by-side");
        let mk = |name: &str, w: u32, rgb: [u8; 3]| {
            let p = dir.join(name);
            image::RgbImage::from_pixel(w, 20, image::Rgb(rgb))
                .save(&p)
                .unwrap();
            p
        };
        let a = mk("a.png", 30, [255, 0, 0]);
        let b = mk("b.png", 10, [0, 0, 255]);
        let out = dir.join("ab.png");
        side_by_side(&[a, b], &out).unwrap();
        let img = image::open(&out).unwrap().to_rgb8();
        assert_eq!((img.width(), img.height()), (40, 20));
        assert_eq!(img.get_pixel(29, 5).0, [255, 0, 0]);
        assert_eq!(img.get_pixel(30, 5).0, [0, 0, 255]);
        assert!(side_by_side(&[], &out).is_err());
        std::fs::remove_dir_all(dir).ok();
    }

    fn spiral(nr: usize, nphi: usize, r0: f64, r1: f64) -> Vec<f32> {
        let mut f = vec![0.0_f32; nr * nphi];
        for j in 0..nr {
            let r = r0 + (j as f64 + 0.5) * (r1 - r0) / nr as f64;
            for i in 0..nphi {
                let phi = (i as f64 + 0.5) * TAU / nphi as f64;
                f[j * nphi + i] =
                    (0.1 * (2.0 * phi - 20.0 * r.ln()).cos() * (-(r - 1.0).powi(2)).exp()) as f32;
            }
        }
        f
    }

    #[test]
    fn writes_both_pngs_with_expected_sizes_and_colours() {
        let dir = std::env::var_os("LINDBLAD_EXAMPLE_DIR")
            .map(|d| {
                let d = PathBuf::from(d);
                std::fs::create_dir_all(&d).unwrap();
                d
            })
            .unwrap_or_else(|| test_dir("frames"));
        let (nr, nphi, r0, r1) = (96, 160, 0.2, 4.0);
        let field = spiral(nr, nphi, r0, r1);
        let markers = [Marker {
            name: "B".into(),
            x: 1.0,
            y: 0.0,
        }];
        let frame = Frame {
            nr,
            nphi,
            r_min: r0,
            r_max: r1,
            field: &field,
            markers: &markers,
            title: "t = 120.0 orbits".into(),
            range: None,
        };
        let [polar, disc] = write_frames(&dir, "spiral", &frame, 800).unwrap();
        assert_eq!(polar, dir.join("spiral_polar.png"));
        assert_eq!(disc, dir.join("spiral_disc.png"));
        let p = image::open(&polar).unwrap().to_rgb8();
        assert!(p.width() >= 800, "{}", p.width());
        // 160 cells × 5 px + margins; 96 rows × 5 px + margins.
        assert_eq!((p.width(), p.height()), (64 + 800 + 110, 44 + 480 + 44));
        let d = image::open(&disc).unwrap().to_rgb8();
        assert_eq!((d.width(), d.height()), (800, 800));
        // The polar image holds both signs near r = 1 (strong blue and red cells).
        let row = 44 + (nr as u32 - 1 - 21) * 5 + 2; // j = 21 is r ≈ 1.03
        let (mut blue, mut red) = (false, false);
        for x in 64..864 {
            let c = p.get_pixel(x, row).0;
            blue |= c[2] as i32 > c[0] as i32 + 80;
            red |= c[0] as i32 > c[2] as i32 + 80;
        }
        assert!(blue && red);
        // No temporaries left behind.
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(names.is_empty(), "{names:?}");
        if std::env::var_os("LINDBLAD_EXAMPLE_DIR").is_none() {
            std::fs::remove_dir_all(&dir).ok();
        }
    }

    fn dark(c: [u8; 3]) -> bool {
        c.iter().map(|&x| x as u32).sum::<u32>() < 200
    }

    #[test]
    fn disc_marker_is_drawn_at_the_planet() {
        let dir = test_dir("frames-marker");
        let (nr, nphi, r0, r1) = (32, 64, 0.2, 4.0);
        let field = vec![0.0_f32; nr * nphi];
        let markers = [Marker {
            name: "B".into(),
            x: 1.0,
            y: 0.0,
        }];
        let frame = Frame {
            nr,
            nphi,
            r_min: r0,
            r_max: r1,
            field: &field,
            markers: &markers,
            title: String::new(),
            range: Some(0.1),
        };
        let size = 600;
        let [_, disc] = write_frames(&dir, "m", &frame, size).unwrap();
        let img = image::open(&disc).unwrap().to_rgb8();
        // Same layout arithmetic as disc_png.
        let title_h = (size / 20).max(30);
        let bar_region = (size / 8).max(100);
        let pad = 8;
        let (aw, ah) = (size - bar_region - 2 * pad, size - title_h - 2 * pad);
        let side = aw.min(ah);
        let (ox, oy) = (pad + (aw - side) / 2, title_h + pad + (ah - side) / 2);
        let count_dark = |x: f64, y: f64, half: i64| -> usize {
            let (px, py) = disc_xy_to_pixel(x, y, side, r1);
            let (cx, cy) = (ox as i64 + px as i64, oy as i64 + py as i64);
            let mut n = 0;
            for yy in cy - half..=cy + half {
                for xx in cx - half..=cx + half {
                    if dark(img.get_pixel(xx as u32, yy as u32).0) {
                        n += 1;
                    }
                }
            }
            n
        };
        let r_mark = (size as i64 / 120).max(5);
        assert!(
            count_dark(1.0, 0.0, r_mark + 2) >= 10,
            "no marker at the planet"
        );
        // The circle is hollow: its centre shows the (white) field.
        assert_eq!(count_dark(1.0, 0.0, 1), 0);
        // Nothing dark at the mirrored positions.
        assert_eq!(count_dark(-1.0, 0.0, r_mark + 2), 0);
        assert_eq!(count_dark(0.0, 1.0, r_mark + 2), 0);
        // Inside r_min and outside r_max the background is white.
        let (px, py) = disc_xy_to_pixel(0.0, 0.0, side, r1);
        assert_eq!(img.get_pixel(ox + px as u32, oy + py as u32).0, BG);
        // The zero field inside the disc is the map's near-white centre, not the background.
        let (px, py) = disc_xy_to_pixel(0.0, -2.0, side, r1);
        assert_eq!(
            img.get_pixel(ox + px as u32, oy + py as u32).0,
            diverging(0.0, 1.0)
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Field = cos(φ − φ0): the disc must be red towards φ0 and blue opposite, with
    /// φ counted anticlockwise from +x (so +y is up).
    #[test]
    fn disc_orientation_follows_the_field() {
        let dir = test_dir("frames-orient");
        let (nr, nphi, r0, r1) = (16, 64, 0.5, 3.0);
        let size = 400;
        for phi0 in [0.0, PI / 2.0] {
            let mut field = vec![0.0_f32; nr * nphi];
            for j in 0..nr {
                for i in 0..nphi {
                    let phi = (i as f64 + 0.5) * TAU / nphi as f64;
                    field[j * nphi + i] = (phi - phi0).cos() as f32;
                }
            }
            let frame = Frame {
                nr,
                nphi,
                r_min: r0,
                r_max: r1,
                field: &field,
                markers: &[],
                title: String::new(),
                range: Some(1.0),
            };
            let [polar, disc] = write_frames(&dir, "o", &frame, size).unwrap();
            let img = image::open(&disc).unwrap().to_rgb8();
            let title_h = (size / 20).max(30);
            let bar_region = (size / 8).max(100);
            let (aw, ah) = (size - bar_region - 16, size - title_h - 16);
            let side = aw.min(ah);
            let (ox, oy) = (8 + (aw - side) / 2, title_h + 8 + (ah - side) / 2);
            let at = |phi: f64| {
                let (px, py) = disc_xy_to_pixel(2.0 * phi.cos(), 2.0 * phi.sin(), side, r1);
                img.get_pixel(ox + px as u32, oy + py as u32).0
            };
            let (hot, cold) = (at(phi0), at(phi0 + PI));
            assert!(hot[0] > hot[2] + 50, "φ0={phi0}: {hot:?}");
            assert!(cold[2] > cold[0] + 50, "φ0={phi0}: {cold:?}");
            // Polar image: the column at φ0 is red, the one at φ0 + π blue (mid-height).
            let p = image::open(&polar).unwrap().to_rgb8();
            let bw = 800_u32.div_ceil(nphi as u32);
            let col = |phi: f64| {
                64 + ((phi / TAU * nphi as f64) as u32).min(nphi as u32 - 1) * bw + bw / 2
            };
            let y = 44 + (nr as u32 / 2) * bw.min(800_u32.div_ceil(nr as u32));
            let hot = p.get_pixel(col(phi0 + 0.01), y).0;
            let cold = p.get_pixel(col(phi0 + PI), y).0;
            assert!(
                hot[0] > hot[2] + 50 && cold[2] > cold[0] + 50,
                "{hot:?} {cold:?}"
            );
        }
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn bad_frames_are_refused() {
        let dir = test_dir("frames-bad");
        let field = vec![0.0_f32; 10];
        let mk = |range| Frame {
            nr: 3,
            nphi: 4,
            r_min: 0.5,
            r_max: 2.0,
            field: &field,
            markers: &[],
            title: "x".into(),
            range,
        };
        assert!(write_frames(&dir, "a", &mk(None), 400).is_err()); // 10 ≠ 12
        let field12 = vec![0.0_f32; 12];
        let ok = Frame {
            field: &field12,
            ..mk(None)
        };
        assert!(write_frames(
            &dir,
            "b",
            &Frame {
                range: Some(0.0),
                ..ok.clone()
            },
            400
        )
        .is_err());
        assert!(write_frames(&dir, "c", &ok, 50).is_err());
        assert!(write_frames(&dir, "d", &ok, 400).is_ok());
        std::fs::remove_dir_all(&dir).ok();
    }
}
