//! Quantiles of the standard normal and chi-square distributions, for the filter's
//! consistency bands and gates.
//!
//! What must hold (tests): the normal quantile to 1e-9 of the tabulated values (Acklam's
//! rational approximation refined by one Halley step on `erfc`); the chi-square quantile by
//! the Wilson-Hilferty cube-root transformation, within 1 % of the tabulated values at 10
//! degrees of freedom and 0.1 % from 100 on (the consistency bands use hundreds).

/// The complementary error function: `1 - erf x` by erf's Taylor series below 2, Lentz's
/// evaluation of the continued fraction above (no cancellation in the tail).
pub fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.0 {
        // erf by its Taylor series: sum (-1)^n x^(2n+1) / (n! (2n+1)), 2/sqrt(pi) times.
        let (mut term, mut sum, x2) = (x, x, x * x);
        for n in 1..200 {
            term *= -x2 / n as f64;
            let add = term / (2 * n + 1) as f64;
            sum += add;
            if add.abs() < 1e-17 * sum.abs() {
                break;
            }
        }
        1.0 - sum * std::f64::consts::FRAC_2_SQRT_PI
    } else {
        // Lentz's continued fraction: erfc x = exp(-x^2)/sqrt(pi) / (x + 1/2/(x + 1/(x + 3/2/(x + ...)))).
        let tiny = 1e-300;
        let mut f = x;
        let (mut c, mut d) = (x, 0.0);
        for n in 1..500 {
            let a = n as f64 * 0.5;
            d = x + a * d;
            d = if d.abs() < tiny { tiny } else { d };
            c = x + a / c;
            c = if c.abs() < tiny { tiny } else { c };
            d = 1.0 / d;
            let delta = c * d;
            f *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (-x * x).exp() / (f * std::f64::consts::PI.sqrt())
    }
}

/// The standard normal distribution function.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

/// The standard normal quantile of `p` in `(0, 1)`.
pub fn normal_quantile(p: f64) -> f64 {
    assert!(p > 0.0 && p < 1.0, "a probability in (0, 1): {p}");
    // Acklam's approximation (relative error 1.15e-9), then one Halley step.
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.38357751867269e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        let q = (-2.0 * q.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    let x = if p < 0.02425 {
        tail(p)
    } else if p > 1.0 - 0.02425 {
        -tail(1.0 - p)
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    let e = normal_cdf(x) - p;
    let u = e * (2.0 * std::f64::consts::PI).sqrt() * (0.5 * x * x).exp();
    x - u / (1.0 + 0.5 * x * u)
}

/// The chi-square quantile of `p` with `dof` degrees of freedom (Wilson-Hilferty).
pub fn chi2_quantile(p: f64, dof: f64) -> f64 {
    let z = normal_quantile(p);
    let a = 2.0 / (9.0 * dof);
    dof * (1.0 - a + z * a.sqrt()).powi(3)
}

/// The two-sided band that holds a chi-square variable of `dof` degrees of freedom with
/// probability `level`, divided by `runs` (the band of an average of `runs` independent
/// NEES or NIS values of `dof / runs` degrees of freedom each).
pub fn band(level: f64, dof: f64, runs: f64) -> (f64, f64) {
    let tail = 0.5 * (1.0 - level);
    (
        chi2_quantile(tail, dof) / runs,
        chi2_quantile(1.0 - tail, dof) / runs,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_the_tables() {
        // Abramowitz & Stegun 26.2; chi-square from NIST's table 1.3.6.7.4.
        for (p, z) in [
            (0.975, 1.959963984540054),
            (0.995, 2.5758293035489),
            (0.5, 0.0),
            (0.8413447460685429, 1.0),
            (1e-6, -4.753424308822899),
        ] {
            assert!(
                (normal_quantile(p) - z).abs() < 1e-9,
                "{p}: {}",
                normal_quantile(p)
            );
        }
        assert!((normal_cdf(1.0) - 0.8413447460685429).abs() < 1e-15);
        for (p, dof, x, tolerance) in [
            (0.975, 10.0, 20.483, 1e-2),
            (0.025, 10.0, 3.247, 1e-2),
            (0.95, 30.0, 43.773, 3e-3),
            (0.975, 100.0, 129.561, 1e-3),
            (0.025, 100.0, 74.222, 1e-3),
        ] {
            let got = chi2_quantile(p, dof);
            assert!((got - x).abs() < tolerance * x, "{p} {dof}: {got} vs {x}");
        }
    }
}
