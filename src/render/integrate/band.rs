//! A band of image rows, the unit both integrators render in parallel:
//! its camera samples (`band_camera_samples`, pixel-major then
//! sample-minor, the same positions for both), the splat of their radiance
//! through the reconstruction filter into accumulators that reach one row
//! beyond the band (`splat_band`), and the sum of the bands in band order
//! (`resolve_film` gathers them into a [`Film`], [`Film::resolve`] sums
//! them), so the bytes never depend on the thread count. A render may own
//! only some bands (`options::ShardSelection`): its film holds their exact
//! accumulators, and the films of all shards, resolved together, give the
//! same bytes as the whole render.
//!
//! An adaptive pass (`RenderContext::adaptive` set, `integrate::adaptive`)
//! gives samples only to the pixels still sampling, each the pass's
//! `samples_per_pixel`, in the same order, sample k of a pixel to
//! half-image k mod 2 (each half stratified on its own, across rounds:
//! `adaptive_offset`),
//! and keeps each sample's splat apart by its *source* pixel: per sampling
//! pixel, per half, the tent-weighted sums of the 3×3 pixels it reaches
//! (`splat_by_source`, [`SOURCE_SLOTS`] per pixel). A plain splat would
//! weight a pixel towards the neighbours that got more samples, so pixels
//! stopping at different counts would converge to a different image;
//! `integrate::adaptive` divides each source's sums by its sample count
//! instead, so every pixel converges to the fixed-spp render's value, and
//! keeps the splat's reuse of a sample by four pixels (sampling the filter
//! per pixel, the alternative, needs about 2.25 times the samples for the
//! same noise on a smooth region).

use super::options::RenderStats;
use super::shade::{AdaptivePass, RenderContext};
use crate::render::film::{Filter, Image, PixelStrata, mix64};
use glam::{Vec3, Vec4};

/// Rows per parallel work item. Four rows of 512 pixels at 16 spp is a
/// 32 k-ray wavefront: big enough for full texture batches per material,
/// small enough that 2 threads get 128 items to balance.
pub const BAND_ROWS: u32 = 4;

/// A camera sample: where it lies on the film and what it has gathered.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CameraSample {
    pub film_x: f32,
    pub film_y: f32,
    pub radiance: Vec3,
}

pub(crate) struct BandResult {
    accumulators: BandAccumulators,
    /// An adaptive pass's per-source sums (`splat_by_source`); empty otherwise.
    source_slots: Vec<Vec4>,
    stats: RenderStats,
}

/// Per sampling pixel of an adaptive pass: for each half, the sums
/// (Σ w·r, Σ w·g, Σ w·b, Σ w) its samples add to each of the 3×3 pixels
/// around it, row-major from (−1, −1).
pub(crate) const SOURCE_SLOTS: usize = 18;

/// One band's film accumulators: the filter-weighted sums of every pixel
/// its samples reach, its own rows and `radius` rows either side.
#[derive(Clone, Debug, PartialEq)]
pub struct BandAccumulators {
    /// The band's index: its first own row is `index * BAND_ROWS`.
    pub index: u32,
    /// First image row the accumulators cover (may be -radius).
    pub first_row: i64,
    pub rows: u32,
    /// Per pixel (Σ w·r, Σ w·g, Σ w·b, Σ w): one SIMD multiply-add per
    /// target pixel; lane for lane the same f32 operations as separate
    /// colour and weight sums.
    pub weighted_sums: Vec<Vec4>,
}

/// The bands of an image `height` rows tall.
pub fn band_count(height: u32) -> u32 {
    height.div_ceil(BAND_ROWS)
}

/// The indices of the bands `context` renders, in band order.
pub(crate) fn selected_bands(context: &RenderContext) -> Vec<u32> {
    (0..band_count(context.height))
        .filter(|&band| context.shard.is_none_or(|shard| shard.owns(band)))
        .collect()
}

/// The accumulators of some or all bands of an image, in band order.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    width: u32,
    height: u32,
    filter_radius: u32,
    bands: Vec<BandAccumulators>,
    /// An adaptive pass's [`SOURCE_SLOTS`] per sampling pixel, in pixel
    /// order; empty otherwise.
    source_slots: Vec<Vec4>,
}

/// Why a set of bands is not a film.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FilmError {
    /// The same band twice.
    Duplicate(u32),
    /// A band whose index, rows or sums do not fit the image.
    Shape(u32),
}

impl std::fmt::Display for FilmError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FilmError::Duplicate(band) => write!(f, "band {band} is given twice"),
            FilmError::Shape(band) => write!(f, "band {band} does not fit the image"),
        }
    }
}

impl std::error::Error for FilmError {}

impl Film {
    /// A film from bands in any order; each must have the rows and sums
    /// its index has in an image of this size and filter radius.
    pub fn from_bands(
        width: u32,
        height: u32,
        filter_radius: u32,
        mut bands: Vec<BandAccumulators>,
    ) -> Result<Film, FilmError> {
        bands.sort_by_key(|band| band.index);
        for pair in bands.windows(2) {
            if pair[0].index == pair[1].index {
                return Err(FilmError::Duplicate(pair[0].index));
            }
        }
        for band in &bands {
            let own_rows = BAND_ROWS.min(height.saturating_sub(band.index * BAND_ROWS));
            let fits = band.index < band_count(height)
                && band.first_row == (band.index * BAND_ROWS) as i64 - filter_radius as i64
                && band.rows == own_rows + 2 * filter_radius
                && band.weighted_sums.len() as u64 == band.rows as u64 * width as u64;
            if !fits {
                return Err(FilmError::Shape(band.index));
            }
        }
        Ok(Film {
            width,
            height,
            filter_radius,
            bands,
            source_slots: Vec::new(),
        })
    }

    /// An adaptive pass's per-source sums ([`SOURCE_SLOTS`] per sampling
    /// pixel, in pixel order).
    pub(crate) fn source_slots(&self) -> &[Vec4] {
        &self.source_slots
    }

    pub fn width(&self) -> u32 {
        self.width
    }

    pub fn height(&self) -> u32 {
        self.height
    }

    pub fn filter_radius(&self) -> u32 {
        self.filter_radius
    }

    /// The bands, in band order.
    pub fn bands(&self) -> &[BandAccumulators] {
        &self.bands
    }

    pub fn into_bands(self) -> Vec<BandAccumulators> {
        self.bands
    }

    /// Sums the bands in band order (fixed, whatever the thread count or
    /// the shards they came from) and normalises by the filter weights;
    /// pixels no band reached are black.
    pub fn resolve(&self) -> Image {
        self.sums().to_image()
    }

    /// The bands summed in band order (fixed, whatever the thread count or
    /// the shards they came from), before normalisation.
    pub(crate) fn sums(&self) -> FilmSums {
        let width = self.width as usize;
        let height = self.height as i64;
        let mut weighted_sums = vec![Vec4::ZERO; width * self.height as usize];
        for band in &self.bands {
            for row in 0..band.rows as i64 {
                let image_row = band.first_row + row;
                if image_row < 0 || image_row >= height {
                    continue;
                }
                let source = row as usize * width;
                let target = image_row as usize * width;
                for x in 0..width {
                    weighted_sums[target + x] += band.weighted_sums[source + x];
                }
            }
        }
        FilmSums {
            width: self.width,
            height: self.height,
            weighted_sums,
        }
    }
}

/// Fills `samples` with the band's camera samples, pixel-major then
/// sample-minor (the order both integrators and the splat rely on).
pub(crate) fn band_camera_samples(
    context: &RenderContext,
    first_row: u32,
    last_row: u32,
    samples: &mut Vec<CameraSample>,
) {
    let width = context.width;
    let spp = context.samples_per_pixel;
    let strata = PixelStrata::new(spp);
    let seed = context.seed;
    samples.clear();
    if let Some(pass) = &context.adaptive {
        // An adaptive pass: a separate loop, so the fixed-spp one is unchanged.
        for pixel_y in first_row..last_row {
            for pixel_x in 0..width {
                if !pass.active[(pixel_y * width + pixel_x) as usize] {
                    continue;
                }
                for sample_in_pixel in 0..spp {
                    let (offset_x, offset_y) =
                        adaptive_offset(pass, pixel_x, pixel_y, sample_in_pixel);
                    samples.push(CameraSample {
                        film_x: pixel_x as f32 + offset_x,
                        film_y: pixel_y as f32 + offset_y,
                        radiance: Vec3::ZERO,
                    });
                }
            }
        }
        return;
    }
    samples.reserve(((last_row - first_row) * width * spp) as usize);
    // Every pixel's sample `i` shares this part of its key.
    let sample_hashes: Vec<u64> = (0..spp).map(PixelStrata::sample_hash).collect();
    for pixel_y in first_row..last_row {
        for pixel_x in 0..width {
            strata.pixel_offsets((seed, pixel_x, pixel_y), &sample_hashes, |x, y| {
                samples.push(CameraSample {
                    film_x: pixel_x as f32 + x,
                    film_y: pixel_y as f32 + y,
                    radiance: Vec3::ZERO,
                })
            });
        }
    }
}

/// `x.floor() as i64` without the libm call for the film's non-negative
/// coordinates: truncation is the floor there (baseline x86-64 has no
/// SSE4.1 `roundss`, so `floor` is a function call per sample).
#[inline]
fn floor_to_i64(x: f32) -> i64 {
    if x >= 0.0 { x as i64 } else { x.floor() as i64 }
}

/// The tent filter's splat of one sample: of the 3×3 pixels around the
/// sample's own, only the 2×2 whose centres lie within one pixel of it on
/// both axes can get a non-zero weight (the pair per axis is the own pixel
/// and the neighbour on the side of the centre the sample lies), so only
/// those four are visited. Each weight is the same `axis_weight`
/// expression of the same target pixel as the general loop's, and the
/// targets are summed in the same sample order, so the film is the same to
/// the bit; the general loop's other five pixels always had weight 0
/// (`film − (p ± 1.5)` rounds to |d| ≥ 1 on the far side, exactly).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn splat_tent(
    film_x: f32,
    film_y: f32,
    pixel_x: i64,
    pixel_y: i64,
    radiance_and_one: Vec4,
    width: i64,
    accumulator_first_row: i64,
    weighted_sums: &mut [Vec4],
) {
    let filter = Filter::Tent;
    // The first pixel of the pair on each axis, and the pair's two
    // factors; the own pixel's offset `d` is one of the two.
    let pair = |film: f32, pixel: i64| -> (i64, [f32; 2]) {
        let d = film - (pixel as f32 + 0.5);
        if d < 0.0 {
            let first = pixel - 1;
            (
                first,
                [
                    filter.axis_weight(film - (first as f32 + 0.5)),
                    filter.axis_weight(d),
                ],
            )
        } else {
            (
                pixel,
                [
                    filter.axis_weight(d),
                    filter.axis_weight(film - ((pixel + 1) as f32 + 0.5)),
                ],
            )
        }
    };
    let (first_x, [weight_x0, weight_x1]) = pair(film_x, pixel_x);
    let (first_y, [weight_y0, weight_y1]) = pair(film_y, pixel_y);
    // A zero factor makes its products zero, skipped below as the row
    // and column loops skipped them (rows always fit the accumulator).
    let start = (first_y - accumulator_first_row) * width + first_x;
    let mut add = |target: i64, weight: f32| {
        if weight > 0.0 {
            weighted_sums[target as usize] += radiance_and_one * weight;
        }
    };
    if first_x >= 0 && first_x + 1 < width {
        add(start, weight_x0 * weight_y0);
        add(start + 1, weight_x1 * weight_y0);
        add(start + width, weight_x0 * weight_y1);
        add(start + width + 1, weight_x1 * weight_y1);
        return;
    }
    // A pair reaching past the image's first or last column.
    for (row, weight_y) in [(0, weight_y0), (width, weight_y1)] {
        for (column, weight_x) in [(0, weight_x0), (1, weight_x1)] {
            if (0..width).contains(&(first_x + column)) {
                add(start + row + column, weight_x * weight_y);
            }
        }
    }
}

/// Widest filter footprint, in pixels per axis, `splat_band` handles.
const MAX_SPLAT_DIAMETER: usize = 7;

/// Counts a NaN or ∞ sample and replaces it by black, so none reaches the
/// film silently.
#[inline]
fn drop_non_finite(sample: &mut CameraSample, stats: &mut RenderStats) {
    // One vector test for the common case: r · 0 is ±0 in every lane
    // exactly when every component is finite (∞ · 0 and NaN are NaN).
    let radiance = Vec4::from((sample.radiance, 0.0));
    if (radiance * 0.0).cmpeq(Vec4::ZERO).all() {
        return;
    }
    if sample.radiance.is_nan() {
        stats.nan_samples += 1;
        sample.radiance = Vec3::ZERO;
    } else if !sample.radiance.is_finite() {
        stats.infinite_samples += 1;
        sample.radiance = Vec3::ZERO;
    }
}

/// Point `index` of the (0, 2)-sequence in base 2 (Sobol's first two
/// dimensions), as 32-bit fractions: every prefix of 2^m points has one
/// point in each dyadic box of area 2^−m, and other prefixes are nearly
/// as even.
fn sobol_02(index: u32) -> (u32, u32) {
    let (mut y, mut direction, mut bits) = (0u32, 1u32 << 31, index);
    while bits != 0 {
        if bits & 1 != 0 {
            y ^= direction;
        }
        direction ^= direction >> 1;
        bits >>= 1;
    }
    (index.reverse_bits(), y)
}

/// The offset in its pixel of sample `sample_in_pixel` of an adaptive
/// pass: each half-image of a pixel walks its own randomly shifted
/// (0, 2)-sequence (an XOR of keyed bits, which keeps the strata and
/// makes every point uniform), continuing from round to round, so a
/// pixel's samples stay stratified however many rounds it gets, as a
/// fixed render's grid is.
fn adaptive_offset(
    pass: &AdaptivePass,
    pixel_x: u32,
    pixel_y: u32,
    sample_in_pixel: u32,
) -> (f32, f32) {
    let half = sample_in_pixel % 2;
    let shift = mix64(
        pass.strata_key
            ^ 0x000f_f5e7
            ^ ((pixel_y as u64) << 33 | (pixel_x as u64) << 1 | half as u64),
    );
    let (x, y) = sobol_02(pass.half_samples_before + sample_in_pixel / 2);
    // The top 24 bits: exact in f32, below 1.
    let unit = |bits: u32| (bits >> 8) as f32 / (1u32 << 24) as f32;
    (unit(x ^ shift as u32), unit(y ^ (shift >> 32) as u32))
}

/// An adaptive pass's splat: per sampling pixel of the band (in pixel
/// order, `samples_per_pixel` samples each, sample k in half k mod 2) its
/// [`SOURCE_SLOTS`] sums, with the filter's weights, targets outside the
/// image left out.
fn splat_by_source(
    context: &RenderContext,
    active: &[bool],
    first_row: u32,
    last_row: u32,
    samples: &mut [CameraSample],
    mut stats: RenderStats,
) -> BandResult {
    let (width, height) = (context.width as i64, context.height as i64);
    let spp = context.samples_per_pixel as usize;
    let mut source_slots = vec![Vec4::ZERO; samples.len() / spp.max(1) * SOURCE_SLOTS];
    let pixels =
        (first_row as i64 * width..last_row as i64 * width).filter(|&index| active[index as usize]);
    let filter = context.filter;
    for (pixel, (slots, pixel_samples)) in pixels.zip(
        source_slots
            .chunks_mut(SOURCE_SLOTS)
            .zip(samples.chunks_mut(spp)),
    ) {
        let (pixel_x, pixel_y) = (pixel % width, pixel / width);
        // Targets outside the image get nothing (as the fixed splat clips).
        let inside = |pixel: i64, size: i64| [pixel > 0, true, pixel + 1 < size];
        let (inside_x, inside_y) = (inside(pixel_x, width), inside(pixel_y, height));
        let (centre_x, centre_y) = (pixel_x as f32 + 0.5, pixel_y as f32 + 0.5);
        for (sample_in_pixel, sample) in pixel_samples.iter_mut().enumerate() {
            drop_non_finite(sample, &mut stats);
            let radiance_and_one = sample.radiance.extend(1.0);
            // Both filters are separable and reach at most the 3×3.
            let axis = |offset: f32, inside: [bool; 3]| -> [f32; 3] {
                let weight = |d: f32, inside: bool| {
                    if inside {
                        filter.axis_weight(offset - d)
                    } else {
                        0.0
                    }
                };
                [
                    weight(-1.0, inside[0]),
                    weight(0.0, inside[1]),
                    weight(1.0, inside[2]),
                ]
            };
            let weights_x = axis(sample.film_x - centre_x, inside_x);
            let weights_y = axis(sample.film_y - centre_y, inside_y);
            let half = &mut slots[(sample_in_pixel % 2) * 9..][..9];
            for (row, &weight_y) in half.chunks_mut(3).zip(&weights_y) {
                if weight_y <= 0.0 {
                    continue;
                }
                for (slot, &weight_x) in row.iter_mut().zip(&weights_x) {
                    let weight = weight_x * weight_y;
                    if weight > 0.0 {
                        *slot += radiance_and_one * weight;
                    }
                }
            }
        }
    }
    let radius = context.filter.pixel_radius() as u32;
    let rows = last_row - first_row;
    BandResult {
        accumulators: BandAccumulators {
            index: first_row / BAND_ROWS,
            first_row: first_row as i64 - radius as i64,
            rows: rows + 2 * radius,
            weighted_sums: vec![Vec4::ZERO; (rows + 2 * radius) as usize * width as usize],
        },
        source_slots,
        stats,
    }
}

pub(crate) fn splat_band(
    context: &RenderContext,
    first_row: u32,
    last_row: u32,
    samples: &mut [CameraSample],
    mut stats: RenderStats,
) -> BandResult {
    if let Some(pass) = &context.adaptive {
        return splat_by_source(context, &pass.active, first_row, last_row, samples, stats);
    }
    let width = context.width as i64;
    let radius = context.filter.pixel_radius() as i64;
    let accumulator_first_row = first_row as i64 - radius;
    let accumulator_rows = (last_row - first_row) + 2 * radius as u32;
    let mut weighted_sums = vec![Vec4::ZERO; (accumulator_rows as i64 * width) as usize];
    let diameter = (2 * radius + 1) as usize;
    assert!(diameter <= MAX_SPLAT_DIAMETER, "filter radius {radius}");
    let filter = context.filter;
    // The samples are pixel-major (`band_camera_samples`): each chunk of
    // `spp` is one pixel's, in row order.
    let spp = context.samples_per_pixel as usize;
    assert_eq!(
        samples.len(),
        (last_row - first_row) as usize * width as usize * spp,
        "a band's camera samples"
    );
    let pixels = (first_row as i64..last_row as i64).flat_map(|y| (0..width).map(move |x| (x, y)));
    for (pixel_samples, (own_x, own_y)) in samples.chunks_mut(spp).zip(pixels) {
        for sample in pixel_samples {
            drop_non_finite(sample, &mut stats);
            let radiance_and_one = sample.radiance.extend(1.0);
            if filter == Filter::Tent {
                // The own pixel stands for floor(film): film = own + offset
                // with the offset in [0, 1) rounds into [own, own + 1], where
                // the tent's pair (and so every weight) is the floor's.
                splat_tent(
                    sample.film_x,
                    sample.film_y,
                    own_x,
                    own_y,
                    radiance_and_one,
                    width,
                    accumulator_first_row,
                    &mut weighted_sums,
                );
                continue;
            }
            let pixel_x = floor_to_i64(sample.film_x);
            let pixel_y = floor_to_i64(sample.film_y);
            // Both filters are separable, w(dx, dy) = w_x(dx) w_y(dy): the
            // 2r + 1 factors of each axis are computed once per sample and
            // their products are exactly `Filter::weight`'s, so the film is
            // the same as with the 2D weight per target pixel. A zero factor
            // makes the product zero, which the 2D loop skipped too.
            let mut weights_x = [0.0f32; MAX_SPLAT_DIAMETER];
            let mut weights_y = [0.0f32; MAX_SPLAT_DIAMETER];
            for offset in 0..diameter {
                let delta = offset as i64 - radius;
                weights_x[offset] =
                    filter.axis_weight(sample.film_x - ((pixel_x + delta) as f32 + 0.5));
                weights_y[offset] =
                    filter.axis_weight(sample.film_y - ((pixel_y + delta) as f32 + 0.5));
            }
            // Columns clipped to the image (rows always fit the accumulator).
            let first_x = (pixel_x - radius).max(0);
            let last_x = (pixel_x + radius).min(width - 1);
            if first_x > last_x {
                continue;
            }
            let columns = (last_x - first_x + 1) as usize;
            let first_column_offset = (first_x - (pixel_x - radius)) as usize;
            let weights_x = &weights_x[first_column_offset..first_column_offset + columns];
            for (row_offset, &weight_y) in weights_y[..diameter].iter().enumerate() {
                if weight_y <= 0.0 {
                    continue;
                }
                let target_y = pixel_y - radius + row_offset as i64;
                let row_start = ((target_y - accumulator_first_row) * width + first_x) as usize;
                let sum_row = &mut weighted_sums[row_start..row_start + columns];
                for (sum, &weight_x) in sum_row.iter_mut().zip(weights_x) {
                    let weight = weight_x * weight_y;
                    if weight <= 0.0 {
                        continue;
                    }
                    *sum += radiance_and_one * weight;
                }
            }
        }
    }
    BandResult {
        accumulators: BandAccumulators {
            index: first_row / BAND_ROWS,
            first_row: accumulator_first_row,
            rows: accumulator_rows,
            weighted_sums,
        },
        source_slots: Vec::new(),
        stats,
    }
}

/// The film before normalisation: per pixel (Σ w·r, Σ w·g, Σ w·b, Σ w),
/// row-major, so renders of disjoint sample sets can be added
/// (`integrate::adaptive` adds its passes into two half-images).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FilmSums {
    pub width: u32,
    pub height: u32,
    pub weighted_sums: Vec<Vec4>,
}

impl FilmSums {
    /// Each pixel's weighted mean (black where no sample reached it).
    pub fn to_image(&self) -> Image {
        let pixels = self
            .weighted_sums
            .iter()
            .map(|&sum| {
                let weight = sum.w;
                if weight > 0.0 {
                    sum.truncate() / weight
                } else {
                    Vec3::ZERO
                }
            })
            .collect();
        Image {
            width: self.width,
            height: self.height,
            pixels,
        }
    }
}

/// Gathers the bands (in band order) into the render's film, and sums
/// their statistics.
pub(crate) fn resolve_film(context: &RenderContext, bands: Vec<BandResult>) -> (Film, RenderStats) {
    let mut stats = RenderStats::default();
    let mut accumulators = Vec::with_capacity(bands.len());
    let mut source_slots = Vec::new();
    for band in bands {
        stats.accumulate(&band.stats);
        accumulators.push(band.accumulators);
        source_slots.extend_from_slice(&band.source_slots);
    }
    let mut film = Film::from_bands(
        context.width,
        context.height,
        context.filter.pixel_radius() as u32,
        accumulators,
    )
    .expect("the integrators render each selected band once, with its own rows");
    film.source_slots = source_slots;
    (film, stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::film::SampleRng;

    /// The tent splat's 2×2 visit adds, to every pixel, the same f32 sums
    /// as the 3×3 loop over `Filter::weight`'s separable factors, bit for
    /// bit: samples on pixel edges and centres, jittered ones, and the
    /// image's first and last columns.
    #[test]
    fn tent_splat_visits_two_by_two_and_matches_the_three_by_three_loop() {
        let (width, rows) = (5i64, 4i64);
        let first_row = -1i64;
        let mut fast = vec![Vec4::ZERO; (width * rows) as usize];
        let mut reference = fast.clone();
        let mut rng = SampleRng::new(3, 1, 2, 0, 0);
        let mut films: Vec<(f32, f32)> =
            vec![(0.0, 0.0), (0.5, 0.5), (4.999_999_5, 1.5), (2.0, 1.0)];
        for _ in 0..400 {
            films.push((rng.next_f32() * 5.0, rng.next_f32() * 2.0));
        }
        for (index, &(film_x, film_y)) in films.iter().enumerate() {
            let radiance = Vec4::new(index as f32 * 0.1, 1.0 / (index + 1) as f32, 0.3, 1.0);
            let (pixel_x, pixel_y) = (floor_to_i64(film_x), floor_to_i64(film_y));
            splat_tent(
                film_x, film_y, pixel_x, pixel_y, radiance, width, first_row, &mut fast,
            );
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (x, y) = (pixel_x + dx, pixel_y + dy);
                    let weight = Filter::Tent.axis_weight(film_x - (x as f32 + 0.5))
                        * Filter::Tent.axis_weight(film_y - (y as f32 + 0.5));
                    if weight > 0.0 && (0..width).contains(&x) {
                        reference[((y - first_row) * width + x) as usize] += radiance * weight;
                    }
                }
            }
        }
        let bits = |sums: &[Vec4]| -> Vec<[u32; 4]> {
            sums.iter()
                .map(|s| s.to_array().map(f32::to_bits))
                .collect()
        };
        assert_eq!(bits(&fast), bits(&reference));
        assert!(fast.iter().any(|s| s.w > 0.0));
    }

    /// `splat_band` passes a sample's own pixel, not floor(film): on a
    /// sample that rounded up onto the next pixel's edge the two differ by
    /// one, and the splat is the same to the bit.
    #[test]
    fn tent_splat_from_the_own_pixel_is_the_floors() {
        let (width, first_row) = (6i64, -1i64);
        for film in [
            (1.0f32, 1.0f32),
            (3.0, 2.0),
            (5.0, 1.0),
            (2.0, 0.5),
            (0.25, 2.0),
        ] {
            let mut from_floor = vec![Vec4::ZERO; (width * 4) as usize];
            let mut from_own = from_floor.clone();
            let radiance = Vec4::new(0.3, 0.7, 1.9, 1.0);
            let (floor_x, floor_y) = (floor_to_i64(film.0), floor_to_i64(film.1));
            // The own pixel one less on an edge (the sample rounded up).
            let own = |f: f32, floor: i64| if f == floor as f32 { floor - 1 } else { floor };
            splat_tent(
                film.0,
                film.1,
                floor_x,
                floor_y,
                radiance,
                width,
                first_row,
                &mut from_floor,
            );
            let (own_x, own_y) = (own(film.0, floor_x), own(film.1, floor_y));
            splat_tent(
                film.0,
                film.1,
                own_x,
                own_y,
                radiance,
                width,
                first_row,
                &mut from_own,
            );
            let bits = |sums: &[Vec4]| -> Vec<[u32; 4]> {
                sums.iter()
                    .map(|s| s.to_array().map(f32::to_bits))
                    .collect()
            };
            assert_eq!(bits(&from_own), bits(&from_floor), "film {film:?}");
        }
    }
}
