"""A time-domain run: its time step (from the linearised vehicle's eigenvalues, checked by
step doubling), its resources, MuJoCo's stepping and its result (:mod:`.simulate`).

Above :mod:`railmj.analysis`, which it asks for the eigenvalues, and above
:mod:`railmj.sim`, the parts a run is made of."""
