"""Compile a model, describe it and run it briefly, collecting MuJoCo warnings."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from railmj.errors import DataFileNotFoundError, ModelError

__all__ = ["describe_model", "load_model", "run_warnings"]


def load_model(path: str | Path) -> mujoco.MjModel:
    """Compile an MJCF file, with railmj errors for a missing or invalid file."""
    p = Path(path)
    if not p.is_file():
        raise DataFileNotFoundError(f"model file {str(p)!r} does not exist")
    try:
        return mujoco.MjModel.from_xml_path(str(p))
    except ValueError as exc:
        raise ModelError(f"model file {str(p)!r} does not compile: {exc}") from None


def run_warnings(model: mujoco.MjModel, duration: float = 1.0) -> dict[str, int]:
    """Step ``model`` from its first keyframe (or qpos0) for ``duration`` [s].

    Returns ``{warning name: count}`` for every MuJoCo warning raised, plus
    ``"nonfinite"`` if the state became NaN/inf.
    """
    d = mujoco.MjData(model)
    if model.nkey:
        mujoco.mj_resetDataKeyframe(model, d, 0)
    n = max(1, int(round(duration / model.opt.timestep)))
    for _ in range(n):
        mujoco.mj_step(model, d)
    out = {}
    for name, w in mujoco.mjtWarning.__members__.items():
        if name == "mjNWARNING":
            continue
        cnt = int(d.warning[int(w)].number)
        if cnt:
            out[name.removeprefix("mjWARN_")] = cnt
    if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
        out["nonfinite"] = 1
    return out


def _names(model, objtype, n) -> list[str]:
    return [mujoco.mj_id2name(model, objtype, i) or f"#{i}" for i in range(n)]


def describe_model(model: mujoco.MjModel) -> dict:
    """Bodies, joints, tendons, equalities and flywheels of a compiled model."""
    O = mujoco.mjtObj
    joints = []
    for i in range(model.njnt):
        joints.append(
            {
                "name": mujoco.mj_id2name(model, O.mjOBJ_JOINT, i) or f"#{i}",
                "type": mujoco.mjtJoint(model.jnt_type[i]).name.removeprefix("mjJNT_").lower(),
                "body": mujoco.mj_id2name(model, O.mjOBJ_BODY, model.jnt_bodyid[i]),
            }
        )
    tendons = []
    for i in range(model.ntendon):
        tendons.append(
            {
                "name": mujoco.mj_id2name(model, O.mjOBJ_TENDON, i) or f"#{i}",
                "stiffness_N_per_m": float(model.tendon_stiffness[i]),
                "damping_Ns_per_m": float(model.tendon_damping[i]),
            }
        )
    eqs = []
    for i in range(model.neq):
        eqs.append(
            {
                "name": mujoco.mj_id2name(model, O.mjOBJ_EQUALITY, i) or f"#{i}",
                "type": mujoco.mjtEq(model.eq_type[i]).name.removeprefix("mjEQ_").lower(),
                "solref": [float(x) for x in model.eq_solref[i]],
            }
        )
    bodies = _names(model, O.mjOBJ_BODY, model.nbody)
    flywheels = []
    for i, name in enumerate(bodies):
        if "flywheel" in name:
            jid = model.body_jntadr[i]
            flywheels.append(
                {
                    "body": name,
                    "inertia_kg_m2": float(model.body_inertia[i][1]),
                    "joint": mujoco.mj_id2name(model, O.mjOBJ_JOINT, jid),
                }
            )
    return {
        "bodies": bodies,
        "joints": joints,
        "tendons": tendons,
        "equalities": eqs,
        "flywheels": flywheels,
        "timestep_s": float(model.opt.timestep),
        "integrator": mujoco.mjtIntegrator(model.opt.integrator).name.removeprefix("mjINT_"),
        "nq": int(model.nq),
        "nv": int(model.nv),
    }
