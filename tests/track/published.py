"""Published values the track tests share (a support module of the track tests, no
tests): the spectral track kinds, and the RMS of each spectrum in a band (track.md)."""

SPECTRAL_KINDS = ["erri-low", "erri-high"] + [f"fra-{c}" for c in range(1, 7)]


# Expected RMS [mm] from track.md: (psd, band) -> value.
RMS_TABLE = [
    ("erri-low", "vertical", (3, 25), 0.98),
    ("erri-low", "vertical", (1, 80), 2.07),
    ("erri-low", "vertical", (3, 150), 2.86),
    ("erri-high", "vertical", (3, 25), 1.61),
    ("erri-high", "vertical", (1, 80), 3.39),
    ("erri-high", "vertical", (3, 150), 4.69),
    ("erri-low", "lateral", (3, 25), 0.71),
    ("erri-low", "lateral", (1, 80), 1.50),
    ("erri-low", "lateral", (3, 150), 2.08),
    ("erri-high", "lateral", (3, 25), 1.21),
    ("erri-high", "lateral", (1, 80), 2.56),
    ("erri-high", "lateral", (3, 150), 3.53),
    ("fra-6", "vertical", (3, 25), 1.43),
    ("fra-4", "vertical", (3, 25), 5.69),
]
