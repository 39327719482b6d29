//! The limits of command-line values, checked before any work starts (exit 2, one line naming
//! the value and the rule): magnitudes the SDP solver can take, and every size that scales
//! time or memory (simulated time, output samples, slip pieces, oscillation periods).
//!
//! Each limit is a stated constant; a request inside the limits may still be long (a 10⁴ s
//! simulation integrates 12.5× the paper's 800 s), but none is unbounded.

use anyhow::bail;

/// Largest magnitude of a gain or a box bound (`k1`, `k2`, `k3`, `μ`, `M_v`, `M_ω`, `M_σ`,
/// `frontier --max`): `1e6`. Beyond it the SDP data overflow (`--mv 1e308` gave "constraint 6:
/// coefficient NaN is not finite").
pub const MAX_MODEL_VALUE: f64 = 1e6;

/// Smallest magnitude of a nonzero gain or box bound: `1e-20`. Below it the certificate's
/// numbers (an ellipsoid of size `M_v·M_σ`, its `P` of size `1/(M_v·M_σ)²`) approach the edge
/// of the range `verify` reads (every number `0` or of magnitude in `[1e-100, 1e100]`);
/// `--msigma 1e-20` is certified (Lemma 1 and ellipsoid), `1e-300` gave a NaN in the SDP.
pub const MIN_MODEL_VALUE: f64 = 1e-20;

/// Largest simulated time of `simulate` and of each `falsify` trial: `1e4` s.
pub const MAX_T_END: f64 = 1e4;

/// Largest number of output-grid samples of `simulate` (`t_end / csv-step`): one million
/// (a CSV of about 200 MB).
pub const MAX_SAMPLES: f64 = 1e6;

/// Largest number of pieces of a piecewise-constant random slip (`t_end / dwell`): `1e5`
/// (each piece is a breakpoint the integrator restarts at).
pub const MAX_PIECES: f64 = 1e5;

/// Largest number of periods of a sinusoidal slip over the run (`frequency · t_end`): `1e5`
/// (the integrator resolves every period).
pub const MAX_PERIODS: f64 = 1e5;

/// `x` for a message: plain when `1e-4 ≤ |x| < 1e6` (or 0), scientific otherwise (never the
/// 300 digits of `1e-300` written out).
pub fn short(x: f64) -> String {
    if x == 0.0 || (1e-4..1e6).contains(&x.abs()) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x` as a gain or box bound: finite, and `0` or of magnitude in
/// [`MIN_MODEL_VALUE`]`..=`[`MAX_MODEL_VALUE`]. (Signs are the model's own rules.)
pub fn model_value(name: &str, x: f64) -> anyhow::Result<f64> {
    let a = x.abs();
    if x.is_finite() && (x == 0.0 || (MIN_MODEL_VALUE..=MAX_MODEL_VALUE).contains(&a)) {
        Ok(x)
    } else {
        bail!(
            "{name} = {} violates the rule: 0 or magnitude in [{MIN_MODEL_VALUE:e}, {MAX_MODEL_VALUE:e}]",
            short(x)
        )
    }
}

/// `x ≤ limit` for a size that scales work (`x` finite).
pub fn within(name: &str, x: f64, limit: f64, what: &str) -> anyhow::Result<()> {
    if x.is_finite() && x <= limit {
        Ok(())
    } else {
        bail!("{name} = {} violates the rule {what} ≤ {limit:e}", short(x))
    }
}

/// `falsify --trials`: an integer; negative numbers parse too, to name the rule
/// `1 <= trials <= MAX_TRIALS` (whose other end the falsifier's own validation checks).
pub fn parse_trials(s: &str) -> Result<usize, String> {
    let max = slipcert::analysis::falsify::MAX_TRIALS;
    let rule = || format!("trials = {s} violates the rule 1 <= trials <= {max}");
    match s.trim().parse::<i128>() {
        Ok(n) if n >= 0 => usize::try_from(n).map_err(|_| rule()),
        Ok(_) => Err(rule()),
        Err(_) => Err(format!(
            "{s:?} is not an integer (the rule: 1 <= trials <= {max})"
        )),
    }
}

/// A seed (`--seed`): an integer in `0..=2⁶⁴−1`. Parses negative numbers too, to name the rule.
pub fn parse_seed(s: &str) -> Result<u64, String> {
    match s.trim().parse::<i128>() {
        Ok(n) => u64::try_from(n)
            .map_err(|_| format!("{s} violates the rule: an integer in 0..=18446744073709551615")),
        Err(_) => Err(format!(
            "{s:?} is not an integer (the rule: an integer in 0..=18446744073709551615)"
        )),
    }
}

/// A positive number (`--max`, `--tol`); negative numbers parse, and fail with the rule.
pub fn parse_positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        Ok(x) => Err(format!("{x} violates the rule: a finite number > 0")),
        Err(_) => Err(format!("{s:?} is not a number")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_values_outside_the_range_name_the_rule() {
        assert_eq!(model_value("m_sigma", 0.0).unwrap(), 0.0);
        assert_eq!(model_value("m_v", 1e6).unwrap(), 1e6);
        assert_eq!(model_value("m_v", -1e-20).unwrap(), -1e-20);
        for x in [1e308, 1e-300, 1.0000001e6, f64::NAN, f64::INFINITY] {
            let e = model_value("m_v", x).unwrap_err().to_string();
            assert!(e.starts_with("m_v = ") && e.contains("[1e-20, 1e6]"), "{e}");
        }
    }

    #[test]
    fn counts_seeds_and_positives_reject_negatives_with_the_rule() {
        assert_eq!(parse_trials("3"), Ok(3));
        assert_eq!(
            parse_trials("-1").unwrap_err(),
            "trials = -1 violates the rule 1 <= trials <= 1000000"
        );
        assert_eq!(parse_trials("0"), Ok(0)); // refused by the falsifier's own rule
        assert!(parse_trials("x").unwrap_err().contains("not an integer"));
        assert_eq!(parse_seed("18446744073709551615"), Ok(u64::MAX));
        assert!(parse_seed("-1").unwrap_err().contains("0..="));
        assert!(parse_seed("18446744073709551616")
            .unwrap_err()
            .contains("0..="));
        assert_eq!(parse_positive("1e-3"), Ok(1e-3));
        assert!(parse_positive("-1").unwrap_err().contains("> 0"));
        assert!(parse_positive("inf").unwrap_err().contains("> 0"));
    }

    #[test]
    fn sizes_beyond_their_limit_fail_naming_it() {
        assert!(within("--t-end", 1e4, MAX_T_END, "t_end").is_ok());
        let e = within("--t-end", 1e12, MAX_T_END, "t_end").unwrap_err();
        assert_eq!(
            e.to_string(),
            "--t-end = 1e12 violates the rule t_end ≤ 1e4"
        );
        let e = within("t_end / csv-step", 8e302, MAX_SAMPLES, "samples").unwrap_err();
        assert_eq!(
            e.to_string(),
            "t_end / csv-step = 8e302 violates the rule samples ≤ 1e6"
        );
        assert!(within("x", f64::NAN, 1.0, "x").is_err());
    }
}
