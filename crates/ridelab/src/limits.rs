//! Bounds on work and memory, checked *before* allocating, so an input that asks for too much
//! (a profile resampled at 1 nm, an ERD file announcing 10¹⁸ points, a ride at 0.001 km/h) gets
//! a clear refusal that says how much it asked for and how to allow it, instead of an abort.
//!
//! Each bound has a default that fits the 2-core, 24 GiB machines the project is tested on and
//! can be raised with an environment variable:
//!
//! | bound | default | variable |
//! |---|---|---|
//! | points per wheel path of a profile | 50 000 000 (400 MB of `f64`) | `RIDELAB_MAX_POINTS` |
//! | memory a ride may hold (its recorded series) | 8 GB | `RIDELAB_MAX_MEMORY_GB` |
//! | steps of a ride (its work: a ride's memory need not grow with its length) | 10⁹ (11.6 days at 1 ms) | `RIDELAB_MAX_STEPS` |
//! | jobs of a batch | 10 000 000 | `RIDELAB_MAX_JOBS` |

use crate::error::Error;

/// Default bound on the points of one wheel path.
pub const DEFAULT_MAX_POINTS: f64 = 5e7;
/// Default bound on the memory of one ride, bytes.
pub const DEFAULT_MAX_MEMORY_BYTES: f64 = 8e9;
/// Default bound on the steps of one ride.
pub const DEFAULT_MAX_STEPS: f64 = 1e9;
/// Default bound on the jobs of one batch.
pub const DEFAULT_MAX_JOBS: f64 = 1e7;

/// The bound set by `var`, or `default` when it is not set; a value that is no number > 0 is an
/// error rather than the default.
fn from_env(var: &str, default: f64) -> Result<f64, Error> {
    match std::env::var(var) {
        Err(_) => Ok(default),
        Ok(v) => v
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && *x > 0.0)
            .ok_or_else(|| Error::InvalidRequest(format!("{var}='{v}': give a number > 0"))),
    }
}

/// Checks that `points` (possibly fractional or huge: computed as a length over a spacing, or read
/// from a file header) is within the bound on profile points; returns it as a count. `what`
/// names the request in the message, e.g. "--resample 1e-9 over 1000 m".
pub fn profile_points(points: f64, what: &str) -> Result<usize, Error> {
    let max = from_env("RIDELAB_MAX_POINTS", DEFAULT_MAX_POINTS)?;
    if !points.is_finite() || points > max {
        return Err(Error::InvalidRequest(format!(
            "{what}: {} points per wheel path, more than the limit of {max:.0} ({:.1} GB per wheel path); \
             use a coarser spacing or a shorter road, or raise the limit with RIDELAB_MAX_POINTS",
            shown(points),
            points * 8e-9
        )));
    }
    Ok(points.max(0.0).ceil() as usize)
}

/// What asks a ride for less memory, as [`ride_memory`] advises it.
pub const RIDE_MEMORY_REMEDY: &str =
    "use a higher speed, a shorter road or a longer --dt-ms, record fewer outputs (no --out/--report)";

/// Checks the memory a ride estimates it will hold, bytes.
pub fn ride_memory(bytes: f64, what: &str) -> Result<(), Error> {
    memory(bytes, what, RIDE_MEMORY_REMEDY)
}

/// [`ride_memory`] with the message's advice on asking for less (`remedy`) given by the caller,
/// for a request whose settings are not the ride command's options (a batch job's manifest).
pub fn memory(bytes: f64, what: &str, remedy: &str) -> Result<(), Error> {
    let max = from_env("RIDELAB_MAX_MEMORY_GB", DEFAULT_MAX_MEMORY_BYTES * 1e-9)? * 1e9;
    if !bytes.is_finite() || bytes > max {
        return Err(Error::InvalidRequest(format!(
            "{what}: needs about {} GB, more than the limit of {} GB; {remedy}, or raise the limit with \
             RIDELAB_MAX_MEMORY_GB",
            gigabytes(bytes),
            gigabytes(max)
        )));
    }
    Ok(())
}

/// `bytes` in GB to a tenth, or to two significant digits below 0.1 GB (a limit set low shows
/// as itself, not as 0.0).
fn gigabytes(bytes: f64) -> String {
    let gb = bytes * 1e-9;
    if !(gb.is_finite() && gb > 0.0) || gb >= 0.1 {
        format!("{gb:.1}")
    } else {
        let decimals = (1.0 - gb.log10().floor()).clamp(2.0, 20.0) as usize;
        format!("{gb:.decimals$}")
    }
}

/// Checks the number of steps of a ride: what bounds its work when nothing it keeps grows with
/// its length.
pub fn ride_steps(steps: f64, what: &str) -> Result<(), Error> {
    let max = from_env("RIDELAB_MAX_STEPS", DEFAULT_MAX_STEPS)?;
    if !steps.is_finite() || steps > max {
        return Err(Error::InvalidRequest(format!(
            "{what}: {} steps, more than the limit of {}; use a higher speed, a shorter road or a longer --dt-ms, \
             or raise the limit with RIDELAB_MAX_STEPS",
            shown(steps),
            shown(max)
        )));
    }
    Ok(())
}

/// Checks the number of jobs of a batch.
pub(crate) fn batch_jobs(jobs: f64, what: &str) -> Result<usize, Error> {
    let max = from_env("RIDELAB_MAX_JOBS", DEFAULT_MAX_JOBS)?;
    if !jobs.is_finite() || jobs > max {
        return Err(Error::InvalidRequest(format!(
            "{what}: {} jobs, more than the limit of {max:.0}; split the batch or raise the limit with RIDELAB_MAX_JOBS",
            shown(jobs)
        )));
    }
    Ok(jobs.max(0.0) as usize)
}

fn shown(x: f64) -> String {
    if x.is_finite() && x < 1e12 {
        format!("{x:.0}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gigabytes_are_shown_to_a_tenth_or_two_significant_digits() {
        assert_eq!(gigabytes(1e12), "1000.0");
        assert_eq!(gigabytes(1.25e8), "0.1");
        assert_eq!(gigabytes(4.2e6), "0.0042");
        assert_eq!(gigabytes(1e6), "0.0010");
        assert_eq!(gigabytes(0.0), "0.0");
    }

    #[test]
    fn counts_are_shown_whole_below_a_trillion_and_in_exponent_form_above() {
        assert_eq!(shown(1234.4), "1234");
        assert_eq!(shown(999_999_999_999.0), "999999999999");
        assert_eq!(shown(1e12), "1e12");
        assert_eq!(shown(2.5e18), "2.5e18");
        assert_eq!(shown(f64::INFINITY), "inf");
    }

    #[test]
    fn an_unset_variable_gives_the_default() {
        // Only reads the environment (a variable no one sets); tests run in parallel, so none
        // of them sets one.
        assert_eq!(
            from_env("RIDELAB_UNIT_TEST_VARIABLE_THAT_IS_NEVER_SET", 7.0).unwrap(),
            7.0
        );
    }
}
