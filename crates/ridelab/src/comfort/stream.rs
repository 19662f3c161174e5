//! The ISO 2631-1 evaluation of a signal fed sample by sample, in memory that does not grow with
//! its length: what a ride uses for its seats, so that a ride's memory does not grow with the road.
//!
//! Each sample passes through the weighting's second-order sections (the time-domain realisation
//! of [`super::evaluate`], pre-warped bilinear: `comfort::weighting`), and the weighted sample
//! updates running sums: `Σ a_w²` (r.m.s., MSDV), `Σ a_w⁴` (VDV), the peak, the linear running
//! mean square over the last `τ·f_s` samples (a ring of their squares) and the exponential one
//! (ISO 2631-1 §6.1, §6.3.1, §6.3.2, §9.2.2). The sums run in the order the whole-record functions
//! of `comfort::quantities` use, and the running mean squares are the same state machines, so
//! every time-domain quantity equals [`super::evaluate`]'s with `WeightingMethod::Time` bit for
//! bit (`tests`).
//!
//! What needs the whole record is not computed: the exact frequency-domain weighting (its
//! zero-padded FFT spans the record) and the one-third-octave band spectrum. The evaluation's
//! a_w is the sections' ([`AwMethod::Sections`]); how far that is from the exact one is the
//! sections' realisation error over the weighting's bands (`realisation_error_db`, which the
//! evaluation reports; `docs/methods.md` gives it at a ride's 1 kHz). And a steady offset cannot
//! be removed before weighting, as [`super::evaluate`] does above `OFFSET_M_S2`: its mean is known
//! only at the end. [`Stream::offset_m_s2`] tells, and [`Stream::finish`] refuses such a signal,
//! which must then be evaluated whole; [`Stream::finish_with_mean`] weights it as it is, for a
//! signal that has no offset by construction (a simulated ride's seat, from static equilibrium
//! with gravity excluded, whose mean is the motion's `Δv/T`).

use super::quantities::{ExponentialAverage, LinearWindow};
use super::weighting::SectionsFilter;
use super::{AwMethod, Evaluation, Measured, OFFSET_M_S2, Options, WeightingMethod, WeightingName};
use crate::error::Error;
use crate::signal::larger;

/// An evaluation in progress (module docs).
#[derive(Debug, Clone)]
pub struct Stream {
    options: Options,
    fs_hz: f64,
    filter: SectionsFilter,
    realisation_error: (f64, f64),
    linear: LinearWindow,
    exponential: ExponentialAverage,
    /// Samples pushed.
    n: usize,
    /// The first sample that was not finite, with its index.
    not_finite: Option<(usize, f64)>,
    sum_m_s2: f64,
    largest_m_s2: f64,
    sum_squares: f64,
    sum_fourth_powers: f64,
    peak_m_s2: f64,
    /// The largest sum of squares of the linear window (its mean square times its length).
    max_linear_sum: f64,
    max_exponential_ms: f64,
    /// The weighted signal, when asked to keep it.
    weighted_m_s2: Option<Vec<f64>>,
}

impl Stream {
    /// An evaluation of a signal sampled at `fs_hz` with `opt` (its weighting method must be the
    /// time-domain one: the frequency-domain weighting needs the whole record). With `keep`, the
    /// weighted signal is kept too (returned by [`Self::finish`]). Refuses what [`super::evaluate`]
    /// refuses of the sampling rate alone.
    pub fn new(fs_hz: f64, opt: &Options, keep: bool) -> Result<Self, Error> {
        if opt.method != WeightingMethod::Time {
            return Err(Error::InvalidRequest(
                "a streamed evaluation weights by the second-order sections (the time-domain method); the \
                 frequency-domain weighting needs the whole record"
                    .into(),
            ));
        }
        let (digital, realisation_error) = super::rate_checks(fs_hz, opt)?;
        Ok(Stream {
            options: opt.clone(),
            fs_hz,
            filter: digital.filter_state(),
            realisation_error,
            linear: LinearWindow::new(fs_hz, opt.tau_s),
            exponential: ExponentialAverage::new(fs_hz, opt.tau_s),
            n: 0,
            not_finite: None,
            sum_m_s2: 0.0,
            largest_m_s2: 0.0,
            sum_squares: 0.0,
            sum_fourth_powers: 0.0,
            peak_m_s2: 0.0,
            max_linear_sum: 0.0,
            max_exponential_ms: 0.0,
            weighted_m_s2: keep.then(Vec::new),
        })
    }

    /// Adds one sample, m/s².
    #[inline]
    pub fn push(&mut self, x_m_s2: f64) {
        let v = self.filter.step(x_m_s2);
        self.accumulate(x_m_s2, v);
    }

    /// Adds sample `x_m_s2` whose weighted value is `v` (this stream's sections' output).
    #[inline(always)]
    fn accumulate(&mut self, x_m_s2: f64, v: f64) {
        if !x_m_s2.is_finite() && self.not_finite.is_none() {
            self.not_finite = Some((self.n, x_m_s2));
        }
        self.sum_m_s2 += x_m_s2;
        self.largest_m_s2 = larger(self.largest_m_s2, x_m_s2.abs());
        self.sum_squares += v * v;
        self.sum_fourth_powers += v.powi(4);
        self.peak_m_s2 = larger(self.peak_m_s2, v.abs());
        // The window's largest sum, divided once at the end (the same bits: division by the
        // window's length is monotone).
        self.max_linear_sum = larger(self.max_linear_sum, self.linear.push_sum(v));
        self.max_exponential_ms = larger(self.max_exponential_ms, self.exponential.push(v));
        if let Some(w) = &mut self.weighted_m_s2 {
            w.push(v);
        }
        self.n += 1;
    }

    /// Reserves room for `additional` more samples of the kept weighted signal (none when it is
    /// not kept), so that a caller that knows the length never has it copied as it grows.
    pub fn reserve(&mut self, additional: usize) {
        if let Some(w) = &mut self.weighted_m_s2 {
            w.reserve_exact(additional);
        }
    }

    /// The signal's mean when it exceeds the steady offset [`super::evaluate`] removes before
    /// weighting (which a streamed evaluation cannot), else `None`.
    pub fn offset_m_s2(&self) -> Option<f64> {
        let mean = self.sum_m_s2 / self.n.max(1) as f64;
        (mean.abs() > OFFSET_M_S2).then_some(mean)
    }

    /// The evaluation of the samples pushed, and the weighted signal when kept. Refuses what
    /// [`super::evaluate`] refuses of a record (a sample that is not finite, fewer than two
    /// samples, quantities that overflow), and a steady offset ([`Self::offset_m_s2`]).
    pub fn finish(self) -> Result<(Evaluation, Option<Vec<f64>>), Error> {
        // The record's own faults first (`finish_with_mean`), then the offset.
        if let Some(mean) = self.offset_m_s2()
            && self.not_finite.is_none()
            && self.n >= 2
        {
            return Err(Error::InvalidRequest(format!(
                "a steady offset of {mean:.4} m/s² cannot be removed from a streamed evaluation: evaluate the whole \
                 record (a_w method exact)"
            )));
        }
        self.finish_with_mean()
    }

    /// [`Self::finish`] for a signal without an offset by construction: its mean, whatever it
    /// is, is weighted with the rest (module docs).
    pub fn finish_with_mean(self) -> Result<(Evaluation, Option<Vec<f64>>), Error> {
        if let Some((i, x)) = self.not_finite {
            return Err(Error::data(format!("sample {i} is {x} (not finite)")));
        }
        if self.n < 2 {
            return Err(Error::data("fewer than two samples"));
        }
        let (n, fs_hz) = (self.n, self.fs_hz);
        let opt = &self.options;
        let aw = (self.sum_squares / n as f64).sqrt();
        let measured = Measured {
            aw_method: AwMethod::Sections,
            aw_m_s2: aw,
            aw_time_m_s2: aw,
            aw_band_m_s2: None,
            bands: Vec::new(),
            vdv_m_s175: (self.sum_fourth_powers / fs_hz).powf(0.25),
            mtvv_m_s2: (self.max_linear_sum / self.linear.len() as f64).sqrt(),
            mtvv_exp_m_s2: self.max_exponential_ms.sqrt(),
            peak_m_s2: self.peak_m_s2,
            msdv_m_s15: (opt.weighting == WeightingName::Wf).then(|| (self.sum_squares / fs_hz).sqrt()),
        };
        let warnings = super::record_warnings(fs_hz, n, opt, self.realisation_error);
        let evaluation = super::assemble(
            fs_hz,
            n,
            opt,
            measured,
            self.realisation_error,
            self.largest_m_s2,
            warnings,
        )?;
        Ok((evaluation, self.weighted_m_s2))
    }
}

/// The streamed evaluations of several outputs of one record (a ride's seats), fed together:
/// each output's [`Stream`], and two of them that weight alike (the same weighting at the same
/// rate: their sections bit for bit) filtered in the two lanes of one cascade. Every stream's
/// numbers are those it gives alone, bit for bit (`tests`); the pair takes the instructions of
/// one (the sections are most of a stream's cost per sample).
#[derive(Debug, Clone, Default)]
pub struct StreamSet {
    /// Each output's index in a record's outputs and its evaluation.
    streams: Vec<(usize, Stream)>,
    /// Pairs `(i, j)` of `streams` filtered in lanes, with their cascade; the lanes' state is
    /// theirs while paired (their own filters' state is set again by [`Self::into_streams`]).
    pairs: Vec<(usize, usize, SectionsFilter<2>)>,
    /// The streams in no pair.
    alone: Vec<usize>,
}

impl StreamSet {
    /// The evaluations `streams`, each of the output `y[index]` of a record's samples: paired
    /// in order, each with the first later one that weights alike.
    pub fn new(streams: Vec<(usize, Stream)>) -> Self {
        let mut paired = vec![false; streams.len()];
        let (mut pairs, mut alone) = (Vec::new(), Vec::new());
        for i in 0..streams.len() {
            if paired[i] {
                continue;
            }
            let partner =
                (i + 1..streams.len()).find(|&j| !paired[j] && streams[i].1.filter.same_sections(&streams[j].1.filter));
            match partner {
                Some(j) => {
                    paired[j] = true;
                    pairs.push((i, j, SectionsFilter::pair(&streams[i].1.filter, &streams[j].1.filter)));
                }
                None => alone.push(i),
            }
        }
        StreamSet { streams, pairs, alone }
    }

    /// Adds one sample of the record: `y` holds every output.
    #[inline]
    pub fn push(&mut self, y: &[f64]) {
        for (i, j, filter) in &mut self.pairs {
            let (a, b) = (y[self.streams[*i].0], y[self.streams[*j].0]);
            let [va, vb] = filter.step_lanes([a, b]);
            self.streams[*i].1.accumulate(a, va);
            self.streams[*j].1.accumulate(b, vb);
        }
        for &i in &self.alone {
            let (o, stream) = &mut self.streams[i];
            stream.push(y[*o]);
        }
    }

    /// The evaluations, in the order given, each as if it had been fed alone.
    pub fn into_streams(mut self) -> Vec<(usize, Stream)> {
        for (i, j, filter) in &self.pairs {
            self.streams[*i].1.filter = filter.lane(0);
            self.streams[*j].1.filter = filter.lane(1);
        }
        self.streams
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::comfort::{WeightingName, evaluate_weighted};

    /// The time-domain quantities of `e` are those of `want` to the bit.
    fn same_time_domain_bits(label: &str, e: &Evaluation, want: &Evaluation) {
        for (name, a, b) in [
            ("aw_time", e.aw_time_m_s2, want.aw_time_m_s2),
            ("vdv", e.vdv_m_s175, want.vdv_m_s175),
            ("mtvv", e.mtvv_m_s2, want.mtvv_m_s2),
            ("mtvv_exp", e.mtvv_exp_m_s2, want.mtvv_exp_m_s2),
            ("peak", e.peak_m_s2, want.peak_m_s2),
            ("crest", e.crest_factor, want.crest_factor),
        ] {
            assert_eq!(a.to_bits(), b.to_bits(), "{label} {name}: {a} against {b}");
        }
    }

    /// A ride-like seat signal: a decaying 1.3 Hz body mode, a 9 Hz wheel-hop component, a shock
    /// (up and down) at 6 s and a little broadband content, mean below the offset.
    fn signal(n: usize, fs_hz: f64) -> Vec<f64> {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        (0..n)
            .map(|k| {
                let t = k as f64 / fs_hz;
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let noise = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                let shock = if (6.0..6.05).contains(&t) {
                    3.0
                } else if (6.05..6.1).contains(&t) {
                    -3.0
                } else {
                    0.0
                };
                0.8 * (std::f64::consts::TAU * 1.3 * t).sin() * (-0.05 * t).exp()
                    + 0.3 * (std::f64::consts::TAU * 9.0 * t).sin()
                    + shock
                    + 0.2 * noise
            })
            .collect()
    }

    #[test]
    fn every_time_domain_quantity_is_the_whole_record_evaluation_s_bit_for_bit() {
        let fs = 1000.0;
        for w in [
            WeightingName::Wk,
            WeightingName::Wd,
            WeightingName::Wf,
            WeightingName::Wc,
        ] {
            let x = signal(20_000, fs);
            let opt = Options::new(w);
            let (whole, weighted) = evaluate_weighted(&x, fs, &opt).unwrap();
            let mut s = Stream::new(fs, &opt, true).unwrap();
            x.iter().for_each(|&v| s.push(v));
            assert_eq!(s.offset_m_s2(), None);
            let (e, kept) = s.finish().unwrap();
            assert_eq!(kept.unwrap(), weighted, "{w:?}: the weighted signal");
            assert_eq!(e.aw_method, AwMethod::Sections);
            assert_eq!(e.aw_m_s2, whole.aw_time_m_s2, "{w:?}: a_w is the sections'");
            same_time_domain_bits(&format!("{w:?}"), &e, &whole);
            assert_eq!((e.aw_band_m_s2, e.bands.len()), (None, 0));
            assert_eq!(e.msdv_m_s15.is_some(), w == WeightingName::Wf);
            assert_eq!(e.warnings, whole.warnings);
            assert_eq!(e.realisation_error_db, whole.realisation_error_db);
            // The sections at 1 kHz against the exact weighting of the same record.
            let rel = (e.aw_m_s2 / whole.aw_m_s2 - 1.0).abs();
            assert!(
                rel < 2e-3,
                "{w:?}: sections {} against exact {}: {rel:e}",
                e.aw_m_s2,
                whole.aw_m_s2
            );
        }
    }

    /// A set of three seats, two weighted alike (paired in lanes) and one not, gives each
    /// seat's evaluation and weighted signal alone bit for bit, and hands each stream back in
    /// its own state: fed the first half together and the rest alone, as fed alone throughout.
    #[test]
    fn a_set_of_streams_is_each_stream_alone_bit_for_bit() {
        let (fs, n) = (1000.0, 12_000);
        let base = signal(n, fs);
        let records: Vec<Vec<f64>> = (0..3)
            .map(|r| {
                base.iter()
                    .enumerate()
                    .map(|(k, x)| x * (1.0 + 0.3 * r as f64) + 0.01 * ((k * (r + 2)) % 7) as f64)
                    .collect()
            })
            .collect();
        let weightings = [WeightingName::Wk, WeightingName::Wd, WeightingName::Wk];
        let alone = |r: usize| Stream::new(fs, &Options::new(weightings[r]), true).unwrap();
        // Outputs 4, 1 and 2 of a record of five.
        let outputs = [4, 1, 2];
        let set_of = || StreamSet::new((0..3).map(|r| (outputs[r], alone(r))).collect());
        let row = |k: usize| {
            let mut y = [f64::NAN; 5];
            for r in 0..3 {
                y[outputs[r]] = records[r][k];
            }
            y
        };
        let mut set = set_of();
        assert_eq!((set.pairs.len(), set.alone.len()), (1, 1), "the two Wk seats paired");
        (0..n).for_each(|k| set.push(&row(k)));
        let mut half = set_of();
        (0..n / 2).for_each(|k| half.push(&row(k)));
        let mut half = half.into_streams();
        for (r, (_, stream)) in half.iter_mut().enumerate() {
            records[r][n / 2..].iter().for_each(|&x| stream.push(x));
        }
        for (r, ((o, together), (_, continued))) in set.into_streams().into_iter().zip(half).enumerate() {
            assert_eq!(o, outputs[r]);
            let mut single = alone(r);
            records[r].iter().for_each(|&x| single.push(x));
            let (want, want_signal) = single.finish_with_mean().unwrap();
            for (name, stream) in [("together", together), ("half together", continued)] {
                let (e, kept) = stream.finish_with_mean().unwrap();
                assert_eq!(kept, want_signal, "seat {r} {name}: the weighted signal");
                assert_eq!(e.aw_m_s2.to_bits(), want.aw_m_s2.to_bits(), "seat {r} {name} aw");
                same_time_domain_bits(&format!("seat {r} {name}"), &e, &want);
            }
        }
    }

    #[test]
    fn what_the_whole_record_evaluation_refuses_the_stream_refuses_and_an_offset_too() {
        let fs = 1000.0;
        let opt = Options::new(WeightingName::Wk);
        assert!(Stream::new(0.0, &opt, false).is_err());
        assert!(Stream::new(0.5, &opt, false).is_err(), "Nyquist below the range");
        let freq = Options {
            method: WeightingMethod::Frequency,
            ..opt.clone()
        };
        assert!(Stream::new(fs, &freq, false).is_err());
        for tau_s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let bad = Options { tau_s, ..opt.clone() };
            let e = Stream::new(fs, &bad, false).unwrap_err().to_string();
            assert!(e.contains("time constant"), "{tau_s}: {e}");
            assert!(crate::comfort::evaluate(&signal(100, fs), fs, &bad).is_err());
        }
        // A window far longer than the record holds only the record (10¹³ samples asked).
        let long = Options {
            tau_s: 1e10,
            ..opt.clone()
        };
        let e = crate::comfort::evaluate(&signal(2000, fs), fs, &long).unwrap();
        assert!(e.mtvv_m_s2 > 0.0 && e.mtvv_m_s2 < 1e-4);
        let mut s = Stream::new(fs, &opt, false).unwrap();
        s.push(1.0);
        assert!(s.clone().finish().unwrap_err().to_string().contains("fewer than two"));
        s.push(f64::NAN);
        s.push(0.0);
        let e = s.finish().unwrap_err().to_string();
        assert!(e.contains("sample 1 is NaN"), "{e}");
        // Gravity left in: the whole-record evaluation removes it, the stream cannot.
        let mut s = Stream::new(fs, &opt, false).unwrap();
        signal(5000, fs).iter().for_each(|&v| s.push(v + 9.81));
        assert!((s.offset_m_s2().unwrap() - 9.81).abs() < 0.05);
        let e = s.clone().finish().unwrap_err().to_string();
        assert!(e.contains("steady offset") && e.contains("exact"), "{e}");
        // Weighted as it is, the offset is the sections' step response: it decays, but not within
        // the first second, so the offset adds to a_w and dominates the MTVV.
        let (with_mean, _) = s.finish_with_mean().unwrap();
        let mut centred = Stream::new(fs, &opt, false).unwrap();
        signal(5000, fs).iter().for_each(|&v| centred.push(v));
        let (centred, _) = centred.finish_with_mean().unwrap();
        assert!(with_mean.aw_m_s2 > centred.aw_m_s2 && with_mean.mtvv_m_s2 > 2.0 * centred.mtvv_m_s2);
    }
}
