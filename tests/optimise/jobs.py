"""Small optimisation jobs the optimiser tests share (a support module, no tests)."""

import copy
import math

BASE = {
    "track": {"kind": "random", "seed": 1, "length": 1500.0},
    "simulation": {"speed": 31.0, "duration": 40.0, "settle": 5.0},
}


LY2 = {
    "layout": "Ly2",
    "parameters": {
        "lateral.c": {"min": 1.0e3, "max": 1.0e5, "unit": "N s/m"},
        "lateral.bp": {"min": 1.0, "max": 2.0e4, "unit": "kg"},
    },
}


#: the shared jobs leave out the recheck (its runs cost a few candidates per design);
#: the recheck's own tests turn it on
NO_RECHECK = {"enabled": False}


def ride_job(max_evals=60, searches=None, recheck=NO_RECHECK, **cma):
    return {
        "job": {"name": "test ride", "method": "frequency", "objective": "rms"},
        "base": BASE,
        "cma": {"popsize": 6, "sigma0": 0.25, "seed": 3, "max_evals": max_evals, **cma},
        "search": searches or [LY2],
        "recheck": dict(recheck),
    }


def quiet(msg):
    pass


#: the hardening tests' job: two Ly2 parameters, 8 evaluations on a short track
SMALL_JOB = {
    "job": {"name": "hostile", "method": "frequency", "objective": "rms"},
    "base": {
        "track": {"kind": "random", "seed": 1, "length": 600.0},
        "simulation": {"speed": 31.0, "duration": 15.0, "settle": 2.0},
    },
    "cma": {"popsize": 4, "sigma0": 0.25, "seed": 2, "max_evals": 8},
    "recheck": NO_RECHECK,
    "search": [
        {
            "layout": "Ly2",
            "parameters": {
                "lateral.c": {"min": 1.0e3, "max": 1.0e5, "unit": "N s/m"},
                "lateral.bp": {"min": 1.0, "max": 2.0e4, "unit": "kg"},
            },
        }
    ],
}


# ---------------------------------------------------- study 2 in miniature (trade-off)

V = 31.0
R, CANT = 1000.0, math.pi / 30
BASE2 = {
    "track": {"kind": "random", "seed": 1, "length": 600.0},
    "simulation": {"speed": V, "duration": 15.0, "settle": 2.0},
}
CURVING = {
    "method": "time",
    "outputs": ["tgamma_mean"],
    "track": {"kind": "curve", "radius": R, "cant": CANT, "speed": V, "times": [2, 1, 14, 1]},
    "simulation": {"speed": V, "duration": 17.0, "settle": 1.0, "metrics_window": [13.0, 16.5]},
}
LY1_LX1 = {
    "name": "Ly1+Lx1",
    "layout": "Ly1",
    "parameters": {"lateral.c": {"min": 1.0e3, "max": 1.0e5, "unit": "N s/m"}},
}
LY2_LX2 = {
    "name": "Ly2+Lx2",
    "layout": "Ly2",
    "longitudinal_layout": "Lx2",
    "parameters": {
        "lateral.c": {"min": 1.0e3, "max": 1.0e5, "unit": "N s/m"},
        "lateral.bp": {"min": 1.0, "max": 2.0e4, "unit": "kg"},
        "longitudinal.ksx": {"min": 1.0e5, "max": 1.0e8, "unit": "N/m"},
        "longitudinal.csx": {"min": 1.0e3, "max": 1.0e6, "unit": "N s/m"},
    },
}


def tradeoff_job(kx=(0.5e6, 2.0e6), creep=("full", "half"), max_evals=12, assess=True):
    job = {
        "job": {"name": "mini study 2", "method": "frequency", "objective": "rms"},
        "base": BASE2,
        "cma": {"popsize": 6, "sigma0": 0.25, "seed": 1, "max_evals": max_evals},
        "sweep": {
            "longitudinal.Kx": {"values": list(kx), "unit": "N/m"},
            "contact.creep": {"values": list(creep)},
        },
        "search": [LY1_LX1, LY2_LX2],
        "recheck": NO_RECHECK,
    }
    if assess:
        job["assess"] = {"curving": CURVING}
    return copy.deepcopy(job)


# ----------------------------------------------- study 3 in miniature (four-axle, PyS)

BASE4 = {
    "vehicle": {"name": "four-axle", "contact": {"conicity": 0.3}},
    "track": {"kind": "erri-low", "seed": 1, "length": 700.0},
    "simulation": {"speed": 33.5, "duration": 18.0, "settle": 2.0},
}
UP_TO = 36.85  # m/s, 1.1 x 33.5
KBX = {"min": 7.0e3, "max": 7.0e6, "unit": "N/m", "initial": 7.0e6}


def pys_job(constraints, max_evals=60, recheck=NO_RECHECK):
    return copy.deepcopy(
        {
            "job": {"name": "mini study 3", "method": "frequency", "objective": "element"},
            "objective": {"parameter": "primary_longitudinal.kbx"},
            "base": BASE4,
            "constraints": constraints,
            "cma": {"popsize": 6, "sigma0": 0.25, "seed": 2, "max_evals": max_evals},
            "recheck": dict(recheck),
            "search": [
                {
                    "name": "S1",
                    "site": "primary_lateral",
                    "layout": "S1",
                    "parameters": {
                        "primary_longitudinal.kbx": KBX,
                        "primary_lateral.cby": {"min": 1.0e3, "max": 5.0e4, "unit": "N s/m"},
                    },
                }
            ],
        }
    )
