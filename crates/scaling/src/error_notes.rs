//! The report's "Errors" section: how every error in it is computed, in words, with the
//! settings of this run. One home for the text, so `report.md` and `report.json` agree.

use crate::analysis::Settings;
use crate::windows::MIN_WINDOW_SIZES;

/// The bullet points of the "Errors" section, for the given settings.
pub fn error_notes(settings: &Settings) -> Vec<String> {
    vec![
        "W(L) = √⟨W²⟩ over the samples of a size (paper Eq. 25); W² of each sample is recomputed \
         from its stored height map and checked against the stored W."
            .into(),
        "se(W), delta method: se(W) = s/(2W·√n), s the sample standard deviation of W² \
         (divisor n − 1); none with one sample."
            .into(),
        "W_x/W_y = √(⟨W_x²⟩/⟨W_y²⟩) (1 for isotropic surfaces); delta-method error of a ratio of \
         paired means: se(R)² = Σ(a_i − R·b_i)²/((n − 1)·n·b̄²) with a = W_x², b = W_y² of each \
         sample and R = ā/b̄, then se = se(R)/(2√R); none with one sample."
            .into(),
        format!(
            "Bootstrap: {} resamples per size; each draws n samples with replacement out of the \
             n of that size, independently per size, from a Xoshiro256++ generator seeded from \
             seed {}, the disorder and L only (reproducible; adding sizes does not change the \
             others). A bootstrap error is the standard deviation (divisor B − 1) of the \
             quantity recomputed on every resample; none when a size involved has one sample.",
            settings.resamples, settings.seed
        ),
        "Local slope ζ_i = ln(W_{i+1}/W_i)/ln(L_{i+1}/L_i): bootstrap error as above; for \
         comparison the delta-method error √((se_i/W_i)² + (se_{i+1}/W_{i+1})²)/ln(L_{i+1}/L_i)."
            .into(),
        format!(
            "ζ of a window: weighted least squares of ln W against ln L, weights 1/σ², \
             σ = se(W)/W; a size with one sample has no error and is left out (○ in the \
             table) while two sizes of the window have errors, else every size is fitted \
             unweighted. ± is the error from the unscaled covariance (the W errors alone); \
             \"scaled\" multiplies it by √(χ²/dof); \
             the headline quotes the larger of the two. The bootstrap error refits every \
             resample with the same weights. Windows run from each size up to the headline's \
             largest size, while at least {MIN_WINDOW_SIZES} sizes remain."
        ),
        format!(
            "W = A·L^ζ·(1 + B/L): weighted least squares in ln W (weights 1/σ² as above), \
             Levenberg–Marquardt from each of a grid of starting B, the lowest χ² kept; errors from the unscaled \
             covariance (JᵀWJ)⁻¹ at the minimum, \"scaled\" × √(χ²/dof), dof = sizes − 3; \
             bootstrap as above (resamples whose fit fails are counted, not used). Window: \
             {} ≤ L ≤ the headline's largest size, sizes with one sample left out; refused with \
             fewer than 4 sizes.",
            settings.correction_min_l
        ),
        "The paper's errors are as printed in the paper (Skjetne et al. 2014, Figs. 3–6).".into(),
    ]
}
