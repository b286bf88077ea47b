//! Chattering beyond one number: the torques' Welch spectra, the sliding
//! variables' phase portraits `(s, ṡ)` and the switching gains over time.

use super::{
    DSP_COORDS, DSP_TIME, MOTORS, RunTrace, SSP_COORDS, TIME, reference_run, shade, trace, trace_local,
};
use biped_core::Phase;
use biped_plot::{Axes, Figure, LegendPlace, PALETTE, Series, Style};
use biped_sim::{Sample, Signal, SimSettings, torque_spectra};

/// Quantile of `|s|` and `|ṡ|` that scales each coordinate of a phase
/// portrait: a few post-impact samples would otherwise set the scale and
/// hide the sliding regime (the axis labels say so).
pub const PORTRAIT_QUANTILE: f64 = 0.99;

/// Length of the single-support stretch of a phase portrait \[s\].
pub const PORTRAIT_SSP_WINDOW: f64 = 1.0;

/// The Welch spectra of the commanded torques `τ1..τ5, τ0`, one panel per
/// motor and one series per run (`log10` of the one-sided density, bins
/// above 0 Hz; `runs` with the settings each ran with, whose
/// `metrics.spectrum_*` set the windows), the band at or above the
/// spectral cutoff of the first run shaded: the spectra whose integral
/// above the cutoff is `metrics.chattering.spectrum`.
#[must_use]
pub fn torque_spectra_figure(title: &str, runs: &[(&RunTrace, &SimSettings)]) -> Figure {
    let spectra: Vec<_> = runs.iter().map(|(r, s)| torque_spectra(&r.samples, s).ok()).collect();
    let band = runs.first().map(|(_, s)| (s.metrics.spectrum_cutoff_hz, 0.5 / s.control_dt));
    let mut fig = Figure::new(title).columns(2);
    for (j, (name, joint)) in MOTORS.iter().enumerate() {
        let mut axes =
            Axes::new(format!("{name} ({joint})"), "frequency [Hz]", format!("log10 PSD {name} [N² m²/Hz]"));
        for (i, ((run, _), sp)) in runs.iter().zip(&spectra).enumerate() {
            let Some(sp) = sp else { continue };
            let s = &sp[j];
            let pts: Vec<(f64, f64)> = s
                .psd
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, p)| (k as f64 * s.df, if *p > 0.0 { p.log10() } else { f64::NAN }))
                .collect();
            axes = run.series(i, run.label.clone(), pts, Style::Line).into_iter().fold(axes, Axes::series);
        }
        if let Some((f_c, nyquist)) = band {
            axes = axes.span(f_c, nyquist, format!("≥ {} Hz", crate::reproduce::sig(f_c)));
        }
        fig = fig.panel(axes.legend(j == 0).legend_place(LegendPlace::Right));
    }
    fig
}

/// The longest stretch of consecutive samples in `phase`, as a range of
/// indices.
fn longest(samples: &[Sample], phase: Phase) -> Option<std::ops::Range<usize>> {
    let mut best: Option<std::ops::Range<usize>> = None;
    let mut start = None;
    for (i, s) in samples.iter().enumerate() {
        if s.phase == phase {
            start.get_or_insert(i);
        }
        let ends = s.phase != phase || i + 1 == samples.len();
        if ends && let Some(a) = start.take() {
            let b = if s.phase == phase { i + 1 } else { i };
            if best.as_ref().is_none_or(|r| b - a > r.len()) {
                best = Some(a..b);
            }
        }
    }
    best
}

/// The `q`-quantile of `|v|` over the finite values (0 for none).
fn abs_quantile(v: impl Iterator<Item = f64>, q: f64) -> f64 {
    let mut a: Vec<f64> = v.filter(|x| x.is_finite()).map(f64::abs).collect();
    if a.is_empty() {
        return 0.0;
    }
    a.sort_by(f64::total_cmp);
    a[((a.len() - 1) as f64 * q).round() as usize]
}

/// One phase portrait panel: `(s_c, ṡ_c)` of every controlled coordinate
/// `c` of `phase` over `samples` (one stretch of that phase), `ṡ` the
/// forward difference over one control period, each coordinate scaled by
/// its own [`PORTRAIT_QUANTILE`] of `|s_c|` and `|ṡ_c|` (stated in the
/// legend), so that every coordinate's portrait shows whatever its size.
fn portrait(title: String, samples: &[Sample], phase: Phase) -> Axes {
    use crate::reproduce::sig;
    let coords: &[(&str, &str)] = match phase {
        Phase::Ssp => &SSP_COORDS,
        Phase::Dsp => &DSP_COORDS,
    };
    let q = format!("{:.0}", 100.0 * PORTRAIT_QUANTILE);
    let mut axes = Axes::new(title, format!("s / p{q}(|s|)"), format!("(ds/dt) / p{q}(|ds/dt|)"))
        .x_range(-1.2, 1.2)
        .y_range(-1.2, 1.2);
    for (j, (name, _)) in coords.iter().enumerate() {
        let pts: Vec<(f64, f64)> = samples
            .windows(2)
            .map(|w| {
                let (a, b) =
                    (w[0].control.signal(Signal::Sliding)[j], w[1].control.signal(Signal::Sliding)[j]);
                (a, (b - a) / (w[1].t - w[0].t))
            })
            .collect();
        let sx = abs_quantile(pts.iter().map(|p| p.0), PORTRAIT_QUANTILE);
        let sy = abs_quantile(pts.iter().map(|p| p.1), PORTRAIT_QUANTILE);
        let scale = |v: f64, by: f64| if by > 0.0 { v / by } else { 0.0 };
        let scaled = pts.iter().map(|&(x, y)| (scale(x, sx), scale(y, sy))).collect();
        let label = format!("{name}: {} rad/s, {} rad/s²", sig(sx), sig(sy));
        axes = axes.series(Series::new(label, scaled).style(Style::Line).color(PALETTE[j % PALETTE.len()]));
    }
    axes.legend_place(LegendPlace::Right)
}

/// Phase portraits `(s, ṡ)` of the sliding variables, a row per run: the
/// middle [`PORTRAIT_SSP_WINDOW`] of its longest single support and its
/// longest double support, one series per controlled coordinate. A
/// sliding mode shows as a motion pressed onto `s = 0` (sgn: zig-zag across
/// it; a boundary layer: a smooth approach), a reaching phase as a path
/// towards it.
#[must_use]
pub fn phase_portrait_figure(title: &str, runs: &[&RunTrace]) -> Figure {
    // wide panels: the legend, with each coordinate's scale, goes beside the data
    let mut fig = Figure::new(title).columns(2).panel_size(760.0, 340.0);
    for r in runs {
        let s = &r.samples;
        if let Some(range) = longest(s, Phase::Ssp) {
            let stretch = &s[range];
            let dt = match stretch {
                [a, b, ..] => b.t - a.t,
                _ => 1.0,
            };
            let keep = ((PORTRAIT_SSP_WINDOW / dt).round() as usize).clamp(2, stretch.len().max(2));
            let from = stretch.len().saturating_sub(keep) / 2;
            let window = &stretch[from..(from + keep).min(stretch.len())];
            let (a, b) = (window[0].t, window[window.len() - 1].t);
            fig = fig.panel(portrait(format!("{}: SSP {a:.2}–{b:.2} s", r.legend()), window, Phase::Ssp));
        }
        if let Some(range) = longest(s, Phase::Dsp) {
            let stretch = &s[range];
            let (a, b) = (stretch[0].t, stretch[stretch.len() - 1].t);
            fig = fig.panel(portrait(format!("{}: DSP {a:.2}–{b:.2} s", r.legend()), stretch, Phase::Dsp));
        }
    }
    fig
}

/// `which` (the switching gain `K` or the `η` used) over time, per
/// controlled coordinate: six single-support panels (double support shaded)
/// and five double-support panels in phase-local time, one series per run.
#[must_use]
pub fn gain_figure(title: &str, runs: &[&RunTrace], which: Signal) -> Figure {
    let (symbol, what) = match which {
        Signal::Eta => ("η", "η used"),
        _ => ("K", "switching gain K"),
    };
    let mut fig = Figure::new(title).columns(3);
    for phase in [Phase::Ssp, Phase::Dsp] {
        let (tag, coords): (&str, &[(&str, &str)]) = match phase {
            Phase::Ssp => ("SSP", &SSP_COORDS),
            Phase::Dsp => ("DSP", &DSP_COORDS),
        };
        for (j, (name, joint)) in coords.iter().enumerate() {
            let time = if phase == Phase::Dsp { DSP_TIME } else { TIME };
            let mut axes =
                Axes::new(format!("{tag} {what}, {name} ({joint})"), time, format!("{symbol} [N m]"));
            let mut top: f64 = 0.0;
            for (i, r) in runs.iter().enumerate() {
                let f = |s: &Sample| s.control.signal(which)[j];
                let pts = match phase {
                    Phase::Dsp => trace_local(&r.samples, phase, f),
                    Phase::Ssp => trace(&r.samples, Some(phase), f),
                };
                top = pts.iter().map(|p| p.1).filter(|v| v.is_finite()).fold(top, f64::max);
                axes = r.series(i, r.legend(), pts, Style::Step).into_iter().fold(axes, Axes::series);
            }
            // from 0: a gain that never vanishes shows as one
            axes = axes.y_range(0.0, if top > 0.0 { 1.1 * top } else { 1.0 });
            let axes = axes.legend(phase == Phase::Ssp && j == 0).legend_place(LegendPlace::Right);
            fig = fig.panel(match phase {
                Phase::Dsp => axes,
                Phase::Ssp => shade(axes, reference_run(runs)),
            });
        }
    }
    fig
}
