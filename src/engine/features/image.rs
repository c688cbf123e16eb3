//! A single-channel floating-point image, the input of feature extraction.
//!
//! Pixel `(x, y)` covers the square `[x, x+1) × [y, y+1)` in the project's
//! pixel convention (origin at the top-left corner of the top-left pixel), so
//! its centre is at `(x + 0.5, y + 0.5)`.

use crate::engine::cmp::not_above;

/// A grey image, row-major, values nominally in `[0, 1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct GrayImage {
    width: usize,
    height: usize,
    data: Vec<f32>,
}

impl GrayImage {
    /// A black image.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            data: vec![0.0; width * height],
        }
    }

    /// Wraps row-major pixels; `None` if `data.len() != width * height`.
    pub fn from_vec(width: usize, height: usize, data: Vec<f32>) -> Option<Self> {
        (data.len() == width.checked_mul(height)?).then_some(Self { width, height, data })
    }

    /// From 8-bit pixels, mapped to `[0, 1]`.
    pub fn from_u8(width: usize, height: usize, data: &[u8]) -> Option<Self> {
        if data.len() != width.checked_mul(height)? {
            return None;
        }
        Some(Self {
            width,
            height,
            data: data.iter().map(|&v| v as f32 * (1.0 / 255.0)).collect(),
        })
    }

    /// A new image from a function of the pixel indices.
    pub fn from_fn(width: usize, height: usize, mut f: impl FnMut(usize, usize) -> f32) -> Self {
        let mut data = Vec::with_capacity(width * height);
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        Self { width, height, data }
    }

    /// Width, pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height, pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The pixels, row-major (`width × height`).
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// The pixels, row-major, to change in place.
    pub fn data_mut(&mut self) -> &mut [f32] {
        &mut self.data
    }

    /// The pixels, row-major, without a copy.
    pub fn into_vec(self) -> Vec<f32> {
        self.data
    }

    /// The pixel in column `x`, row `y` (panics outside the image).
    pub fn get(&self, x: usize, y: usize) -> f32 {
        self.data[y * self.width + x]
    }

    /// Row `y` (panics outside the image).
    pub fn row(&self, y: usize) -> &[f32] {
        &self.data[y * self.width..(y + 1) * self.width]
    }

    /// 8-bit pixels (clamped, rounded), e.g. to hand the same image to a peer.
    pub fn to_u8(&self) -> Vec<u8> {
        self.data
            .iter()
            .map(|&v| (v * 255.0).round().clamp(0.0, 255.0) as u8)
            .collect()
    }

    /// Rotated by 90° clockwise: source `(x, y)` goes to `(h - 1 - y, x)`.
    pub fn rotate90(&self) -> GrayImage {
        let (w, h) = (self.width, self.height);
        let mut out = vec![0.0f32; w * h];
        for y in 0..h {
            for x in 0..w {
                out[x * h + (h - 1 - y)] = self.data[y * w + x];
            }
        }
        GrayImage {
            width: h,
            height: w,
            data: out,
        }
    }

    /// Rotated by 180°.
    pub fn rotate180(&self) -> GrayImage {
        let mut data = self.data.clone();
        data.reverse();
        GrayImage {
            width: self.width,
            height: self.height,
            data,
        }
    }

    /// Rotated by 270° clockwise (90° counter-clockwise).
    pub fn rotate270(&self) -> GrayImage {
        self.rotate90().rotate180()
    }

    /// Mirrored left–right.
    pub fn flip_horizontal(&self) -> GrayImage {
        let mut data = self.data.clone();
        for row in data.chunks_exact_mut(self.width.max(1)) {
            row.reverse();
        }
        GrayImage {
            width: self.width,
            height: self.height,
            data,
        }
    }

    /// Mirrored top–bottom.
    pub fn flip_vertical(&self) -> GrayImage {
        let mut data = Vec::with_capacity(self.data.len());
        for y in (0..self.height).rev() {
            data.extend_from_slice(self.row(y));
        }
        GrayImage {
            width: self.width,
            height: self.height,
            data,
        }
    }

    /// Size after scaling by `factor`: each side rounded, at least 1.
    pub fn scaled_size(width: usize, height: usize, factor: f64) -> (usize, usize) {
        (
            ((width as f64 * factor).round() as usize).max(1),
            ((height as f64 * factor).round() as usize).max(1),
        )
    }

    /// Downscales by `factor` (≤ 1) with area averaging: output pixel `i`
    /// covers source interval `[i / factor, (i + 1) / factor)` exactly, so a
    /// point at `p` (pixel-corner coordinates) moves to `p * factor`, the
    /// same map as [`Intrinsics::scaled`](crate::engine::geometry::Intrinsics::scaled).
    /// Output sides are rounded ([`Self::scaled_size`]); a last row or column
    /// that would reach past the source is averaged over the part inside.
    /// A factor ≥ 1 returns a copy.
    pub fn downscale(&self, factor: f64) -> GrayImage {
        if not_above(1.0, factor) || self.width == 0 || self.height == 0 {
            return self.clone();
        }
        let (nw, nh) = Self::scaled_size(self.width, self.height, factor);
        let wx = area_weights(self.width, nw, factor);
        let wy = area_weights(self.height, nh, factor);
        // Horizontal pass: every source row to nw columns.
        let mut tmp = vec![0.0f32; nw * self.height];
        for y in 0..self.height {
            let src = self.row(y);
            let dst = &mut tmp[y * nw..(y + 1) * nw];
            for (d, (start, w)) in dst.iter_mut().zip(&wx) {
                *d = w.iter().zip(&src[*start..]).map(|(a, b)| a * b).sum();
            }
        }
        // Vertical pass: rows accumulated with weights (vectorises over x).
        let mut out = vec![0.0f32; nw * nh];
        for (oy, (start, w)) in wy.iter().enumerate() {
            let dst = &mut out[oy * nw..(oy + 1) * nw];
            for (k, &wk) in w.iter().enumerate() {
                let src = &tmp[(start + k) * nw..(start + k + 1) * nw];
                for (d, s) in dst.iter_mut().zip(src) {
                    *d += wk * s;
                }
            }
        }
        GrayImage {
            width: nw,
            height: nh,
            data: out,
        }
    }
}

/// One of the eight turns and mirrors of an image, numbered as the EXIF
/// orientation tag numbers them (1 = as stored, 6 = turned 90° clockwise to
/// be upright, …): what [`RowDownscaler`] applies while it downscales.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Orientation(u8);

impl Orientation {
    /// As stored.
    pub const IDENTITY: Orientation = Orientation(1);

    /// From an EXIF orientation number; anything outside 1–8 is the identity.
    pub fn from_exif(n: u8) -> Orientation {
        Orientation(if (1..=8).contains(&n) { n } else { 1 })
    }

    /// Whether the stored rows become the upright image's columns (5–8).
    pub fn transposes(self) -> bool {
        self.0 >= 5
    }

    /// Whether the stored x axis runs backwards in the upright image.
    fn reverses_x(self) -> bool {
        matches!(self.0, 2 | 3 | 7 | 8)
    }

    /// Whether the stored y axis runs backwards in the upright image.
    fn reverses_y(self) -> bool {
        matches!(self.0, 3 | 4 | 6 | 7)
    }

    /// The upright size of a stored `width × height` image.
    pub fn upright_size(self, width: usize, height: usize) -> (usize, usize) {
        if self.transposes() {
            (height, width)
        } else {
            (width, height)
        }
    }
}

/// [`GrayImage::downscale`] of an image turned upright by an
/// [`Orientation`], fed one stored row at a time, so that the full-size
/// image never exists: memory is the output (and one row), whatever the
/// input's size. The result covers the same source intervals as turning the
/// whole image first and then downscaling it (a point at `p` in upright
/// pixel-corner coordinates lands at `p * factor`); as stored (orientation
/// 1, or 2) it is bit-for-bit what `downscale` gives, and within float
/// rounding otherwise (the sums run in another order). A factor ≥ 1 keeps
/// the size (the turn still applies).
#[derive(Clone, Debug)]
pub struct RowDownscaler {
    width: usize,
    height: usize,
    orientation: Orientation,
    /// Output length along the stored x axis and along the stored y axis.
    nx: usize,
    ny: usize,
    /// Horizontal weights along the stored x axis (in its upright direction).
    wx: Vec<(usize, Vec<f32>)>,
    /// For each upright coordinate along the stored y axis: the outputs it
    /// adds to, with their weights, in output order.
    wy_of: Vec<Vec<(usize, f32)>>,
    /// `ny × nx` sums, rows along the stored y axis.
    acc: Vec<f32>,
    scratch: Vec<f32>,
    tmp: Vec<f32>,
    rows_seen: usize,
}

impl RowDownscaler {
    /// A downscaler of a stored `width × height` image by `factor`, turned
    /// upright by `orientation`; feed it the stored rows top to bottom.
    pub fn new(width: usize, height: usize, factor: f64, orientation: Orientation) -> RowDownscaler {
        let (uw, uh) = orientation.upright_size(width, height);
        let (nuw, nuh) = if factor < 1.0 && uw > 0 && uh > 0 {
            GrayImage::scaled_size(uw, uh, factor)
        } else {
            (uw, uh)
        };
        let f = if factor < 1.0 { factor } else { 1.0 };
        let (nx, ny) = if orientation.transposes() {
            (nuh, nuw)
        } else {
            (nuw, nuh)
        };
        let wx = area_weights(width, nx, f);
        let wy = area_weights(height, ny, f);
        let mut wy_of = vec![Vec::new(); height];
        for (o, (start, w)) in wy.iter().enumerate() {
            for (k, &wk) in w.iter().enumerate() {
                wy_of[start + k].push((o, wk));
            }
        }
        RowDownscaler {
            width,
            height,
            orientation,
            nx,
            ny,
            wx,
            wy_of,
            acc: vec![0.0; nx * ny],
            scratch: Vec::with_capacity(width),
            tmp: vec![0.0; nx],
            rows_seen: 0,
        }
    }

    /// The upright size of the result.
    pub fn output_size(&self) -> (usize, usize) {
        if self.orientation.transposes() {
            (self.ny, self.nx)
        } else {
            (self.nx, self.ny)
        }
    }

    /// Bytes this downscaler holds (its output and scratch), for memory budgets.
    pub fn bytes_for(width: usize, height: usize, factor: f64) -> u64 {
        let (nw, nh) = if factor < 1.0 && width > 0 && height > 0 {
            GrayImage::scaled_size(width, height, factor)
        } else {
            (width, height)
        };
        // The sums, the finished image (a transposed copy at worst) and the rows.
        (2 * nw * nh * 4 + 3 * width.max(height) * 4 + height * 32) as u64
    }

    /// The next stored row, top to bottom (`row.len()` must be the width).
    pub fn push_row(&mut self, row: &[f32]) {
        assert_eq!(row.len(), self.width, "a row of the stored width");
        assert!(self.rows_seen < self.height, "more rows than the height");
        let y = self.rows_seen;
        self.rows_seen += 1;
        let src: &[f32] = if self.orientation.reverses_x() {
            self.scratch.clear();
            self.scratch.extend(row.iter().rev());
            &self.scratch
        } else {
            row
        };
        for (d, (start, w)) in self.tmp.iter_mut().zip(&self.wx) {
            *d = w.iter().zip(&src[*start..]).map(|(a, b)| a * b).sum();
        }
        let c = if self.orientation.reverses_y() {
            self.height - 1 - y
        } else {
            y
        };
        let nx = self.nx;
        for &(o, wk) in &self.wy_of[c] {
            let dst = &mut self.acc[o * nx..(o + 1) * nx];
            for (d, s) in dst.iter_mut().zip(&self.tmp) {
                *d += wk * s;
            }
        }
    }

    /// Rows pushed so far.
    pub fn rows_seen(&self) -> usize {
        self.rows_seen
    }

    /// The upright, downscaled image; rows never pushed count as black.
    pub fn finish(self) -> GrayImage {
        let (nx, ny) = (self.nx, self.ny);
        if !self.orientation.transposes() {
            return GrayImage {
                width: nx,
                height: ny,
                data: self.acc,
            };
        }
        // acc[o][i]: upright (x = o, y = i).
        let mut data = vec![0.0f32; nx * ny];
        for o in 0..ny {
            for i in 0..nx {
                data[i * ny + o] = self.acc[o * nx + i];
            }
        }
        GrayImage {
            width: ny,
            height: nx,
            data,
        }
    }
}

/// For each output index: first source index and normalised overlap weights.
fn area_weights(n_src: usize, n_dst: usize, factor: f64) -> Vec<(usize, Vec<f32>)> {
    let inv = 1.0 / factor;
    (0..n_dst)
        .map(|i| {
            let a = i as f64 * inv;
            let b = ((i + 1) as f64 * inv).min(n_src as f64);
            let a = a.min(b - 1e-9).max(0.0);
            let first = a.floor() as usize;
            let last = (b.ceil() as usize).clamp(first + 1, n_src);
            let mut w: Vec<f64> = (first..last)
                .map(|s| (b.min(s as f64 + 1.0) - a.max(s as f64)).max(0.0))
                .collect();
            let total: f64 = w.iter().sum();
            if total <= 0.0 {
                w = vec![1.0];
            } else {
                w.iter_mut().for_each(|v| *v /= total);
            }
            (first, w.into_iter().map(|v| v as f32).collect())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The turn `orient` gives an EXIF orientation, as the io layer applies it.
    fn orient(img: &GrayImage, o: u8) -> GrayImage {
        match o {
            2 => img.flip_horizontal(),
            3 => img.rotate180(),
            4 => img.flip_vertical(),
            5 => img.rotate90().flip_horizontal(),
            6 => img.rotate90(),
            7 => img.rotate270().flip_horizontal(),
            8 => img.rotate270(),
            _ => img.clone(),
        }
    }

    #[test]
    fn row_downscaler_is_turn_then_downscale() {
        let img = GrayImage::from_fn(283, 131, |x, y| {
            ((x * 7 + y * 13) % 29) as f32 / 29.0 + (x as f32 * 0.01).sin()
        });
        for factor in [1.0, 0.5, 160.0 / 283.0, 0.37, 0.1] {
            for o in 1..=8u8 {
                let want = orient(&img, o).downscale(factor);
                let mut r = RowDownscaler::new(283, 131, factor, Orientation::from_exif(o));
                for y in 0..131 {
                    r.push_row(img.row(y));
                }
                assert_eq!(r.output_size(), (want.width(), want.height()), "o {o} f {factor}");
                let got = r.finish();
                assert_eq!((got.width(), got.height()), (want.width(), want.height()));
                let worst = got
                    .data()
                    .iter()
                    .zip(want.data())
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f32::max);
                assert!(worst < 1e-5, "orientation {o}, factor {factor}: off by {worst}");
                if o <= 2 {
                    assert_eq!(got, want, "as stored it is downscale itself, bit for bit");
                }
            }
        }
    }

    #[test]
    fn downscale_by_half_averages_blocks() {
        let img = GrayImage::from_fn(4, 2, |x, y| (x + 4 * y) as f32);
        let half = img.downscale(0.5);
        assert_eq!((half.width(), half.height()), (2, 1));
        assert!((half.get(0, 0) - (0.0 + 1.0 + 4.0 + 5.0) / 4.0).abs() < 1e-6);
        assert!((half.get(1, 0) - (2.0 + 3.0 + 6.0 + 7.0) / 4.0).abs() < 1e-6);
    }

    #[test]
    fn downscale_keeps_constant_and_maps_points_by_factor() {
        let img = GrayImage::from_fn(283, 212, |_, _| 0.25);
        let s = 160.0 / 283.0;
        let d = img.downscale(s);
        assert_eq!((d.width(), d.height()), (160, 120));
        assert!(d.data().iter().all(|&v| (v - 0.25).abs() < 1e-5));
        // A bright vertical edge at x = 100 (corner coordinates) lands at 100 * s.
        let img = GrayImage::from_fn(283, 212, |x, _| if x >= 100 { 1.0 } else { 0.0 });
        let d = img.downscale(s);
        let row = d.row(50);
        // Sum of the row = length of the bright part, in output pixels.
        let bright: f32 = row.iter().sum();
        assert!((bright as f64 - (283.0 - 100.0) * s).abs() < 1e-3, "{bright}");
    }
}
