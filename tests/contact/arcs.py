"""Circular-arc wheel and rail profiles whose contact is known in closed form (a support
module of the contact tests, no tests)."""

import numpy as np

from railmj.contact.profiles import Profile

R0 = 0.46  # nominal rolling radius of the test wheelsets [m]


def with_flange(u_tread, z_tread):
    """Append a 30 mm flange (45°+ faces) on the track-centre side of a tread."""
    u0, z0 = u_tread[0], z_tread[0]
    uf = np.linspace(u0 - 0.020, u0, 41)[:-1]
    zf = z0 - 1.5 * (u0 - uf)
    ub = np.linspace(u0 - 0.038, u0 - 0.020, 37)[:-1]
    zb = zf[0] + 0.75 * (u0 - 0.020 - ub)
    return np.concatenate([ub, uf, u_tread]), np.concatenate([zb, zf, z_tread])


RW, RR, G0, DEPTH = 0.40, 0.30, 0.05, 0.002


def arc_profiles():
    uc, zc = RW * np.sin(G0), -RW * np.cos(G0)
    u = np.linspace(-0.030, 0.060, 361)
    wheel = Profile(*with_flange(u, zc + np.sqrt(RW**2 - (u - uc) ** 2)), "wheel", name="arc")
    yr = np.linspace(-0.040, 0.040, 321)
    rail = Profile(yr, np.sqrt(RR**2 - yr**2) - RR, "rail", name="arc")
    yg = -np.sqrt(RR**2 - (RR - DEPTH) ** 2)  # gauge point DEPTH below the crown
    a = 0.75 + RR * np.sin(G0)  # rail arc centres at +-a: contact angle G0 at y = 0
    kw = dict(gauge=2 * (a + yg), flange_back=1.36, r0=R0, rail_inclination=0.0)
    return wheel, rail, a, {**kw, "gauge_depth": DEPTH}
