"""Linear analysis of any vehicle: linearisation, state space, modes and stability,
and the frequency-domain ride.
"""
