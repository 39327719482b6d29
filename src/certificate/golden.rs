//! Golden-section search, shared by the one-dimensional searches of the certificates
//! (κ for Lemma 1, α for ellipsoids, the radius of Lemma 1 on E1).

/// The state a stopping rule sees after each probe.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress<'a> {
    /// Current bracket `[lo, hi]`.
    pub bracket: (f64, f64),
    /// The two interior values.
    pub interior: (f64, f64),
    /// Every value probed so far, in order.
    pub values: &'a [f64],
}

/// Maximizes `f` on `[lo, hi]` by golden section with at most `steps` probes (at least
/// two), stopping earlier when `stop` says so. Non-finite values (e.g. `−∞` for an infeasible
/// probe) are allowed. The caller keeps whatever it needs of the probes (`f` may record the
/// best point); this returns the number of probes.
pub fn maximize<E>(
    (mut lo, mut hi): (f64, f64),
    steps: usize,
    mut f: impl FnMut(f64) -> Result<f64, E>,
    mut stop: impl FnMut(&Progress<'_>) -> bool,
) -> Result<usize, E> {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let mut f1 = f(x1)?;
    let mut f2 = f(x2)?;
    let mut values = vec![f1, f2];
    while values.len() < steps {
        let progress = Progress {
            bracket: (lo, hi),
            interior: (f1, f2),
            values: &values,
        };
        if stop(&progress) {
            break;
        }
        if f1 >= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1)?;
            values.push(f1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2)?;
            values.push(f2);
        }
    }
    Ok(values.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_maximum_of_a_unimodal_function() {
        let mut best = (f64::NEG_INFINITY, 0.0);
        let n = maximize(
            (-3.0, 5.0),
            60,
            |x| {
                let v = -(x - 1.3f64).powi(2);
                if v > best.0 {
                    best = (v, x);
                }
                Ok::<_, ()>(v)
            },
            |p| p.bracket.1 - p.bracket.0 < 1e-9,
        )
        .unwrap();
        assert!((best.1 - 1.3).abs() < 1e-8, "{best:?}");
        assert!(n < 60);
    }

    #[test]
    fn respects_the_probe_budget_and_infeasible_values() {
        let mut count = 0;
        let n = maximize(
            (0.0, 1.0),
            7,
            |x| {
                count += 1;
                Ok::<_, ()>(if x < 0.5 { f64::NEG_INFINITY } else { -x })
            },
            |_| false,
        )
        .unwrap();
        assert_eq!((n, count), (7, 7));
    }
}
