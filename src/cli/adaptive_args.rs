//! The adaptive-sampling flags, shared by `render` and `animate`
//! (flattened with `#[command(flatten)]`, so they are spelt and documented
//! once): a target error, and the bounds on each pixel's samples.

use clap::Args;
use texl::render::integrate::adaptive::{
    AdaptiveOptions, AdaptiveSettingsError, DEFAULT_MAX_SPP, DEFAULT_MIN_SPP, ErrorTarget,
};

#[derive(Args, Debug, Clone, Default)]
#[group(skip)]
#[command(group(clap::ArgGroup::new("target").args(["target_psnr", "target_rmse"])))]
pub struct AdaptiveArgs {
    /// Render until the estimated PSNR of the 8-bit sRGB image against the
    /// converged one reaches DB (peak 255): samples go in rounds, and each
    /// pixel stops once the mean estimated error of its 5x5 neighbourhood
    /// is within what the target leaves each pixel, two rounds running
    /// (README "Speed against accuracy"). Trace mode only. The summary gives the
    /// estimated PSNR reached and the mean spp.
    #[arg(
        long,
        value_name = "DB",
        conflicts_with = "spp",
        allow_negative_numbers = true
    )]
    pub target_psnr: Option<f64>,
    /// Like --target-psnr, with the target the root-mean-square error in
    /// linear colour (values clamped to [0, 1]), e.g. 0.01.
    #[arg(
        long,
        value_name = "X",
        conflicts_with = "spp",
        allow_negative_numbers = true
    )]
    pub target_rmse: Option<f64>,
    /// With a target: the samples every pixel gets first (even; default 8).
    #[arg(long, value_name = "N", requires = "target")]
    pub min_spp: Option<u32>,
    /// With a target: the most samples a pixel gets (even; default 1024).
    #[arg(long, value_name = "N", requires = "target")]
    pub max_spp: Option<u32>,
}

impl AdaptiveArgs {
    /// The adaptive settings asked for, checked; `None` without a target.
    pub fn resolve(&self) -> Result<Option<AdaptiveOptions>, AdaptiveSettingsError> {
        let target = match (self.target_psnr, self.target_rmse) {
            (Some(psnr), _) => ErrorTarget::Psnr(psnr),
            (None, Some(rmse)) => ErrorTarget::Rmse(rmse),
            (None, None) => return Ok(None),
        };
        let options = AdaptiveOptions {
            target: Some(target),
            min_spp: self.min_spp.unwrap_or(DEFAULT_MIN_SPP),
            max_spp: self.max_spp.unwrap_or(DEFAULT_MAX_SPP),
        };
        options.validate()?;
        Ok(Some(options))
    }
}
