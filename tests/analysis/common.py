"""The two-axle vehicle parameters the linear-analysis tests share."""

from railmj.vehicles import load_vehicle_params

LY6 = {"Ky": 2.555e5, "k": 5.0e5, "c": 2.5e4, "b": 3000.0, "bp": 300.0}
LY1 = {"Ky": 2.555e5, "c": 1.51e4}


def params(layout="Ly1", lat=LY1, **contact):
    over = {"suspension": {"lateral": {"layout": layout, **lat}}}
    if contact:
        over["contact"] = contact
    return load_vehicle_params(None, over)
