"""Spectral starts: Fourier amplitudes ~ |k|^-s, k = 0 removed, max |x - X| = amplitude."""

from __future__ import annotations

import numpy as np
import pytest

from discrete import Initial, Lattice, LeaderGroup, Model, ModelError, Still, spectral_field
from discrete.spectral import wavenumbers


def radial_slope(u: np.ndarray, spacing: float = 1.0) -> float:
    """Log-log slope of the radially averaged |FFT| of a scalar field, over 1 .. Nyquist."""
    amp = np.abs(np.fft.fftn(u))
    kk = wavenumbers(u.shape, spacing)
    dk = 1.0 / (max(u.shape) * spacing)
    shell = np.rint(kk / dk).astype(int)
    nyq = min(u.shape) // 2
    ks, means = [], []
    for n in range(1, nyq + 1):
        sel = shell == n
        if sel.any():
            ks.append(n * dk)
            means.append(amp[sel].mean())
    return float(np.polyfit(np.log(ks), np.log(means), 1)[0])


@pytest.mark.parametrize("s", [0.0, 0.75, 1.5, 2.5])
@pytest.mark.parametrize("shape", [(64, 64), (512,)])
def test_radial_spectrum_falls_as_k_to_minus_s(s, shape):
    u = spectral_field(shape, s, amplitude=0.3, seed=4)
    assert u.shape == (*shape, len(shape))
    for c in range(len(shape)):
        assert radial_slope(u[..., c]) == pytest.approx(-s, abs=0.1)


def test_every_coefficient_has_the_prescribed_modulus():
    """Exactly |F(k)| = C |k|^-s for every k != 0 and F(0) = 0, one C per component."""
    shape, s = (24, 17), 1.3
    u = spectral_field(shape, s, amplitude=0.2, seed=9, spacing=0.5)
    kk = wavenumbers(shape, 0.5)
    nz = kk > 0
    for c in range(2):
        f = np.abs(np.fft.fftn(u[..., c]))
        ratio = f[nz] / kk[nz] ** -s
        np.testing.assert_allclose(ratio, ratio[0], rtol=1e-9)
        assert f[0, 0] <= 1e-12 * f.max()


def test_amplitude_is_the_largest_displacement_and_the_field_is_seeded():
    u = spectral_field((20, 30), 2.0, amplitude=0.25, seed=1)
    assert np.sqrt((u**2).sum(axis=-1)).max() == pytest.approx(0.25, rel=1e-12)
    assert np.array_equal(u, spectral_field((20, 30), 2.0, amplitude=0.25, seed=1))
    assert not np.allclose(u, spectral_field((20, 30), 2.0, amplitude=0.25, seed=2))
    # the coordinates are two different fields
    corr = np.corrcoef(u[..., 0].ravel(), u[..., 1].ravel())[0, 1]
    assert abs(corr) < 0.5
    chain = spectral_field((200,), 1.0, amplitude=0.1, seed=0)
    assert np.abs(chain).max() == pytest.approx(0.1, rel=1e-12)


def test_initial_kind_spectral_builds_the_start():
    lat = Lattice((16, 12), order=2, spacing=1.5)
    init = Initial("spectral", amplitude=0.2, exponent=1.5, seed=3)
    m = Model(lat, initial=init, leaders=(LeaderGroup(((0, 0),), Still()),))
    x = m.x0()
    u = x - lat.reference()
    np.testing.assert_allclose(u, spectral_field(lat.shape, 1.5, 0.2, 3, 1.5), rtol=0, atol=1e-13)
    assert np.sqrt((u**2).sum(axis=-1)).max() == pytest.approx(0.2, rel=1e-12)
    assert np.abs(u.mean(axis=(0, 1))).max() < 1e-12  # k = 0 removed: no net shift


def test_spectral_start_refusals_name_their_key():
    with pytest.raises(ModelError) as e:
        Initial("spectral", amplitude=0.1, exponent=float("nan"))
    assert e.value.key == "initial.exponent"
    lat = Lattice((1,))
    m = Model(lat, initial=Initial("spectral", amplitude=0.1), pseudo_leaders=((0,),))
    with pytest.raises(ModelError, match="at least 2 elements") as e:
        m.x0()
    assert e.value.key == "initial.kind"
