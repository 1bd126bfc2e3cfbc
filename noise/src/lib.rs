//! # quadload-noise
//!
//! Counter-based random numbers: every draw is a pure function of `(seed, sample, channel)`,
//! with no generator state, so a rerun, an `fmi2Reset` or a restored FMU state (which keeps
//! only the sample index) reproduces it to the bit, and a sample computed again at the same
//! instant gets the same draw. SplitMix64's finalizer (Steele, Lea & Flood 2014) hashes the
//! three into 64 bits; two independent uniforms from the hash give a standard normal number
//! by Box-Muller.
//!
//! What must hold:
//! - [`standard_normal`] is the trackers' measurement noise of today
//!   (`fmu-controller/src/noise.rs`) to the bit, so moving a tracker onto this crate changes
//!   no result (a test pins values computed by that code);
//! - draws of distinct `(seed, sample, channel)` are independent to every test here
//!   (moments, tail probabilities, neighbour correlations);
//! - [`uniform`] and [`standard_normal`] of the same triple are independent of each other
//!   (they use different halves of the hash's output stream).
//!
//! Users split their channels into streams by giving each purpose its own channel numbers
//! ([`channel`]): the sensor draws its white noise, its bias increments, its outliers and its
//! dropouts from disjoint channels.

/// SplitMix64's finalizer: a bijective mix of all 64 bits.
pub fn mix(z: u64) -> u64 {
    let z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    let z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A uniform number in `(0, 1]` from the top 53 bits of `bits`.
pub fn unit_interval(bits: u64) -> f64 {
    ((bits >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The 64-bit hash of `(seed, sample, channel)` every draw starts from. The seed's 32 bits
/// are taken as they are (a negative seed is a seed like any other).
pub fn key(seed: i32, sample: u64, channel: u64) -> u64 {
    mix(mix(mix(u64::from(seed as u32)) ^ sample) ^ channel)
}

/// A standard normal number, a pure function of `(seed, sample, channel)`: the triple
/// hashed into two independent uniforms, then Box-Muller.
pub fn standard_normal(seed: i32, sample: u64, channel: u64) -> f64 {
    let key = key(seed, sample, channel);
    let (u1, u2) = (
        unit_interval(mix(key)),
        unit_interval(mix(key ^ 0xA5A5_A5A5_A5A5_A5A5)),
    );
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A uniform number in `(0, 1]`, a pure function of `(seed, sample, channel)`, independent
/// of [`standard_normal`] of the same triple.
pub fn uniform(seed: i32, sample: u64, channel: u64) -> f64 {
    unit_interval(mix(key(seed, sample, channel) ^ 0x5A5A_5A5A_5A5A_5A5A))
}

/// Channel `index` of stream `stream`: streams of up to 2^32 channels that never overlap,
/// stream 0 being the plain channel numbers (the trackers' noise of state `i` is channel `i`
/// of stream 0).
pub const fn channel(stream: u32, index: u32) -> u64 {
    ((stream as u64) << 32) | index as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moments(draws: &[f64]) -> (f64, f64) {
        let n = draws.len() as f64;
        let mean = draws.iter().sum::<f64>() / n;
        let variance = draws.iter().map(|d| (d - mean) * (d - mean)).sum::<f64>() / n;
        (mean, variance.sqrt())
    }

    #[test]
    fn the_trackers_noise_is_reproduced() {
        // fmu-controller/src/noise.rs's algorithm written again in Python (64-bit masks,
        // glibc's log and cos): any difference in the hashing would change every digit, so a
        // relative 1e-13 leaves room only for another host's libm.
        let pinned: [(i32, u64, u64, f64); 5] = [
            (0, 0, 0, 1.5003976497871863),
            (7, 123, 3, 0.10027316102709008),
            (-1, 99_999, 7, 0.4299558438148504),
            (42, 17, 2, 0.7007820115955761),
            (5, 1_000_000_000_000, 1, -0.10809523502483998),
        ];
        for (seed, sample, channel, value) in pinned {
            let got = standard_normal(seed, sample, channel);
            assert!(
                (got - value).abs() <= 1e-13 * value.abs(),
                "({seed}, {sample}, {channel}): {got} against {value}"
            );
        }
    }

    #[test]
    fn normals_are_standard_and_independent() {
        let n = 200_000u64;
        let draws: Vec<f64> = (0..n).map(|k| standard_normal(7, k / 8, k % 8)).collect();
        let (mean, std) = moments(&draws);
        // Standard errors: 1 / sqrt(n) = 0.0022 for the mean, about 0.16 % for the deviation.
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((std - 1.0).abs() < 0.01, "std {std}");
        let beyond = |c: f64| draws.iter().filter(|d| d.abs() > c).count() as f64 / n as f64;
        assert!((beyond(1.0) - 0.3173).abs() < 0.005);
        assert!((beyond(2.0) - 0.0455).abs() < 0.002);
        assert!((beyond(3.0) - 0.0027).abs() < 0.0006);
        let correlation = |lag: usize| {
            (0..draws.len() - lag)
                .map(|k| draws[k] * draws[k + lag])
                .sum::<f64>()
                / n as f64
        };
        assert!(correlation(1).abs() < 0.01 && correlation(8).abs() < 0.01);
    }

    #[test]
    fn uniforms_are_uniform_and_independent_of_the_normals() {
        let n = 200_000u64;
        let u: Vec<f64> = (0..n).map(|k| uniform(3, k, channel(2, 5))).collect();
        assert!(u.iter().all(|v| *v > 0.0 && *v <= 1.0));
        let (mean, std) = moments(&u);
        assert!((mean - 0.5).abs() < 0.003, "{mean}");
        assert!((std - (1.0f64 / 12.0).sqrt()).abs() < 0.003, "{std}");
        for decile in 0..10 {
            let (a, b) = (decile as f64 / 10.0, (decile + 1) as f64 / 10.0);
            let share = u.iter().filter(|v| **v > a && **v <= b).count() as f64 / n as f64;
            assert!((share - 0.1).abs() < 0.003, "decile {decile}: {share}");
        }
        let z: Vec<f64> = (0..n)
            .map(|k| standard_normal(3, k, channel(2, 5)))
            .collect();
        let cross = u.iter().zip(&z).map(|(u, z)| (u - 0.5) * z).sum::<f64>() / n as f64;
        assert!(cross.abs() < 0.003, "{cross}");
    }

    #[test]
    fn draws_depend_on_seed_sample_and_channel_alone() {
        assert_eq!(
            standard_normal(3, 10, 2).to_bits(),
            standard_normal(3, 10, 2).to_bits()
        );
        let a: Vec<f64> = (0..100).map(|k| standard_normal(1, k, 0)).collect();
        let b: Vec<f64> = (0..100).map(|k| standard_normal(2, k, 0)).collect();
        let c: Vec<f64> = (0..100).map(|k| standard_normal(-1, k, 0)).collect();
        assert!(a.iter().zip(&b).all(|(x, y)| x != y));
        assert!(a.iter().zip(&c).all(|(x, y)| x != y));
        assert_ne!(standard_normal(1, 5, 0), standard_normal(1, 5, 1));
        assert_ne!(
            standard_normal(1, 5, channel(0, 1)),
            standard_normal(1, 5, channel(1, 1))
        );
        assert_eq!(channel(0, 7), 7);
    }
}
