"""The parts a run is made of: the run config, the forces applied at every integrator
stage (Python and C paths), what a run measures and its summary. The time stepping that
uses them is :mod:`railmj.run` (above :mod:`railmj.analysis`, which gives it the time
step).
"""
