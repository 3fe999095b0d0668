"""Figures of the tools/ scripts: spectral density, error bars and file output, on numpy only
(matplotlib is imported by the caller).

    from screwdem.plotting import power_spectral_density, interval_bars, save_figure
    s = power_spectral_density(rate, dt)            # one-sided PSD [(unit)^2/Hz], no zero padding
    bars = interval_bars(means, ci_low, ci_high)     # 2 x n bar lengths; NaN (no bar) if undefined
    save_figure(fig, "out/feed_rate.png")           # out/feed_rate.png (300 dpi) and .pdf

Conventions (docs/output.md, "Plots"): every figure is written as a PNG at 300 dpi and as a PDF;
error bars are drawn only where an interval was computed, never as zero-width bars; spectra are
one-sided power spectral densities whose integral over 0 < f < 1/(2 dt) is the variance of the
series (Parseval), with the frequency resolution of the data, not of a padded grid.
"""

from dataclasses import dataclass
import math
import os

import numpy as np

PNG_DPI = 300


def save_figure(fig, path, dpi=PNG_DPI):
    """Writes `fig` as PATH.png at `dpi` and PATH.pdf (path with or without .png/.pdf); returns
    the two paths."""
    stem, ext = os.path.splitext(path)
    if ext.lower() not in (".png", ".pdf"):
        stem = path
    directory = os.path.dirname(stem)
    if directory:
        os.makedirs(directory, exist_ok=True)
    png, pdf = stem + ".png", stem + ".pdf"
    fig.savefig(png, dpi=dpi)
    fig.savefig(pdf)
    return png, pdf


@dataclass
class Spectrum:
    """A one-sided power spectral density.

    frequency [Hz] of each bin (0, df, 2 df, ..., up to 1/(2 dt)); density [(unit of x)^2/Hz];
    resolution_hz = df = 1/(segment_length dt), the spacing of independent bins; enbw_hz, the
    equivalent noise bandwidth of the taper (1.5 df for Hann); segments averaged (1: a tapered
    periodogram, > 1: Welch) and segment_seconds, the duration of each."""

    frequency: np.ndarray
    density: np.ndarray
    resolution_hz: float
    enbw_hz: float
    segments: int
    segment_seconds: float
    window: str

    def variance(self):
        """Integral of the density over 0 < f <= 1/(2 dt), the DC bin excluded [(unit)^2]."""
        return float(np.sum(self.density[1:]) * self.resolution_hz)

    def describe(self, tau=0.0):
        """One line for a legend or caption: method, segments and the resolution (also in 1/tau)."""
        method = ("periodogram" if self.segments == 1 else f"Welch, {self.segments} segments of "
                  f"{self.segment_seconds:.3g} s, 50 % overlap")
        res = f"Δf = {self.resolution_hz:.3g} Hz"
        if tau > 0:
            res += f" = {self.resolution_hz * tau:.3g}/τ"
        return f"{self.window.capitalize()} {method}; {res}"


def _taper(n, window):
    if window == "hann":
        # Sampled at (i + 1/2)/n, as screwdem::measure does: no zero end weights.
        return 0.5 - 0.5 * np.cos(2.0 * np.pi * (np.arange(n) + 0.5) / n)
    if window in ("rectangular", "boxcar", "none"):
        return np.ones(n)
    raise ValueError(f"unknown window '{window}' (hann or rectangular)")


def power_spectral_density(x, dt, segment_length=None, window="hann"):
    """One-sided PSD of the series x sampled every dt [s], its mean removed per segment.

    With segment_length None (or >= len(x)) a tapered periodogram of the whole series; otherwise
    Welch's method: segments of segment_length samples overlapping by half, their periodograms
    averaged (Welch 1967, IEEE Trans. Audio Electroacoust. 15, 70). Each periodogram is
    S_k = c dt |sum_i w_i x_i e^{-2 pi i k i / L}|^2 / sum_i w_i^2, c = 2 except at f = 0 and at
    the Nyquist bin (c = 1), so that sum_k S_k df is the (taper-weighted) variance of x
    (Heinzel, Ruediger & Schilling 2002, "Spectrum and spectral density estimation by the DFT",
    eqs. 19, 24). No zero padding: the bins are the independent ones, df = 1/(L dt)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if not dt > 0:
        raise ValueError("dt must be > 0 [s]")
    if n < 2:
        raise ValueError("a spectrum needs at least 2 samples")
    length = n if segment_length is None or segment_length >= n else int(segment_length)
    if length < 2:
        raise ValueError("segment_length must be >= 2 samples")
    step = max(1, length // 2)
    starts = range(0, n - length + 1, step)
    w = _taper(length, window)
    scale = dt / np.sum(w * w)
    total = None
    for s in starts:
        seg = x[s:s + length]
        p = np.abs(np.fft.rfft(w * (seg - seg.mean()))) ** 2 * scale
        p[1:] *= 2.0
        if length % 2 == 0:
            p[-1] /= 2.0  # the Nyquist bin has no negative-frequency twin
        total = p if total is None else total + p
    count = len(starts)
    df = 1.0 / (length * dt)
    enbw = df * length * np.sum(w * w) / np.sum(w) ** 2
    return Spectrum(np.arange(len(total)) * df, total / count, df, float(enbw), count, length * dt, window)


def interval_bars(value, low, high):
    """Error-bar lengths (2 x n: below, above) of intervals [low, high] around value.

    NaN (matplotlib draws no bar) where the value or a bound is missing (None or NaN), where the
    interval does not contain the value, or where it has zero width: an undefined interval is
    absent, never a zero-width bar that looks like a certain value."""
    def arr(v):
        return np.array([np.nan if e is None else float(e) for e in np.atleast_1d(v)], dtype=float)

    y, lo, hi = arr(value), arr(low), arr(high)
    if not (len(y) == len(lo) == len(hi)):
        raise ValueError("value, low and high need the same length")
    below, above = y - lo, hi - y
    bad = ~(np.isfinite(below) & np.isfinite(above)) | (below < 0) | (above < 0) | (below + above <= 0)
    below[bad] = np.nan
    above[bad] = np.nan
    return np.vstack([below, above])


def batch_means_interval(x, batches=10, level=0.95):
    """Mean of a correlated series with a confidence interval by batch means: the series is cut
    into `batches` equal consecutive batches whose means are treated as independent (Schmeiser
    1982, Oper. Res. 30, 556); half width = t_{b-1} s_b / sqrt(b). Returns (mean, low, high); the
    bounds are NaN with fewer than 2 batches or a batch shorter than one sample."""
    x = np.asarray(x, dtype=float)
    b = int(batches)
    m = len(x) // b if b > 0 else 0
    if b < 2 or m < 1:
        return (float(x.mean()) if len(x) else math.nan), math.nan, math.nan
    means = x[: b * m].reshape(b, m).mean(axis=1)
    centre = float(means.mean())
    half = student_t_quantile(0.5 + level / 2, b - 1) * float(means.std(ddof=1)) / math.sqrt(b)
    return centre, centre - half, centre + half


def student_t_quantile(p, dof):
    """Quantile of Student's t distribution (scipy when present, else a Cornish-Fisher series
    good to 1e-3 for dof >= 2; Abramowitz & Stegun 26.7.5)."""
    try:
        from scipy.stats import t

        return float(t.ppf(p, dof))
    except ImportError:
        from statistics import NormalDist

        z = NormalDist().inv_cdf(p)
        g1 = (z**3 + z) / 4
        g2 = (5 * z**5 + 16 * z**3 + 3 * z) / 96
        g3 = (3 * z**7 + 19 * z**5 + 17 * z**3 - 15 * z) / 384
        return z + g1 / dof + g2 / dof**2 + g3 / dof**3


def time_axis_label(tau):
    """x-axis label of a time axis: in revolutions with tau stated, or in seconds."""
    if tau > 0:
        return f"time t / τ [-]   (τ = {tau:.4g} s, one screw revolution)"
    return "time t [s]"


def frequency_axis_label(tau):
    """x-axis label of a frequency axis: f τ (multiples of the rotation frequency) or Hz."""
    if tau > 0:
        return f"frequency f τ [-]   (τ = {tau:.4g} s; 1 = rotation frequency)"
    return "frequency f [Hz]"
