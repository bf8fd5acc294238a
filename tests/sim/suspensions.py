"""The lateral suspension the sim tests share (a support module of the sim tests, no
tests)."""

#: a two-axle Ly6 lateral suspension (inerters, so flywheels and equalities in the model)
LY6 = {"layout": "Ly6", "Ky": 2.555e5, "k": 5e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0}
