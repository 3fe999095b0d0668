"""screwdem.plotting: the PSD normalisation (Parseval on sines of known amplitude), the resolution
of the spectrum, and the error bars (batch-means interval, undefined intervals drawn as no bar)."""
import math

import numpy as np
import pytest

from screwdem.plotting import (batch_means_interval, interval_bars, power_spectral_density, save_figure,
                               student_t_quantile)


def sine(amplitude, frequency, dt, n, mean=0.0, phase=0.3):
    t = np.arange(n) * dt
    return mean + amplitude * np.sin(2 * np.pi * frequency * t + phase)


@pytest.mark.parametrize("window", ["rectangular", "hann"])
def test_parseval_sine_on_a_bin(window):
    # A = 0.02 kg/s at 3 Hz, 30 s at dt = 0.01 s: 90 whole cycles, the mean of 0.5 kg/s removed.
    # Integral of the one-sided PSD = variance = A^2/2 (exact for whole cycles).
    a, f0, dt, n = 0.02, 3.0, 0.01, 3000
    s = power_spectral_density(sine(a, f0, dt, n, mean=0.5), dt, window=window)
    assert s.variance() == pytest.approx(a * a / 2, rel=1e-9)
    assert s.frequency[np.argmax(s.density)] == pytest.approx(f0)


def test_peak_height_and_units_of_a_rectangular_periodogram():
    # A sine on a bin puts all its power A^2/2 into one bin of width df: S(f0) = A^2 / (2 df).
    a, f0, dt, n = 0.02, 3.0, 0.01, 3000
    s = power_spectral_density(sine(a, f0, dt, n), dt, window="rectangular")
    df = 1 / (n * dt)
    assert s.density.max() == pytest.approx(a * a / (2 * df), rel=1e-9)


def test_parseval_sine_between_bins_hann():
    # 3.37 Hz over 30 s is 101.1 cycles: the Hann leakage stays within the spectrum, its integral
    # still A^2/2 up to the taper-weighted end effects (< 1 %).
    a, f0, dt, n = 0.02, 3.37, 0.01, 3000
    s = power_spectral_density(sine(a, f0, dt, n), dt)
    assert s.variance() == pytest.approx(a * a / 2, rel=0.01)
    assert abs(s.frequency[np.argmax(s.density)] - f0) <= s.resolution_hz / 2


def test_two_sines_and_noise_welch():
    # Welch (segments of 5 s): total variance = A1^2/2 + A2^2/2 + sigma^2, and white noise has the
    # flat one-sided level 2 sigma^2 dt [(kg/s)^2/Hz].
    rng = np.random.default_rng(7)
    dt, n, sigma = 0.01, 60000, 0.003
    x = sine(0.02, 2.0, dt, n) + sine(0.01, 6.0, dt, n, phase=1.0) + rng.normal(0, sigma, n)
    s = power_spectral_density(x, dt, segment_length=500)
    assert s.segments == 2 * n // 500 - 1
    assert s.resolution_hz == pytest.approx(1 / (500 * dt))
    assert s.variance() == pytest.approx(0.02**2 / 2 + 0.01**2 / 2 + sigma**2, rel=0.02)
    quiet = (s.frequency > 10) & (s.frequency < 40)
    assert np.mean(s.density[quiet]) == pytest.approx(2 * sigma**2 * dt, rel=0.05)


def test_resolution_is_that_of_the_data_not_padded():
    dt, n = 0.5 / 32, 640  # 20 revolutions of tau = 0.5 s at tau/32
    s = power_spectral_density(np.random.default_rng(1).normal(size=n), dt)
    assert len(s.frequency) == n // 2 + 1
    assert s.resolution_hz == pytest.approx(1 / (n * dt))
    assert s.frequency[1] - s.frequency[0] == pytest.approx(s.resolution_hz)
    assert s.frequency[-1] == pytest.approx(1 / (2 * dt))
    assert s.enbw_hz == pytest.approx(1.5 * s.resolution_hz, rel=1e-3)  # Hann: 1.5 bins
    assert "Δf = 0.1 Hz = 0.05/τ" in s.describe(tau=0.5)


def test_matches_scipy_periodogram():
    signal = pytest.importorskip("scipy.signal")
    x = np.random.default_rng(3).normal(size=1000)
    f, p = signal.periodogram(x, fs=100.0, window="boxcar", detrend="constant", scaling="density")
    s = power_spectral_density(x, 0.01, window="rectangular")
    np.testing.assert_allclose(s.frequency, f)
    np.testing.assert_allclose(s.density, p, rtol=1e-10, atol=1e-16)


def test_interval_bars():
    bars = interval_bars([1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [0.9, None, 3.0, 4.5, np.nan, 5.0],
                         [1.2, 2.5, 3.0, 4.9, 5.1, 7.5])
    np.testing.assert_allclose(bars[:, 0], [0.1, 0.2])  # asymmetric: below 0.1, above 0.2
    assert np.all(np.isnan(bars[:, 1]))  # a bound missing (null in summary.json): no bar
    assert np.all(np.isnan(bars[:, 2]))  # zero width: no bar, never a zero-width one
    assert np.all(np.isnan(bars[:, 3]))  # an interval that misses the value: no bar
    assert np.all(np.isnan(bars[:, 4]))
    np.testing.assert_allclose(bars[:, 5], [1.0, 1.5])


def test_batch_means_interval_width_and_coverage():
    # AR(1) with rho = 0.9 about mu = 1: the naive iid interval (b = n) is far too narrow; batch
    # means of 20 batches of 1000 samples cover mu in ~95 % of 300 independent series.
    rng = np.random.default_rng(11)
    rho, n, reps, mu = 0.9, 20000, 300, 1.0
    e = rng.normal(size=(reps, n))
    x = np.empty_like(e)
    x[:, 0] = e[:, 0] / math.sqrt(1 - rho * rho)
    for i in range(1, n):
        x[:, i] = rho * x[:, i - 1] + e[:, i]
    x += mu
    covered = naive = 0
    for row in x:
        m, lo, hi = batch_means_interval(row, 20)
        assert lo < m < hi and m == pytest.approx(row.mean())
        covered += lo <= mu <= hi
        _, nlo, nhi = batch_means_interval(row[:2000], 2000)
        naive += nlo <= mu <= nhi
    assert 0.90 <= covered / reps <= 0.99
    assert naive / reps < 0.6  # correlation ignored: the guard the batches exist for
    # Half width = t_{b-1} s_b / sqrt(b) with the batch means' sample deviation.
    row = x[0]
    means = row.reshape(20, -1).mean(axis=1)
    m, lo, hi = batch_means_interval(row, 20)
    assert (hi - lo) / 2 == pytest.approx(student_t_quantile(0.975, 19) * means.std(ddof=1) / math.sqrt(20))
    assert student_t_quantile(0.975, 19) == pytest.approx(2.093, abs=1e-3)


def test_batch_means_undefined_with_one_batch():
    m, lo, hi = batch_means_interval(np.ones(10), 1)
    assert m == 1.0 and math.isnan(lo) and math.isnan(hi)
    assert np.all(np.isnan(interval_bars([m], [lo], [hi])))


def test_save_figure_writes_300_dpi_png_and_pdf(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1])
    png, pdf = save_figure(fig, str(tmp_path / "sub" / "fig.png"))
    plt.close(fig)
    assert open(pdf, "rb").read(5) == b"%PDF-"
    width, height = plt.imread(png).shape[1], plt.imread(png).shape[0]
    assert (width, height) == (600, 300)


def test_axis_labels_state_tau():
    from screwdem.plotting import frequency_axis_label, time_axis_label

    assert "t / τ [-]" in time_axis_label(0.5) and "τ = 0.5 s" in time_axis_label(0.5)
    assert time_axis_label(0.0) == "time t [s]"
    assert "f τ [-]" in frequency_axis_label(0.5) and "τ = 0.5 s" in frequency_axis_label(0.5)
    assert frequency_axis_label(0.0) == "frequency f [Hz]"
