"""Suspension networks: their definition (elements and topology), the named layouts,
their ideal admittances and their MuJoCo realisation.
"""
