//! Batch forms over structure-of-arrays slices: what the VM calls once per
//! instruction over a batch of lanes.
//!
//! Every batch function computes, lane by lane, exactly the scalar
//! function's operations (the same `#[inline(always)]` bodies), in loops the
//! compiler vectorises: table look-ups become gathers, the reference's
//! gradient selects become blends, `floor` becomes `roundps`. Each is
//! compiled three times — AVX2, SSE4.1 and portable — and picked at run time
//! with `is_x86_feature_detected!` (CI builds for generic x86-64, where
//! `floor` is a library call). No path uses fused multiply-add, and IEEE
//! add/mul/floor are exact-rounded everywhere, so **every path gives the
//! scalar result bit for bit** (tested in tests/noise_batch.rs).
//!
//! All slices of one call must have the same length (panics otherwise).
//! Fractal batches work in chunks of [`CHUNK_LANES`] lanes, octave by
//! octave, so a chunk's sums stay in registers or L1.

use super::basis::NoiseBasis;
use super::fractal::{
    FractalParams, OctavePlan, octave_plan, octave_term, reduce_integer_coordinate,
};
use super::gradient::{
    gradient_noise3_cubic_fade, gradient_noise4_cubic_fade, improved_noise3, improved_noise4,
};
use super::real::Real;
use super::value::{value_noise3_cubic, value_noise3_linear, value_noise4_linear};

/// Lanes per chunk in the fractal batch loops (a multiple of every SIMD
/// width: 16 f32 lanes = two AVX2 vectors, 64 = the VM's largest batch).
pub const CHUNK_LANES: usize = 64;

/// Which code path the batch functions take on this machine.
pub fn batch_dispatch_path() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            return "avx2";
        }
        if std::arch::is_x86_feature_detected!("sse4.1") {
            return "sse4.1";
        }
    }
    "portable"
}

/// Defines `pub fn $name<R: Real>(args)` whose body `$body` is compiled for
/// AVX2, SSE4.1 and the baseline target, dispatched at run time.
macro_rules! dispatched {
    (
        $(#[$meta:meta])*
        pub fn $name:ident<R: Real>($($arg:ident : $ty:ty),* $(,)?) $body:block
    ) => {
        $(#[$meta])*
        pub fn $name<R: Real>($($arg: $ty),*) {
            #[inline(always)]
            fn portable<R: Real>($($arg: $ty),*) $body

            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            fn with_avx2<R: Real>($($arg: $ty),*) {
                portable($($arg),*)
            }

            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "sse4.1")]
            fn with_sse41<R: Real>($($arg: $ty),*) {
                portable($($arg),*)
            }

            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 (checked just above).
                    return unsafe { with_avx2($($arg),*) };
                }
                if std::arch::is_x86_feature_detected!("sse4.1") {
                    // SAFETY: the CPU supports SSE4.1 (checked just above).
                    return unsafe { with_sse41($($arg),*) };
                }
            }
            portable($($arg),*)
        }
    };
}

#[inline(always)]
fn check_lengths(lengths: &[usize], out: usize) {
    for &len in lengths {
        assert_eq!(
            len, out,
            "noise batch: every input slice must have the output's length"
        );
    }
}

/// `out[i] = noise(xs[i], ys[i], zs[i])`, vectorisable.
#[inline(always)]
fn map3<R: Real>(noise: impl Fn(R, R, R) -> R, xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) {
    check_lengths(&[xs.len(), ys.len(), zs.len()], out.len());
    for (((o, &x), &y), &z) in out.iter_mut().zip(xs).zip(ys).zip(zs) {
        *o = noise(x, y, z);
    }
}

#[inline(always)]
fn map4<R: Real>(
    noise: impl Fn(R, R, R, R) -> R,
    xs: &[R],
    ys: &[R],
    zs: &[R],
    ts: &[R],
    out: &mut [R],
) {
    check_lengths(&[xs.len(), ys.len(), zs.len(), ts.len()], out.len());
    for ((((o, &x), &y), &z), &t) in out.iter_mut().zip(xs).zip(ys).zip(zs).zip(ts) {
        *o = noise(x, y, z, t);
    }
}

/// Runs the hand-vectorised AVX2 kernel (f32 × 8 or f64 × 4) over the
/// longest prefix it handles and returns that prefix's length (0 when the
/// CPU lacks AVX2). Bit-identical to the scalar function.
#[inline(always)]
fn improved_noise3_simd_prefix<R: Real>(xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        use core::any::TypeId;
        if std::arch::is_x86_feature_detected!("avx2") {
            if TypeId::of::<R>() == TypeId::of::<f32>() {
                // SAFETY: R is f32 (equal TypeIds), so reinterpreting the
                // slices is the identity; AVX2 is present (checked above).
                unsafe {
                    let cast = |s: &[R]| &*(s as *const [R] as *const [f32]);
                    let out = &mut *(out as *mut [R] as *mut [f32]);
                    return super::simd_x86::improved_noise3_f32_avx2(
                        cast(xs),
                        cast(ys),
                        cast(zs),
                        out,
                    );
                }
            }
            if TypeId::of::<R>() == TypeId::of::<f64>() {
                // SAFETY: as above, with R = f64.
                unsafe {
                    let cast = |s: &[R]| &*(s as *const [R] as *const [f64]);
                    let out = &mut *(out as *mut [R] as *mut [f64]);
                    return super::simd_x86::improved_noise3_f64_avx2(
                        cast(xs),
                        cast(ys),
                        cast(zs),
                        out,
                    );
                }
            }
        }
    }
    let _ = (xs, ys, zs, out);
    0
}

/// Improved noise over equal-length lanes: SIMD prefix, scalar remainder.
#[inline(always)]
fn improved_noise3_lanes<R: Real>(xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) {
    check_lengths(&[xs.len(), ys.len(), zs.len()], out.len());
    let done = improved_noise3_simd_prefix(xs, ys, zs, out);
    map3(
        improved_noise3,
        &xs[done..],
        &ys[done..],
        &zs[done..],
        &mut out[done..],
    );
}

dispatched! {
    /// Batch [`improved_noise3`].
    pub fn improved_noise3_batch<R: Real>(xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) {
        improved_noise3_lanes(xs, ys, zs, out)
    }
}

dispatched! {
    /// Batch [`improved_noise4`].
    pub fn improved_noise4_batch<R: Real>(xs: &[R], ys: &[R], zs: &[R], ts: &[R], out: &mut [R]) {
        map4(improved_noise4, xs, ys, zs, ts, out)
    }
}

dispatched! {
    /// Batch [`basis_noise3`].
    pub fn basis_noise3_batch<R: Real>(
        basis: NoiseBasis, xs: &[R], ys: &[R], zs: &[R], out: &mut [R]
    ) {
        match basis {
            NoiseBasis::ValueLinear => map3(value_noise3_linear, xs, ys, zs, out),
            NoiseBasis::ValueCubic => map3(value_noise3_cubic, xs, ys, zs, out),
            NoiseBasis::GradientCubicFade => map3(gradient_noise3_cubic_fade, xs, ys, zs, out),
            NoiseBasis::GradientQuintic => improved_noise3_lanes(xs, ys, zs, out),
        }
    }
}

dispatched! {
    /// Batch [`basis_noise4`].
    pub fn basis_noise4_batch<R: Real>(
        basis: NoiseBasis, xs: &[R], ys: &[R], zs: &[R], ts: &[R], out: &mut [R]
    ) {
        match basis {
            NoiseBasis::ValueLinear | NoiseBasis::ValueCubic => {
                map4(value_noise4_linear, xs, ys, zs, ts, out)
            }
            NoiseBasis::GradientCubicFade => map4(gradient_noise4_cubic_fade, xs, ys, zs, ts, out),
            NoiseBasis::GradientQuintic => map4(improved_noise4, xs, ys, zs, ts, out),
        }
    }
}

/// The lanes of one fractal batch call: coordinates, optional time and
/// optional footprints (None = footprint 0 for every lane).
struct FractalLanes<'a, R> {
    xs: &'a [R],
    ys: &'a [R],
    zs: &'a [R],
    ts: Option<&'a [R]>,
    footprints: Option<&'a [R]>,
}

/// One chunk (≤ CHUNK_LANES lanes) of a fractal sum, octave by octave:
/// scale the lanes' coordinates by the octave's frequency, evaluate the
/// noise over the chunk with `noise_lanes` (xs, ys, zs, ts, out), add each
/// lane's term. Per lane, the terms and their order are exactly the scalar
/// `fractal3/4`'s (same products `x * freq`, same `octave_term`).
#[inline(always)]
fn fractal_chunk<R: Real, const DIM4: bool>(
    noise_lanes: impl Fn(&[R], &[R], &[R], &[R], &mut [R]),
    lanes: &FractalLanes<'_, R>,
    params: &FractalParams,
    absolute: bool,
    out: &mut [R],
) {
    let len = out.len();
    debug_assert!(len <= CHUNK_LANES);
    let (xs, ys, zs) = (&lanes.xs[..len], &lanes.ys[..len], &lanes.zs[..len]);
    let ts = lanes.ts.map(|ts| &ts[..len]).unwrap_or(xs);
    let mut n_full = [params.max_octaves; CHUNK_LANES];
    let mut fade_weight = [R::ZERO; CHUNK_LANES];
    let mut octaves_needed = params.max_octaves;
    if let Some(footprints) = lanes.footprints {
        octaves_needed = 0;
        for lane in 0..len {
            let plan: OctavePlan<R> = octave_plan(footprints[lane], params);
            n_full[lane] = plan.n_full;
            fade_weight[lane] = plan.fade_weight;
            let lane_needs = plan.n_full + u32::from(plan.fade_weight > R::ZERO);
            octaves_needed = octaves_needed.max(lane_needs);
        }
    }
    let lacunarity = R::from_f64(params.lacunarity);
    let gain = R::from_f64(params.gain);
    let mean_abs = R::from_f64(if DIM4 {
        params.basis.mean_abs4()
    } else {
        params.basis.mean_abs()
    });
    let mut sums = [R::ZERO; CHUNK_LANES];
    let mut values = [R::ZERO; CHUNK_LANES];
    let mut scaled = [[R::ZERO; CHUNK_LANES]; 4];
    let sums = &mut sums[..len];
    let values = &mut values[..len];
    let n_full = &n_full[..len];
    let fade_weight = &fade_weight[..len];
    let mut freq = R::ONE;
    let mut amp = R::ONE;
    for octave in 0..params.max_octaves {
        if octave < octaves_needed {
            let [sx, sy, sz, st] = &mut scaled;
            for lane in 0..len {
                sx[lane] = reduce_integer_coordinate(xs[lane]) * freq;
                sy[lane] = reduce_integer_coordinate(ys[lane]) * freq;
                sz[lane] = reduce_integer_coordinate(zs[lane]) * freq;
                st[lane] = reduce_integer_coordinate(ts[lane]) * freq;
            }
            noise_lanes(&sx[..len], &sy[..len], &sz[..len], &st[..len], values);
        } else {
            values.fill(R::ZERO);
        }
        for lane in 0..len {
            let plan = OctavePlan {
                n_full: n_full[lane],
                fade_weight: fade_weight[lane],
            };
            sums[lane] += octave_term(octave, &plan, amp, values[lane], absolute, mean_abs);
        }
        freq *= lacunarity;
        amp *= gain;
    }
    out.copy_from_slice(sums);
}

/// Splits a batch into chunks and runs the basis-specialised chunk kernel.
#[inline(always)]
fn fractal_batch<R: Real, const DIM4: bool>(
    lanes: FractalLanes<'_, R>,
    params: &FractalParams,
    absolute: bool,
    out: &mut [R],
) {
    let n = out.len();
    let optional_len = |slice: Option<&[R]>| slice.map_or(n, <[R]>::len);
    check_lengths(
        &[
            lanes.xs.len(),
            lanes.ys.len(),
            lanes.zs.len(),
            optional_len(lanes.ts),
            optional_len(lanes.footprints),
        ],
        n,
    );
    for (chunk_idx, out_chunk) in out.chunks_mut(CHUNK_LANES).enumerate() {
        let start = chunk_idx * CHUNK_LANES;
        let end = start + out_chunk.len();
        let chunk = FractalLanes {
            xs: &lanes.xs[start..end],
            ys: &lanes.ys[start..end],
            zs: &lanes.zs[start..end],
            ts: lanes.ts.map(|ts| &ts[start..end]),
            footprints: lanes.footprints.map(|fps| &fps[start..end]),
        };
        // One kernel per basis, so the inner loops have no match.
        match (DIM4, params.basis) {
            (false, NoiseBasis::GradientQuintic) => fractal_chunk::<R, DIM4>(
                |x, y, z, _, o| improved_noise3_lanes(x, y, z, o),
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (false, NoiseBasis::GradientCubicFade) => fractal_chunk::<R, DIM4>(
                |x, y, z, _, o| map3(gradient_noise3_cubic_fade, x, y, z, o),
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (false, NoiseBasis::ValueLinear) => fractal_chunk::<R, DIM4>(
                |x, y, z, _, o| map3(value_noise3_linear, x, y, z, o),
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (false, NoiseBasis::ValueCubic) => fractal_chunk::<R, DIM4>(
                |x, y, z, _, o| map3(value_noise3_cubic, x, y, z, o),
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (true, NoiseBasis::GradientQuintic) => fractal_chunk::<R, DIM4>(
                |x, y, z, t, o| map4(improved_noise4, x, y, z, t, o),
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (true, NoiseBasis::GradientCubicFade) => fractal_chunk::<R, DIM4>(
                |x, y, z, t, o| map4(gradient_noise4_cubic_fade, x, y, z, t, o),
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (true, NoiseBasis::ValueLinear | NoiseBasis::ValueCubic) => fractal_chunk::<R, DIM4>(
                |x, y, z, t, o| map4(value_noise4_linear, x, y, z, t, o),
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
        }
    }
}

dispatched! {
    /// Batch [`turbulence3`](super::turbulence3).
    pub fn turbulence3_batch<R: Real>(
        xs: &[R], ys: &[R], zs: &[R], params: &FractalParams, out: &mut [R]
    ) {
        let lanes = FractalLanes { xs, ys, zs, ts: None, footprints: None };
        fractal_batch::<R, false>(lanes, params, true, out)
    }
}

dispatched! {
    /// Batch [`fbm3`](super::fbm3).
    pub fn fbm3_batch<R: Real>(
        xs: &[R], ys: &[R], zs: &[R], params: &FractalParams, out: &mut [R]
    ) {
        let lanes = FractalLanes { xs, ys, zs, ts: None, footprints: None };
        fractal_batch::<R, false>(lanes, params, false, out)
    }
}

dispatched! {
    /// Batch [`turbulence4`](super::turbulence4).
    pub fn turbulence4_batch<R: Real>(
        xs: &[R], ys: &[R], zs: &[R], ts: &[R], params: &FractalParams, out: &mut [R]
    ) {
        let lanes = FractalLanes { xs, ys, zs, ts: Some(ts), footprints: None };
        fractal_batch::<R, true>(lanes, params, true, out)
    }
}

dispatched! {
    /// Batch [`fbm4`](super::fbm4).
    pub fn fbm4_batch<R: Real>(
        xs: &[R], ys: &[R], zs: &[R], ts: &[R], params: &FractalParams, out: &mut [R]
    ) {
        let lanes = FractalLanes { xs, ys, zs, ts: Some(ts), footprints: None };
        fractal_batch::<R, true>(lanes, params, false, out)
    }
}

dispatched! {
    /// Batch [`turbulence3_bandlimited`](super::turbulence3_bandlimited).
    pub fn turbulence3_bandlimited_batch<R: Real>(
        xs: &[R], ys: &[R], zs: &[R], footprints: &[R], params: &FractalParams, out: &mut [R]
    ) {
        let lanes = FractalLanes { xs, ys, zs, ts: None, footprints: Some(footprints) };
        fractal_batch::<R, false>(lanes, params, true, out)
    }
}

dispatched! {
    /// Batch [`fbm3_bandlimited`](super::fbm3_bandlimited).
    pub fn fbm3_bandlimited_batch<R: Real>(
        xs: &[R], ys: &[R], zs: &[R], footprints: &[R], params: &FractalParams, out: &mut [R]
    ) {
        let lanes = FractalLanes { xs, ys, zs, ts: None, footprints: Some(footprints) };
        fractal_batch::<R, false>(lanes, params, false, out)
    }
}

dispatched! {
    /// Batch [`turbulence4_bandlimited`](super::turbulence4_bandlimited).
    pub fn turbulence4_bandlimited_batch<R: Real>(
        xs: &[R], ys: &[R], zs: &[R], ts: &[R], footprints: &[R], params: &FractalParams,
        out: &mut [R]
    ) {
        let lanes = FractalLanes { xs, ys, zs, ts: Some(ts), footprints: Some(footprints) };
        fractal_batch::<R, true>(lanes, params, true, out)
    }
}

dispatched! {
    /// Batch [`fbm4_bandlimited`](super::fbm4_bandlimited).
    pub fn fbm4_bandlimited_batch<R: Real>(
        xs: &[R], ys: &[R], zs: &[R], ts: &[R], footprints: &[R], params: &FractalParams,
        out: &mut [R]
    ) {
        let lanes = FractalLanes { xs, ys, zs, ts: Some(ts), footprints: Some(footprints) };
        fractal_batch::<R, true>(lanes, params, false, out)
    }
}
