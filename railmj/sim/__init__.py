"""Time-domain runs: the run config, the time step, the forces applied at every
integrator stage (Python and C paths), what a run measures, and ``simulate``.
"""
