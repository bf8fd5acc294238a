"""Signals of known peaks the assess tests share (a support module, no tests)."""

import numpy as np

G = 9.80665  # the unit g of peak levels (railmj.assess.acceptance.G)


def lobes(amplitudes_g, fs=200.0, half_period=0.25):
    """Half-sine lobes of alternating sign with the given peak amplitudes [g], in m/s²."""
    n = int(round(half_period * fs))
    ph = np.sin(np.pi * (np.arange(n) + 0.5) / n)
    out = [(-1) ** k * a * G * ph for k, a in enumerate(amplitudes_g)]
    return np.concatenate(out)
