//! The run's torque spectra against a Welch estimate of its own samples,
//! and what they show of the sgn SMC's chattering.

use crate::common;

use biped_core::Validate;
use biped_sim::{SimSettings, band_power, torque_spectra};

/// Each motor's band power from the samples, a segment per phase occurrence.
fn offline(samples: &[biped_sim::Sample], settings: &SimSettings) -> [biped_sim::BandPower; 6] {
    let spectra = torque_spectra(samples, settings).unwrap();
    std::array::from_fn(|i| band_power(&spectra[i], settings.metrics.spectrum_cutoff_hz))
}

#[test]
fn the_run_s_spectra_are_the_welch_estimates_of_its_torques() {
    let settings = SimSettings::default();
    for name in ["smc", "smc-bl", "fuzzy"] {
        let (outcome, m, samples) = common::samples(name, 1, settings);
        assert_eq!(outcome, biped_sim::Outcome::Completed, "{name}");
        let want = offline(&samples, &settings);
        let got = &m.chattering.spectrum;
        assert_eq!(got.cutoff_hz, settings.metrics.spectrum_cutoff_hz);
        assert!((got.window - 0.128).abs() < 1e-12);
        for (i, (g, w)) in got.torque.iter().zip(&want).enumerate() {
            assert_eq!(g.windows, w.windows, "{name} motor {i}");
            assert!(g.windows > 40, "{name} motor {i}: {} windows", g.windows);
            assert!((g.rms_above - w.rms_above).abs() <= 1e-12 * w.rms_above.max(1e-300), "{name} motor {i}");
            assert!((g.share_above - w.share_above).abs() <= 1e-12, "{name} motor {i}");
        }
    }
}

#[test]
fn the_sgn_smc_s_torque_power_sits_above_the_cutoff_and_the_boundary_layer_s_does_not() {
    let settings = SimSettings::default();
    let spectrum = |name| common::samples(name, 1, settings).1.chattering.spectrum;
    let (sgn, bl) = (spectrum("smc"), spectrum("smc-bl"));
    assert!(
        sgn.rms_above() >= 10.0 * bl.rms_above(),
        "sgn {} N m, boundary layer {} N m",
        sgn.rms_above(),
        bl.rms_above()
    );
    assert!(sgn.max_share_above() > 0.5, "{}", sgn.max_share_above());
    assert!(bl.max_share_above() < 0.05, "{}", bl.max_share_above());
}

#[test]
fn a_spectrum_window_out_of_range_is_refused_by_name() {
    for window in [0.0, 1e-3, 20.0, f64::NAN] {
        let mut s = SimSettings::default();
        s.metrics.spectrum_window = window;
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains("metrics.spectrum_window"), "{window}: {e}");
    }
    let mut s = SimSettings::default();
    s.metrics.spectrum_cutoff_hz = 600.0;
    assert!(s.validate().unwrap_err().to_string().contains("metrics.spectrum_cutoff_hz"));
}
