"""Small optimisation jobs the optimiser tests share (a support module, no tests)."""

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


def ride_job(max_evals=60, searches=None, **cma):
    return {
        "job": {"name": "test ride", "method": "frequency", "objective": "rms"},
        "base": BASE,
        "cma": {"popsize": 6, "sigma0": 0.25, "seed": 3, "max_evals": max_evals, **cma},
        "search": searches or [LY2],
    }


def quiet(msg):
    pass
