//! The Welch estimator against a direct DFT, Parseval, exact tones and the
//! segment rule.

use biped_signal::{Detrend, Welch, WelchError, WelchSettings, welch};
use proptest::prelude::*;
use std::f64::consts::PI;

fn settings(rate: f64, n: usize, overlap: usize, detrend: Detrend) -> WelchSettings {
    WelchSettings { rate_hz: rate, segment: n, overlap, detrend }
}

fn tone(a: f64, f: f64, rate: f64, len: usize, phase: f64) -> Vec<f64> {
    (0..len).map(|k| a * (2.0 * PI * f * k as f64 / rate + phase).sin()).collect()
}

/// The periodogram average written out with an O(n²) DFT, windows at
/// 0, hop, 2 hop, … (an independent formulation of the estimate).
fn direct(x: &[f64], s: WelchSettings) -> Vec<f64> {
    let n = s.segment;
    let hop = n - s.overlap;
    let w: Vec<f64> = (0..n).map(|j| (PI * j as f64 / n as f64).sin().powi(2)).collect();
    let u: f64 = w.iter().map(|v| v * v).sum();
    let mut sum = vec![0.0; n / 2 + 1];
    let mut m = 0;
    let mut start = 0;
    while start + n <= x.len() {
        let seg = &x[start..start + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        let c = (n as f64 - 1.0) / 2.0;
        let slope = seg.iter().enumerate().map(|(j, v)| (j as f64 - c) * (v - mean)).sum::<f64>()
            / (0..n).map(|j| (j as f64 - c).powi(2)).sum::<f64>();
        let y: Vec<f64> = seg
            .iter()
            .enumerate()
            .map(|(j, v)| match s.detrend {
                Detrend::None => *v,
                Detrend::Constant => v - mean,
                Detrend::Linear => v - mean - slope * (j as f64 - c),
            })
            .zip(&w)
            .map(|(v, w)| v * w)
            .collect();
        for (k, out) in sum.iter_mut().enumerate() {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in y.iter().enumerate() {
                let a = -2.0 * PI * (j * k) as f64 / n as f64;
                re += v * a.cos();
                im += v * a.sin();
            }
            let ck = if k == 0 || (n.is_multiple_of(2) && k == n / 2) { 1.0 } else { 2.0 };
            *out += ck * (re * re + im * im) / (s.rate_hz * u);
        }
        m += 1;
        start += hop;
    }
    sum.iter().map(|v| if m > 0 { v / m as f64 } else { 0.0 }).collect()
}

#[test]
fn equals_a_direct_dft_of_each_window() {
    // a chirp plus a step: every bin is excited
    let x: Vec<f64> =
        (0..700).map(|k| (0.002 * (k * k) as f64).sin() + if k > 350 { 0.7 } else { 0.0 }).collect();
    for (n, overlap, detrend) in [
        (64, 32, Detrend::Linear),
        (100, 25, Detrend::Constant),
        (37, 0, Detrend::None),
        (128, 127, Detrend::Linear),
    ] {
        let s = settings(500.0, n, overlap, detrend);
        let got = welch(&x, s).unwrap();
        let want = direct(&x, s);
        assert_eq!(got.psd.len(), want.len());
        assert_eq!(got.windows, (x.len() - n) / (n - overlap) + 1);
        let peak = want.iter().fold(0.0f64, |a, b| a.max(*b));
        for (k, (g, w)) in got.psd.iter().zip(&want).enumerate() {
            assert!((g - w).abs() <= 1e-10 * peak, "n {n} bin {k}: {g} against {w}");
        }
        assert_eq!(got.df, 500.0 / n as f64);
    }
}

#[test]
fn one_window_integrates_to_the_window_weighted_mean_square() {
    let x: Vec<f64> = (0..256).map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0).collect();
    let s = welch(&x, settings(1000.0, 256, 0, Detrend::None)).unwrap();
    let w: Vec<f64> = (0..256).map(|j| (PI * j as f64 / 256.0).sin().powi(2)).collect();
    let want =
        x.iter().zip(&w).map(|(v, w)| (v * w).powi(2)).sum::<f64>() / w.iter().map(|w| w * w).sum::<f64>();
    assert!((s.total_power() - want).abs() < 1e-12 * want, "{} against {want}", s.total_power());
}

#[test]
fn a_bin_centred_tone_has_power_a_squared_over_two_in_its_main_lobe() {
    let (rate, n) = (1000.0, 128);
    let df = rate / n as f64;
    for (bin, a) in [(16, 2.0), (40, 0.3), (5, 1.0)] {
        let f = bin as f64 * df;
        let x = tone(a, f, rate, 2000, 0.4);
        let s = welch(&x, settings(rate, n, n / 2, Detrend::None)).unwrap();
        let lobe = s.band_power(f - 1.5 * df, f + 1.5 * df);
        assert!((lobe - a * a / 2.0).abs() < 1e-12, "bin {bin}: {lobe}");
        // nothing outside the main lobe
        assert!((s.total_power() - lobe).abs() < 1e-12, "bin {bin}: leaked {}", s.total_power() - lobe);
    }
}

#[test]
fn a_ramp_and_a_constant_leave_no_power_after_their_trend_is_removed() {
    let ramp: Vec<f64> = (0..500).map(|k| 3.0 + 0.01 * k as f64).collect();
    let lin = welch(&ramp, settings(1000.0, 128, 64, Detrend::Linear)).unwrap();
    assert!(lin.total_power() < 1e-24, "{}", lin.total_power());
    let constant = welch(&[5.0; 500], settings(1000.0, 128, 64, Detrend::Constant)).unwrap();
    assert!(constant.total_power() < 1e-24);
    // the mean alone does not remove a ramp
    assert!(welch(&ramp, settings(1000.0, 128, 64, Detrend::Constant)).unwrap().total_power() > 1e-3);
}

#[test]
fn windows_never_straddle_a_segment_boundary() {
    let mut w = Welch::new(settings(1000.0, 64, 32, Detrend::Constant)).unwrap();
    (0..200).for_each(|_| w.push(1.0));
    w.restart();
    (0..200).for_each(|_| w.push(-4.0));
    // the jump between the segments is not seen
    assert!(w.spectrum().total_power() < 1e-24);
    assert_eq!(w.windows(), 2 * ((200 - 64) / 32 + 1));
    // without the restart it is
    let mut j = Welch::new(settings(1000.0, 64, 32, Detrend::Constant)).unwrap();
    (0..200).for_each(|_| j.push(1.0));
    (0..200).for_each(|_| j.push(-4.0));
    assert!(j.spectrum().total_power() > 0.1);
    // a segment shorter than a window adds nothing
    let mut s = Welch::new(settings(1000.0, 64, 32, Detrend::Constant)).unwrap();
    (0..63).for_each(|k| s.push(k as f64));
    assert_eq!(s.windows(), 0);
    assert!(s.spectrum().psd.iter().all(|p| *p == 0.0));
}

#[test]
fn white_noise_power_is_its_variance_and_spread_evenly() {
    // a fixed linear congruential generator, uniform on [-1, 1): variance 1/3
    let mut state: u64 = 12345;
    let x: Vec<f64> = (0..200_000)
        .map(|_| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect();
    let s = welch(&x, settings(1000.0, 256, 128, Detrend::None)).unwrap();
    assert!((s.total_power() - 1.0 / 3.0).abs() < 0.01, "{}", s.total_power());
    // half of the band above 250 Hz holds half the power
    assert!((s.share_above(250.0) - 0.5).abs() < 0.02, "{}", s.share_above(250.0));
}

#[test]
fn bad_settings_are_refused_by_field() {
    let bad = [
        (settings(0.0, 64, 0, Detrend::None), "rate_hz"),
        (settings(f64::NAN, 64, 0, Detrend::None), "rate_hz"),
        (settings(1.0, 1, 0, Detrend::None), "segment"),
        (settings(1.0, Welch::MAX_SEGMENT + 1, 0, Detrend::None), "segment"),
        (settings(1.0, 64, 64, Detrend::None), "overlap"),
    ];
    for (s, field) in bad {
        let e: WelchError = Welch::new(s).unwrap_err();
        assert_eq!(e.field(), field, "{e}");
        assert!(e.to_string().starts_with(field), "{e}");
    }
}

proptest! {
    #[test]
    fn the_estimate_scales_with_the_square_of_the_signal(
        x in prop::collection::vec(-10.0f64..10.0, 64..400),
        a in -5.0f64..5.0,
    ) {
        let s = settings(100.0, 32, 16, Detrend::Linear);
        let p = welch(&x, s).unwrap();
        let y: Vec<f64> = x.iter().map(|v| a * v).collect();
        let q = welch(&y, s).unwrap();
        let peak = p.psd.iter().fold(0.0f64, |m, v| m.max(*v));
        for (pk, qk) in p.psd.iter().zip(&q.psd) {
            prop_assert!((qk - a * a * pk).abs() <= 1e-9 * a * a * peak + 1e-300);
        }
        prop_assert!(p.psd.iter().all(|v| *v >= 0.0));
    }
}
