//! Spectral check of band-limiting (Watt §8.7.2): a 1D slice of the
//! band-limited sum, sampled finely, has little energy above the rule's
//! cutoff frequency K/w of its footprint w (one lattice cycle per sample
//! for K = 1; `noise::fractal`), unlike the full sum. Between the Nyquist
//! frequency 1/(2w) and K/w the fading last octave keeps some energy on
//! purpose: a pixel's filter only partly averages it (tests/band_limit.rs).

use texl::noise::{
    BandLimitRule, FractalParams, fbm3, fbm3_bandlimited, improved_noise3, turbulence3,
    turbulence3_bandlimited,
};

/// In-place iterative radix-2 FFT (Cooley-Tukey); `re.len()` a power of 2.
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let angle = -2.0 * std::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (angle * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

/// Fraction of the (mean-removed, Hann-windowed) energy of `f` along the
/// line (x, 0.37, 0.61), x ∈ [0, n·dx), at frequencies above `cutoff`
/// (cycles per unit).
fn energy_fraction_above(f: impl Fn([f64; 3]) -> f64, dx: f64, cutoff: f64) -> f64 {
    let n = 1 << 14;
    let samples: Vec<f64> = (0..n)
        .map(|i| f([i as f64 * dx + 0.123, 0.37, 0.61]))
        .collect();
    let mean = samples.iter().sum::<f64>() / n as f64;
    let mut re: Vec<f64> = samples
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let hann = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos();
            (v - mean) * hann
        })
        .collect();
    let mut im = vec![0.0; n];
    fft(&mut re, &mut im);
    let (mut total, mut above) = (0.0, 0.0);
    for k in 1..n / 2 {
        let power = re[k] * re[k] + im[k] * im[k];
        total += power;
        if k as f64 / (n as f64 * dx) > cutoff {
            above += power;
        }
    }
    above / total
}

#[test]
fn fft_finds_a_pure_tone() {
    // A check of the checker: a 10-cycles-per-unit sine has all its energy
    // below 12 and none above 12.
    let tone = |p: [f64; 3]| (2.0 * std::f64::consts::PI * 10.0 * p[0]).sin();
    assert!(energy_fraction_above(tone, 1.0 / 512.0, 12.0) < 1e-3);
    assert!(energy_fraction_above(tone, 1.0 / 512.0, 8.0) > 0.99);
}

#[test]
fn bandlimited_sums_have_little_energy_above_the_cutoff() {
    let params = FractalParams::default();
    for w in [1.0 / 16.0, 1.0 / 64.0] {
        let cutoff = BandLimitRule::DEFAULT.cutoff / w;
        let dx = w / 16.0;
        let full_fbm = energy_fraction_above(|p| fbm3(p, &params), dx, cutoff);
        let limited_fbm = energy_fraction_above(|p| fbm3_bandlimited(p, w, &params), dx, cutoff);
        let full_turb = energy_fraction_above(|p| turbulence3(p, &params), dx, cutoff);
        let limited_turb =
            energy_fraction_above(|p| turbulence3_bandlimited(p, w, &params), dx, cutoff);
        eprintln!(
            "w = {w}: fbm above cutoff {full_fbm:.2e} full vs {limited_fbm:.2e} limited; \
             turbulence {full_turb:.2e} vs {limited_turb:.2e}"
        );
        // Measured: 7.2e-7 (w = 1/16) and 3.3e-8 (w = 1/64), 500× and 390×
        // below the full sums; the bounds leave a 10× margin.
        assert!(limited_fbm < 7e-6, "fbm w = {w}: {limited_fbm}");
        assert!(
            limited_fbm < full_fbm / 100.0,
            "fbm w = {w}: {limited_fbm} vs {full_fbm}"
        );
        // |noise| has creases (infinite bandwidth), so turbulence keeps a
        // little more; it must still drop well below the full sum's.
        // Measured 1.6e-4 and 7.9e-6, 7× and 4× below the full sums.
        assert!(limited_turb < 1.5e-3, "turbulence w = {w}: {limited_turb}");
        assert!(limited_turb < full_turb / 3.0, "turbulence w = {w}");
    }
}

#[test]
fn improved_noise_energy_sits_below_one_cycle_per_lattice_cell() {
    // What noise::fractal's cutoff K = 1 rests on: along a line, improved
    // noise has almost all its energy below one cycle per lattice cell but
    // much of it above half a cycle, so an octave whose lattice frequency
    // is at the Nyquist limit 1/(2w) is still partly resolved. Measured:
    // 0.4 % above 1, 23 % above ½ (|noise|, turbulence's octave: 9.9 %
    // and 46 %).
    let noise = |p: [f64; 3]| improved_noise3(p[0], p[1], p[2]);
    let dx = 1.0 / 64.0;
    let above_one = energy_fraction_above(noise, dx, 1.0);
    let above_half = energy_fraction_above(noise, dx, 0.5);
    assert!(above_one < 0.01, "{above_one}");
    assert!(above_half > 0.15, "{above_half}");
}
