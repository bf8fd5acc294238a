"""Profile files for the tests of reading and checking profiles (a support module of the
contact tests, no tests): the folder of the shipped profile files, and a CSV writer."""

from railmj.contact.shipped_profiles import shipped_profile

DATA = shipped_profile("S1002").source.split(" (")[0].rsplit("/", 1)[0]
"""The folder of the shipped SIMPACK profile files."""


def write_csv(path, y, z, header="y_mm,z_mm", scale=1e3):
    """Write the points ``y``, ``z`` [m] to ``path`` as a profile CSV (after one comment
    line and ``header``; values times ``scale``); returns ``path``."""
    rows = "\n".join(f"{a * scale:.9g},{b * scale:.9g}" for a, b in zip(y, z, strict=True))
    path.write_text(f"# test profile\n{header}\n{rows}\n")
    return path
