"""MJCF model files shipped with railmj (installed as the ``railmj.mjcf`` package)."""
