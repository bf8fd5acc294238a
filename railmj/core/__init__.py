"""The ground floor: errors, the one validation layer, TOML tables and ``--set``,
constants and defaults, output keys and file names, paths, atomic files.

Nothing here imports another railmj layer.
"""
