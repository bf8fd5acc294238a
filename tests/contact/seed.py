"""The seed two-axle model's wheel load, rolling radius and half contact-distance
(vehicles.md section C), which the contact tests share (a support module, no tests)."""

N_SEED = 7.971e4  # wheel load [N]
R0_SEED = 0.45  # rolling radius [m]
LWY = 0.7  # half the lateral distance of the contact points [m]
