//! Batch forms over structure-of-arrays slices: what the VM calls once per
//! instruction over a batch of lanes.
//!
//! Every batch function computes, lane by lane, exactly the scalar
//! function's operations (the same `#[inline(always)]` bodies), in loops the
//! compiler vectorises: table look-ups become gathers, the reference's
//! gradient selects become blends, `floor` becomes `roundps`. Each is
//! compiled three times — AVX2, SSE4.1 and portable — and picked at run time
//! with `is_x86_feature_detected!` (CI builds for generic x86-64, where
//! `floor` is a library call). On the AVX2 path, 3D and 4D noise of every
//! basis (f32 and f64; so also every fractal) run the hand-written kernels
//! of `simd_x86.rs` over the longest multiple of the vector width, the lane
//! loop over the rest, and so do the splines (`spline_x86.rs`). No
//! path uses fused multiply-add, and IEEE add/mul/floor are exact-rounded
//! everywhere, so **every path gives the scalar result bit for bit**
//! (tested in tests/noise_batch.rs, which forces each path through the
//! hidden hook [`force_batch_dispatch_path`]).
//!
//! All slices of one call must have the same length (panics otherwise).
//! Fractal batches work in chunks of [`CHUNK_LANES`] lanes, octave by
//! octave, so a chunk's sums stay in registers or L1.

use super::basis::{NoiseBasis, basis_kernel3, basis_kernel4};
use super::fractal::{
    BandLimitRule, BandLimiter, FractalParams, OctavePlan, octave_term, reduce_integer_coordinate,
    reduce_long_coordinate,
};
use super::gradient::{
    gradient_noise3_cubic_fade, gradient_noise4_cubic_fade, improved_noise3, improved_noise4,
};
use super::lattice::{Long, NoiseLattice};
use super::real::Real;
#[cfg(target_arch = "x86_64")]
use super::real::{lanes_as, lanes_as_mut};
use super::spline::SplineKind;
use super::value::{value_noise3_cubic, value_noise3_linear, value_noise4_linear};
use core::sync::atomic::{AtomicU8, Ordering};

/// Lanes per chunk in the fractal batch loops (a multiple of every SIMD
/// width: 16 f32 lanes = two AVX2 vectors, 64 = the VM's largest batch).
pub const CHUNK_LANES: usize = 64;

/// A code path of the batch functions (see the module comment).
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BatchDispatchPath {
    /// The baseline target's code (SSE2 on x86-64), no run-time features.
    Portable,
    /// The lane loops compiled with SSE4.1 (`roundps` floor).
    Sse41,
    /// The lane loops compiled with AVX2, plus the hand-written kernels of
    /// `simd_x86.rs`.
    Avx2,
    /// [`Self::Avx2`], with the 3D f32 kernel compiled for AVX-512VL too
    /// (32 registers: 16 lanes per iteration without spills).
    Avx512Vl,
}

impl BatchDispatchPath {
    /// The name [`batch_dispatch_path`] reports.
    pub fn name(self) -> &'static str {
        match self {
            BatchDispatchPath::Portable => "portable",
            BatchDispatchPath::Sse41 => "sse4.1",
            BatchDispatchPath::Avx2 => "avx2",
            BatchDispatchPath::Avx512Vl => "avx2+avx512vl",
        }
    }

    /// Whether this CPU can run the path.
    pub fn is_supported(self) -> bool {
        match self {
            BatchDispatchPath::Portable => true,
            #[cfg(target_arch = "x86_64")]
            BatchDispatchPath::Sse41 => std::arch::is_x86_feature_detected!("sse4.1"),
            #[cfg(target_arch = "x86_64")]
            BatchDispatchPath::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            BatchDispatchPath::Avx512Vl => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

/// The path forced by [`force_batch_dispatch_path`]: 0 = none (detect),
/// 1 + the `BatchDispatchPath` discriminant otherwise.
static FORCED_DISPATCH_PATH: AtomicU8 = AtomicU8::new(0);

/// Test hook: makes every batch function take `path` (None: the fastest
/// path the CPU has, the default), process-wide, so a test can check that
/// all paths agree bit for bit. Returns false and changes nothing when the
/// CPU cannot run `path`. Not for production use: the paths give identical
/// results, only their speed differs.
#[doc(hidden)]
pub fn force_batch_dispatch_path(path: Option<BatchDispatchPath>) -> bool {
    match path {
        None => FORCED_DISPATCH_PATH.store(0, Ordering::Relaxed),
        Some(path) if path.is_supported() => {
            FORCED_DISPATCH_PATH.store(1 + path as u8, Ordering::Relaxed)
        }
        Some(_) => return false,
    }
    true
}

/// The path the batch functions take now: the forced one, else the
/// fastest this CPU supports. (Two relaxed atomic loads; called once per
/// batch call, not per lane.)
#[inline(always)]
pub(crate) fn current_dispatch_path() -> BatchDispatchPath {
    match FORCED_DISPATCH_PATH.load(Ordering::Relaxed) {
        1 => return BatchDispatchPath::Portable,
        2 => return BatchDispatchPath::Sse41,
        3 => return BatchDispatchPath::Avx2,
        4 => return BatchDispatchPath::Avx512Vl,
        _ => {}
    }
    if BatchDispatchPath::Avx512Vl.is_supported() {
        BatchDispatchPath::Avx512Vl
    } else if BatchDispatchPath::Avx2.is_supported() {
        BatchDispatchPath::Avx2
    } else if BatchDispatchPath::Sse41.is_supported() {
        BatchDispatchPath::Sse41
    } else {
        BatchDispatchPath::Portable
    }
}

/// Which code path the batch functions take on this machine.
pub fn batch_dispatch_path() -> &'static str {
    current_dispatch_path().name()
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

            match current_dispatch_path() {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: the path is only chosen (detected or forced) when
                // the CPU supports AVX2 (Avx512Vl implies AVX2).
                BatchDispatchPath::Avx2 | BatchDispatchPath::Avx512Vl => unsafe {
                    with_avx2($($arg),*)
                },
                #[cfg(target_arch = "x86_64")]
                // SAFETY: as above, for SSE4.1.
                BatchDispatchPath::Sse41 => unsafe { with_sse41($($arg),*) },
                _ => portable($($arg),*),
            }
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

/// Runs the hand-vectorised AVX2 kernel of `basis` (f32 × 8 or f64 × 4)
/// over the longest prefix it handles and returns that prefix's length (0
/// when the path is not AVX2). Bit-identical to the scalar function, at the
/// points `(x, y, z) · freq` when `freq` is given.
#[inline(always)]
fn basis_noise3_simd_prefix<R: Real>(
    basis: NoiseBasis,
    [xs, ys, zs]: [&[R]; 3],
    freq: Option<R>,
    out: &mut [R],
) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        use super::simd_x86::{self, F32Registers};
        let registers = match current_dispatch_path() {
            BatchDispatchPath::Avx2 => F32Registers::Avx2,
            BatchDispatchPath::Avx512Vl => F32Registers::Avx512Vl,
            _ => return 0,
        };
        // The frequency is an `R`, so the kernel's rounding of it to its
        // lane type is exact.
        let freq = freq.map(R::to_f64);
        if let Some(out) = lanes_as_mut::<R, f32>(out) {
            let cast = |s| lanes_as::<R, f32>(s).expect("R is f32");
            let points = [cast(xs), cast(ys), cast(zs)];
            // SAFETY: the path is only chosen (detected or forced) when the
            // CPU has its features (Avx512Vl: AVX2 + AVX-512F/VL).
            return unsafe { simd_x86::basis_noise3_f32(basis, registers, points, freq, out) };
        }
        if let Some(out) = lanes_as_mut::<R, f64>(out) {
            let cast = |s| lanes_as::<R, f64>(s).expect("R is f64");
            let points = [cast(xs), cast(ys), cast(zs)];
            // SAFETY: as above; both AVX paths have AVX2.
            return unsafe { simd_x86::basis_noise3_f64(basis, points, freq, out) };
        }
    }
    let _ = (basis, xs, ys, zs, freq, out);
    0
}

/// 3D noise of `basis` over equal-length lanes: SIMD prefix, then the
/// scalar function over the rest (all of it on the portable and SSE4.1
/// paths).
#[inline(always)]
fn basis_noise3_lanes<R: Real>(basis: NoiseBasis, xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) {
    basis_noise3_scaled_lanes(basis, [xs, ys, zs], None, out)
}

/// [`basis_noise3_lanes`] at the points `(x, y, z) · freq` when `freq` is
/// given (a fractal octave's points, each product rounded as the scalar
/// sum's `x * freq`): the vector kernels scale in registers.
#[inline(always)]
fn basis_noise3_scaled_lanes<R: Real>(
    basis: NoiseBasis,
    [xs, ys, zs]: [&[R]; 3],
    freq: Option<R>,
    out: &mut [R],
) {
    check_lengths(&[xs.len(), ys.len(), zs.len()], out.len());
    let done = basis_noise3_simd_prefix(basis, [xs, ys, zs], freq, out);
    if done == out.len() {
        return;
    }
    let (xs, ys, zs, out) = (&xs[done..], &ys[done..], &zs[done..], &mut out[done..]);
    let lanes = [xs, ys, zs];
    match basis {
        NoiseBasis::ValueLinear => map3_at(value_noise3_linear, lanes, freq, out),
        NoiseBasis::ValueCubic => map3_at(value_noise3_cubic, lanes, freq, out),
        NoiseBasis::GradientCubicFade => map3_at(gradient_noise3_cubic_fade, lanes, freq, out),
        NoiseBasis::GradientQuintic => map3_at(improved_noise3, lanes, freq, out),
    }
}

/// [`map3`] at the points `(x, y, z) · freq` when `freq` is given.
#[inline(always)]
fn map3_at<R: Real>(
    noise: impl Fn(R, R, R) -> R,
    [xs, ys, zs]: [&[R]; 3],
    freq: Option<R>,
    out: &mut [R],
) {
    match freq {
        Some(f) => map3(|x, y, z| noise(x * f, y * f, z * f), xs, ys, zs, out),
        None => map3(noise, xs, ys, zs, out),
    }
}

/// [`basis_noise3_simd_prefix`] for 4D noise.
#[inline(always)]
fn basis_noise4_simd_prefix<R: Real>(
    basis: NoiseBasis,
    xs: &[R],
    ys: &[R],
    zs: &[R],
    ts: &[R],
    out: &mut [R],
) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        use super::simd_x86;
        let path = current_dispatch_path();
        if !matches!(path, BatchDispatchPath::Avx2 | BatchDispatchPath::Avx512Vl) {
            return 0;
        }
        if let Some(out) = lanes_as_mut::<R, f32>(out) {
            let cast = |s| lanes_as::<R, f32>(s).expect("R is f32");
            // SAFETY: AVX2 is present (the path says so).
            return unsafe {
                simd_x86::basis_noise4_f32(basis, cast(xs), cast(ys), cast(zs), cast(ts), out)
            };
        }
        if let Some(out) = lanes_as_mut::<R, f64>(out) {
            let cast = |s| lanes_as::<R, f64>(s).expect("R is f64");
            // SAFETY: as above.
            return unsafe {
                simd_x86::basis_noise4_f64(basis, cast(xs), cast(ys), cast(zs), cast(ts), out)
            };
        }
    }
    let _ = (basis, xs, ys, zs, ts, out);
    0
}

/// 4D noise of `basis` over equal-length lanes: SIMD prefix, scalar rest.
#[inline(always)]
fn basis_noise4_lanes<R: Real>(
    basis: NoiseBasis,
    xs: &[R],
    ys: &[R],
    zs: &[R],
    ts: &[R],
    out: &mut [R],
) {
    check_lengths(&[xs.len(), ys.len(), zs.len(), ts.len()], out.len());
    let done = basis_noise4_simd_prefix(basis, xs, ys, zs, ts, out);
    if done == out.len() {
        return;
    }
    let (xs, ys, zs, ts) = (&xs[done..], &ys[done..], &zs[done..], &ts[done..]);
    let out = &mut out[done..];
    match basis {
        NoiseBasis::ValueLinear | NoiseBasis::ValueCubic => {
            map4(value_noise4_linear, xs, ys, zs, ts, out)
        }
        NoiseBasis::GradientCubicFade => map4(gradient_noise4_cubic_fade, xs, ys, zs, ts, out),
        NoiseBasis::GradientQuintic => map4(improved_noise4, xs, ys, zs, ts, out),
    }
}

/// Runs the AVX2 long-lattice kernel of `simd_x86.rs` (f32, 3D) over the
/// longest prefix it handles and returns its length (0 on other paths, in
/// f64, and for tricubic value noise).
#[inline(always)]
fn long_noise3_simd_prefix<R: Real>(
    basis: NoiseBasis,
    xs: &[R],
    ys: &[R],
    zs: &[R],
    out: &mut [R],
) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        let avx2 = matches!(
            current_dispatch_path(),
            BatchDispatchPath::Avx2 | BatchDispatchPath::Avx512Vl
        );
        if avx2 && let Some(out) = lanes_as_mut::<R, f32>(out) {
            let cast = |s| lanes_as::<R, f32>(s).expect("R is f32");
            let (xs, ys, zs) = (cast(xs), cast(ys), cast(zs));
            let scalar = |lane: usize| -> f32 {
                basis_kernel3(basis, Long(xs[lane]), Long(ys[lane]), Long(zs[lane]))
            };
            // SAFETY: the path is AVX2 only when the CPU has it.
            return unsafe { super::simd_x86::long_noise3_f32(basis, xs, ys, zs, out, &scalar) };
        }
    }
    let _ = (basis, xs, ys, zs, out);
    0
}

/// 3D noise of `basis` on the long lattice over equal-length lanes: the
/// AVX2 kernel's prefix, then the lane loop (the basis matched once,
/// outside it).
#[inline(always)]
fn long_noise3_lanes<R: Real>(basis: NoiseBasis, xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) {
    use NoiseBasis::*;
    let done = long_noise3_simd_prefix(basis, xs, ys, zs, out);
    let (xs, ys, zs, out) = (&xs[done..], &ys[done..], &zs[done..], &mut out[done..]);
    let long = |b: NoiseBasis, x: R, y: R, z: R| basis_kernel3(b, Long(x), Long(y), Long(z));
    match basis {
        ValueLinear => map3(|x, y, z| long(ValueLinear, x, y, z), xs, ys, zs, out),
        ValueCubic => map3(|x, y, z| long(ValueCubic, x, y, z), xs, ys, zs, out),
        GradientCubicFade => map3(|x, y, z| long(GradientCubicFade, x, y, z), xs, ys, zs, out),
        GradientQuintic => map3(|x, y, z| long(GradientQuintic, x, y, z), xs, ys, zs, out),
    }
}

/// [`long_noise3_lanes`] in 4D.
#[inline(always)]
fn long_noise4_lanes<R: Real>(
    basis: NoiseBasis,
    xs: &[R],
    ys: &[R],
    zs: &[R],
    ts: &[R],
    out: &mut [R],
) {
    use NoiseBasis::*;
    let long = |b: NoiseBasis, x: R, y: R, z: R, t: R| {
        basis_kernel4(b, Long(x), Long(y), Long(z), Long(t))
    };
    match basis {
        ValueLinear | ValueCubic => map4(
            |x, y, z, t| long(ValueLinear, x, y, z, t),
            xs,
            ys,
            zs,
            ts,
            out,
        ),
        GradientCubicFade => map4(
            |x, y, z, t| long(GradientCubicFade, x, y, z, t),
            xs,
            ys,
            zs,
            ts,
            out,
        ),
        GradientQuintic => map4(
            |x, y, z, t| long(GradientQuintic, x, y, z, t),
            xs,
            ys,
            zs,
            ts,
            out,
        ),
    }
}

/// 3D noise of `basis` on `lattice` over equal-length lanes.
#[inline(always)]
fn lattice_noise3_lanes<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    xs: &[R],
    ys: &[R],
    zs: &[R],
    out: &mut [R],
) {
    match lattice {
        NoiseLattice::Perlin => basis_noise3_lanes(basis, xs, ys, zs, out),
        NoiseLattice::Long => long_noise3_lanes(basis, xs, ys, zs, out),
    }
}

/// 4D noise of `basis` on `lattice` over equal-length lanes.
#[inline(always)]
fn lattice_noise4_lanes<R: Real>(
    lattice: NoiseLattice,
    basis: NoiseBasis,
    xs: &[R],
    ys: &[R],
    zs: &[R],
    ts: &[R],
    out: &mut [R],
) {
    match lattice {
        NoiseLattice::Perlin => basis_noise4_lanes(basis, xs, ys, zs, ts, out),
        NoiseLattice::Long => long_noise4_lanes(basis, xs, ys, zs, ts, out),
    }
}

dispatched! {
    /// Batch [`improved_noise3`].
    pub fn improved_noise3_batch<R: Real>(xs: &[R], ys: &[R], zs: &[R], out: &mut [R]) {
        basis_noise3_lanes(NoiseBasis::GradientQuintic, xs, ys, zs, out)
    }
}

dispatched! {
    /// Batch [`improved_noise4`].
    pub fn improved_noise4_batch<R: Real>(xs: &[R], ys: &[R], zs: &[R], ts: &[R], out: &mut [R]) {
        basis_noise4_lanes(NoiseBasis::GradientQuintic, xs, ys, zs, ts, out)
    }
}

dispatched! {
    /// Batch [`basis_noise3`].
    pub fn basis_noise3_batch<R: Real>(
        basis: NoiseBasis, xs: &[R], ys: &[R], zs: &[R], out: &mut [R]
    ) {
        basis_noise3_lanes(basis, xs, ys, zs, out)
    }
}

dispatched! {
    /// Batch [`basis_noise4`].
    pub fn basis_noise4_batch<R: Real>(
        basis: NoiseBasis, xs: &[R], ys: &[R], zs: &[R], ts: &[R], out: &mut [R]
    ) {
        basis_noise4_lanes(basis, xs, ys, zs, ts, out)
    }
}

dispatched! {
    /// Batch [`basis_noise3_on`](super::basis_noise3_on).
    pub fn basis_noise3_on_batch<R: Real>(
        lattice: NoiseLattice, basis: NoiseBasis, xs: &[R], ys: &[R], zs: &[R], out: &mut [R]
    ) {
        check_lengths(&[xs.len(), ys.len(), zs.len()], out.len());
        lattice_noise3_lanes(lattice, basis, xs, ys, zs, out)
    }
}

dispatched! {
    /// Batch [`basis_noise4_on`](super::basis_noise4_on).
    pub fn basis_noise4_on_batch<R: Real>(
        lattice: NoiseLattice, basis: NoiseBasis, xs: &[R], ys: &[R], zs: &[R], ts: &[R],
        out: &mut [R]
    ) {
        check_lengths(&[xs.len(), ys.len(), zs.len(), ts.len()], out.len());
        lattice_noise4_lanes(lattice, basis, xs, ys, zs, ts, out)
    }
}

/// A spline over one knot array at every lane's `t`: the AVX2 kernel
/// (`spline_x86.rs`) over the longest prefix it handles, the scalar
/// function over the rest (all of it on the portable and SSE4.1 paths, and
/// with fewer knots than [`SplineKind::min_knots`]).
#[inline(always)]
fn spline_lanes<R: Real>(kind: SplineKind, ts: &[R], knots: &[R], out: &mut [R]) {
    check_lengths(&[ts.len()], out.len());
    let done = spline_simd_prefix(kind, ts, knots, out);
    if done == out.len() {
        return;
    }
    for (o, &t) in out[done..].iter_mut().zip(&ts[done..]) {
        *o = kind.eval(t, knots);
    }
}

/// The vector part of [`spline_lanes`]; 0 when the path is not AVX2.
#[inline(always)]
fn spline_simd_prefix<R: Real>(kind: SplineKind, ts: &[R], knots: &[R], out: &mut [R]) -> usize {
    #[cfg(target_arch = "x86_64")]
    {
        use super::spline_x86;
        if !matches!(
            current_dispatch_path(),
            BatchDispatchPath::Avx2 | BatchDispatchPath::Avx512Vl
        ) {
            return 0;
        }
        if let Some(out) = lanes_as_mut::<R, f32>(out) {
            let cast = |s| lanes_as::<R, f32>(s).expect("R is f32");
            // SAFETY: AVX2 is present (the path says so).
            return unsafe { spline_x86::spline_f32(kind, cast(ts), cast(knots), out) };
        }
        if let Some(out) = lanes_as_mut::<R, f64>(out) {
            let cast = |s| lanes_as::<R, f64>(s).expect("R is f64");
            // SAFETY: as above.
            return unsafe { spline_x86::spline_f64(kind, cast(ts), cast(knots), out) };
        }
    }
    let _ = (kind, ts, knots, out);
    0
}

dispatched! {
    /// Batch [`spline_catmull_rom`](super::spline_catmull_rom) over lanes of
    /// `t` with one knot array (a constant-knot `spline` call of the VM).
    pub fn spline_catmull_rom_batch<R: Real>(ts: &[R], knots: &[R], out: &mut [R]) {
        spline_lanes(SplineKind::CatmullRom, ts, knots, out)
    }
}

dispatched! {
    /// Batch [`spline_linear`](super::spline_linear) over lanes of `t` with
    /// one knot array.
    pub fn spline_linear_batch<R: Real>(ts: &[R], knots: &[R], out: &mut [R]) {
        spline_lanes(SplineKind::Linear, ts, knots, out)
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

/// One octave's points over a fractal chunk: the chunk's reduced
/// coordinates (x, y, z, t; in 3D the fourth is unused) and the octave's
/// frequency. The octave's point is `reduced · freq`, each product rounded
/// as the scalar sum's `x * freq`.
struct OctavePoints<'a, R> {
    reduced: [&'a [R]; 4],
    freq: R,
}

impl<R: Real> OctavePoints<'_, R> {
    /// The first `axes` coordinates of the octave's points, scaled into
    /// `scaled` (for the kernels that do not scale in registers).
    #[inline(always)]
    fn scaled<'s>(&self, axes: usize, scaled: &'s mut [[R; CHUNK_LANES]; 4]) -> [&'s [R]; 4] {
        let len = self.reduced[0].len();
        for (from, to) in self.reduced.iter().zip(scaled.iter_mut()).take(axes) {
            // Both sliced to `len`, so the loop has no bounds checks and
            // vectorises.
            let (from, to) = (&from[..len], &mut to[..len]);
            for lane in 0..len {
                to[lane] = from[lane] * self.freq;
            }
        }
        let [x, y, z, t] = scaled;
        [&x[..len], &y[..len], &z[..len], &t[..len]]
    }
}

/// One chunk (≤ CHUNK_LANES lanes) of a fractal sum, octave by octave:
/// evaluate the noise at the octave's points with `noise_lanes` (the
/// points, a scratch buffer for scaling them, out), add each lane's term.
/// Per lane, the terms and their order are exactly the scalar
/// `fractal3/4`'s (same products `x * freq`, same `octave_term`).
#[inline(always)]
fn fractal_chunk<R: Real, const DIM4: bool>(
    noise_lanes: impl Fn(&OctavePoints<'_, R>, &mut [[R; CHUNK_LANES]; 4], &mut [R]),
    reduce: impl Fn(R) -> R,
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
    // The fewest full octaves of any lane.
    let mut fewest_full = params.max_octaves;
    if let Some(footprints) = lanes.footprints {
        octaves_needed = 0;
        let limiter = BandLimiter::new(params, &BandLimitRule::DEFAULT);
        // A plan is a function of the footprint alone (of |w|, so −0 and
        // +0 share one; NaN never compares equal and is planned afresh), and
        // neighbouring samples often share a footprint (a slice's pixels, a
        // plane seen head-on): a lane whose footprint equals the previous
        // lane's takes its plan without the logarithm.
        let mut previous: Option<(R, OctavePlan<R>)> = None;
        for lane in 0..len {
            let footprint = footprints[lane];
            let plan = match previous {
                Some((seen, plan)) if seen == footprint => plan,
                _ => limiter.plan(footprint),
            };
            previous = Some((footprint, plan));
            n_full[lane] = plan.n_full;
            fade_weight[lane] = plan.fade_weight;
            let lane_needs = plan.n_full + u32::from(plan.fade_weight > R::ZERO);
            octaves_needed = octaves_needed.max(lane_needs);
            fewest_full = fewest_full.min(plan.n_full);
        }
    }
    let lacunarity = R::from_f64(params.lacunarity);
    let gain = R::from_f64(params.gain);
    let mean_abs = R::from_f64(if DIM4 {
        params.basis.mean_abs4()
    } else {
        params.basis.mean_abs()
    });
    // The reduced coordinates do not depend on the octave: reduced once per
    // chunk (t only in 4D), scaled per octave (in the kernel's registers
    // where it takes the frequency).
    // (Index loops: the iterator adapters were calls here, not inlined
    // into the AVX2 build.)
    let mut reduced = [[R::ZERO; CHUNK_LANES]; 4];
    let axes: [&[R]; 4] = [xs, ys, zs, ts];
    let n_axes = if DIM4 { 4 } else { 3 };
    for axis in 0..n_axes {
        // Both sliced to `len`, so the loop has no bounds checks and
        // vectorises.
        let (from, to) = (&axes[axis][..len], &mut reduced[axis][..len]);
        for lane in 0..len {
            to[lane] = reduce(from[lane]);
        }
    }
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
            let points = OctavePoints {
                reduced: [
                    &reduced[0][..len],
                    &reduced[1][..len],
                    &reduced[2][..len],
                    &reduced[3][..len],
                ],
                freq,
            };
            noise_lanes(&points, &mut scaled, values);
        } else {
            values.fill(R::ZERO);
        }
        if octave < fewest_full {
            // Every lane sums this octave in full: one plan for the chunk,
            // so the term's case is decided once and the loop vectorises.
            let plan = OctavePlan {
                n_full: fewest_full,
                fade_weight: R::ZERO,
            };
            for lane in 0..len {
                sums[lane] += octave_term(octave, &plan, amp, values[lane], absolute, mean_abs);
            }
        } else {
            for lane in 0..len {
                let plan = OctavePlan {
                    n_full: n_full[lane],
                    fade_weight: fade_weight[lane],
                };
                sums[lane] += octave_term(octave, &plan, amp, values[lane], absolute, mean_abs);
            }
        }
        freq *= lacunarity;
        amp *= gain;
    }
    out.copy_from_slice(sums);
}

/// Splits a batch into chunks and runs the chunk kernel on each.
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
        // The basis is matched once per octave and chunk, outside the
        // lane loops; the lattice once per chunk.
        let basis = params.basis;
        // The closures are inlined so they are compiled with the caller's
        // target features (otherwise each was a call per octave, built for
        // the baseline target).
        match (params.lattice, DIM4) {
            (NoiseLattice::Perlin, true) => fractal_chunk::<R, DIM4>(
                #[inline(always)]
                |points, scaled, o| {
                    let [x, y, z, t] = points.scaled(4, scaled);
                    basis_noise4_lanes(basis, x, y, z, t, o)
                },
                reduce_integer_coordinate,
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (NoiseLattice::Perlin, false) => fractal_chunk::<R, DIM4>(
                #[inline(always)]
                |points, _, o| {
                    let [x, y, z, _] = points.reduced;
                    basis_noise3_scaled_lanes(basis, [x, y, z], Some(points.freq), o)
                },
                reduce_integer_coordinate,
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (NoiseLattice::Long, true) => fractal_chunk::<R, DIM4>(
                #[inline(always)]
                |points, scaled, o| {
                    let [x, y, z, t] = points.scaled(4, scaled);
                    long_noise4_lanes(basis, x, y, z, t, o)
                },
                reduce_long_coordinate,
                &chunk,
                params,
                absolute,
                out_chunk,
            ),
            (NoiseLattice::Long, false) => fractal_chunk::<R, DIM4>(
                #[inline(always)]
                |points, scaled, o| {
                    let [x, y, z, _] = points.scaled(3, scaled);
                    long_noise3_lanes(basis, x, y, z, o)
                },
                reduce_long_coordinate,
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
