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
//! An adaptive pass (`RenderContext::active_pixels` set, `integrate::adaptive`)
//! gives samples only to the pixels still sampling, each the pass's
//! `samples_per_pixel`, in the same order, and filters by importance
//! sampling instead of splatting: a sample's film position is drawn from
//! the filter around its pixel's centre (the tent's inverse CDF applied to
//! the stratified offset) and it counts for its own pixel only, with
//! weight 1 (`splat_own_pixels`). Splatting would weight a pixel towards
//! the neighbours that got more samples, so pixels stopping at different
//! counts would converge to a different image; with the filter sampled,
//! each pixel converges to the same filtered value as a fixed-spp render.

use super::options::RenderStats;
use super::shade::RenderContext;
use crate::render::film::{Filter, Image, PixelStrata};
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
    stats: RenderStats,
}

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
        })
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
    // Every pixel's sample `i` shares this part of its key.
    let sample_hashes: Vec<u64> = (0..spp).map(PixelStrata::sample_hash).collect();
    let seed = context.seed;
    samples.clear();
    if let Some(active) = &context.active_pixels {
        // An adaptive pass: a separate loop, so the fixed-spp one is unchanged.
        for pixel_y in first_row..last_row {
            for pixel_x in 0..width {
                if !active[(pixel_y * width + pixel_x) as usize] {
                    continue;
                }
                strata.pixel_offsets((seed, pixel_x, pixel_y), &sample_hashes, |x, y| {
                    samples.push(CameraSample {
                        film_x: pixel_x as f32 + 0.5 + context.filter.sample_offset(x),
                        film_y: pixel_y as f32 + 0.5 + context.filter.sample_offset(y),
                        radiance: Vec3::ZERO,
                    })
                });
            }
        }
        return;
    }
    samples.reserve(((last_row - first_row) * width * spp) as usize);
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

/// An adaptive pass's film: each sample, its position drawn from the filter
/// (`band_camera_samples`), adds to its own pixel with weight 1; the
/// samples are in the band's sampling pixels' order, `samples_per_pixel`
/// each.
fn splat_own_pixels(
    context: &RenderContext,
    active: &[bool],
    first_row: u32,
    last_row: u32,
    samples: &mut [CameraSample],
    mut stats: RenderStats,
) -> BandResult {
    let width = context.width as usize;
    // The film's band shape (its rows and `radius` rows either side, as
    // `splat_band` fills them); only the own rows receive samples here.
    let radius = context.filter.pixel_radius() as u32;
    let rows = last_row - first_row;
    let mut weighted_sums = vec![Vec4::ZERO; (rows + 2 * radius) as usize * width];
    let own_rows = &mut weighted_sums[radius as usize * width..(radius + rows) as usize * width];
    let pixels = &active[first_row as usize * width..last_row as usize * width];
    let spp = context.samples_per_pixel as usize;
    let mut own_samples = samples.chunks_mut(spp);
    for (sum, _) in own_rows
        .iter_mut()
        .zip(pixels)
        .filter(|(_, sampling)| **sampling)
    {
        let pixel_samples = own_samples.next().expect("spp samples per sampling pixel");
        for sample in pixel_samples {
            drop_non_finite(sample, &mut stats);
            *sum += sample.radiance.extend(1.0);
        }
    }
    BandResult {
        accumulators: BandAccumulators {
            index: first_row / BAND_ROWS,
            first_row: first_row as i64 - radius as i64,
            rows: rows + 2 * radius,
            weighted_sums,
        },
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
    if let Some(active) = &context.active_pixels {
        return splat_own_pixels(context, active, first_row, last_row, samples, stats);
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
    for band in bands {
        stats.accumulate(&band.stats);
        accumulators.push(band.accumulators);
    }
    let film = Film::from_bands(
        context.width,
        context.height,
        context.filter.pixel_radius() as u32,
        accumulators,
    )
    .expect("the integrators render each selected band once, with its own rows");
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
