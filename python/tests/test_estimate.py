"""frfsweep.estimate against scipy.signal's csd, welch and coherence."""

import numpy as np
import pytest

import frfsweep

signal = pytest.importorskip("scipy.signal", reason="scipy is not installed: nothing to compare with")


def data(n=5000, outputs=2, seed=7):
    rng = np.random.default_rng(seed)
    x = rng.standard_normal(n) + 0.3 + 1e-3 * np.arange(n)  # an offset and a trend to remove
    b = [np.array([0.5, 0.3, -0.2]), np.array([1.0, -0.9])]
    ys = [np.convolve(x, b[k % 2], mode="same") + 0.1 * rng.standard_normal(n) for k in range(outputs)]
    return x, np.column_stack(ys)


@pytest.mark.parametrize("nperseg,noverlap,nfft", [(256, 100, None), (300, 77, 512)])
def test_estimate_equals_scipy_with_hamming_linear_detrend(nperseg, noverlap, nfft):
    fs = 200.0
    x, y = data()
    kw = dict(fs=fs, window="hamming", nperseg=nperseg, noverlap=noverlap, nfft=nfft, detrend="linear")
    e = frfsweep.estimate(x, y, **kw)
    assert e.options["noverlap"] == noverlap and e.options["window"] == "hamming"
    f, pxx = signal.welch(x, **kw)
    np.testing.assert_allclose(e.frequency, f, rtol=0, atol=1e-12)
    assert e.h1.shape == (len(f), 2) and np.iscomplexobj(e.h1) and np.iscomplexobj(e.h2)
    for k in range(2):
        _, pxy = signal.csd(x, y[:, k], **kw)
        _, pyy = signal.welch(y[:, k], **kw)
        _, coh = signal.coherence(x, y[:, k], **kw)
        h1 = pxy / pxx
        h2 = pyy / np.conj(pxy)
        # 1e-10 relative to each bin's magnitude (values span decades).
        np.testing.assert_allclose(e.h1[:, k], h1, rtol=1e-10, atol=0)
        np.testing.assert_allclose(e.h2[:, k], h2, rtol=1e-10, atol=0)
        np.testing.assert_allclose(e.coherence[:, k], coh, rtol=1e-10, atol=1e-14)


def test_estimate_defaults_are_scipys():
    x, y = data(n=3000, outputs=1)
    e = frfsweep.estimate(x, y[:, 0], fs=50.0)
    f, pxx = signal.welch(x, fs=50.0)
    _, pxy = signal.csd(x, y[:, 0], fs=50.0)
    assert e.options["nperseg"] == 256 and e.options["noverlap"] == 128
    assert e.options["window"] == "hann" and e.options["symmetry"] == "periodic"
    assert e.h1.shape == f.shape
    np.testing.assert_allclose(e.h1, pxy / pxx, rtol=1e-10, atol=0)


def test_estimate_refuses_bad_options_with_scipy_names():
    x, y = data(n=1000, outputs=1)
    with pytest.raises(ValueError, match="noverlap"):
        frfsweep.estimate(x, y, fs=10.0, nperseg=100, noverlap=100)
    with pytest.raises(ValueError, match="window"):
        frfsweep.estimate(x, y, fs=10.0, window="kaiser")
    with pytest.raises(ValueError, match="y: has 999 samples"):
        frfsweep.estimate(x, y[:-1], fs=10.0)
