"""ARKit blendshapes: the 52 names, how the AMA procedures drive ICT/ARKit shape targets, and
how ARKit curves drive any actor.

Names. ``ARKIT_BLENDSHAPES`` are Apple's 52 (``eyeBlinkLeft`` ...). ICT-FaceKit names the same
shapes with ``_L``/``_R`` (``eyeBlink_L``), splits ``browInnerUp`` and ``cheekPuff`` in two
halves, has no ``tongueOut``, and adds PupilDilate_L/R and cheekRaiser_L/R. "Left" is the
actor's own left (+X) in both (ICT's ``_L`` shapes move +X vertices). ``arkit_targets(actor,
name)`` gives the actor's targets that make up an ARKit shape: the ARKit name itself, else
its ICT halves.

Procedures -> targets (``PROCEDURE_TARGETS``, used by ``procedures.CompiledRig`` when the
actor has every target a procedure names; otherwise the procedure keeps its geometric form):

======================  ==========================================  =================
procedure               value > 0                value < 0           scaled by
======================  ==========================================  =================
VERTICAL_JAW            jawOpen                                      JAW_MAX / 25.3 deg
CLOSE_UPPER/LOWER_LIP   mouthClose x 0.5 x VERTICAL_JAW (the two
                        together close the gap the jaw opened)
COMPRESSED_LIP          mouthPress_L + _R, mouthRollUpper/Lower x 0.3
MOUTH_BEAK              mouthPucker, mouthFunnel x 0.35
*_LIP_RAISER            mouthUpperUp_*
*_ZYGOMATIC             mouthSmile_*
*_RISORIUS              mouthStretch_*
*_DEPRESSOR             mouthFrown_*
*_EYELID                eyeBlink_*               eyeWide_*
MOVE_*_EYEBROW          browInnerUp_* + browOuterUp_*   browDown_*   BROW_MAX / 8 mm
MOVE_*_EYE_VERTICAL     eyeLookUp_*              eyeLookDown_*       V_MAX / 30 deg
MOVE_*_EYE_HORIZONTAL   towards the actor's left: eyeLookOut_L,      H_MAX / 38 deg
                        eyeLookIn_R; the other way eyeLookIn_L, eyeLookOut_R
======================  ==========================================  =================

ICT's eyeLook shapes move only the lids and lashes (the eyeballs are turned by its runtime), so
the eye procedures do both: the geometric rotation of the eyeball by V_MAX / H_MAX, and the
lid shape at value x V_MAX / 30 (or H_MAX / 38) deg. The head rotations have no target.

ARKit curves -> AMA procedures (``ARKIT_TO_AMA``), for actors without ARKit targets: each
ARKit weight adds ``weight x factor`` to a procedure (``mouthClose`` closes the lips by its
ratio to ``jawOpen``); shapes without a counterpart (cheekPuff, jawLeft, tongueOut, ...)
are dropped.
"""
from __future__ import annotations

from types import MappingProxyType

ARKIT_BLENDSHAPES = (
    "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft", "eyeSquintLeft",
    "eyeWideLeft", "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight", "eyeLookOutRight", "eyeLookUpRight",
    "eyeSquintRight", "eyeWideRight", "jawForward", "jawLeft", "jawRight", "jawOpen", "mouthClose", "mouthFunnel",
    "mouthPucker", "mouthLeft", "mouthRight", "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft",
    "mouthFrownRight", "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",
    "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthPressLeft", "mouthPressRight",
    "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft", "mouthUpperUpRight", "browDownLeft",
    "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight", "cheekPuff", "cheekSquintLeft",
    "cheekSquintRight", "noseSneerLeft", "noseSneerRight", "tongueOut",
)

# what ICT's shapes reach at weight 1 (measured on ICT: the lower teeth turn 25.3 deg with
# jawOpen; the brows rise about 8 mm); the eye-look angles are ARKit's usual full gaze
REFERENCE = MappingProxyType({"JAW_MAX": 25.3, "V_MAX": 30.0, "H_MAX": 38.0, "BROW_MAX": 8.0})


def ict_name(arkit: str) -> tuple[str, ...]:
    """ICT's name(s) for an ARKit shape: eyeBlinkLeft -> (eyeBlink_L,), browInnerUp ->
    (browInnerUp_L, browInnerUp_R)."""
    if arkit.endswith("Left"):
        return (arkit[:-4] + "_L",)
    if arkit.endswith("Right"):
        return (arkit[:-5] + "_R",)
    if arkit in ("browInnerUp", "cheekPuff"):
        return (arkit + "_L", arkit + "_R")
    return (arkit,)


def arkit_targets(targets, arkit: str) -> tuple[str, ...]:
    """The names among ``targets`` (an actor's) that make up ARKit shape ``arkit``; () if none."""
    if arkit in targets:
        return (arkit,)
    names = ict_name(arkit)
    return names if all(n in targets for n in names) else ()


def has_arkit_targets(targets) -> bool:
    """Whether an actor's targets cover most ARKit shapes (then curves play directly)."""
    return sum(bool(arkit_targets(targets, n)) for n in ARKIT_BLENDSHAPES) >= 40


def _side(procedure_side: str) -> str:
    return "L" if procedure_side == "LEFT" else "R"


def _procedure_targets() -> dict:
    """procedure -> (positive [(target, factor)], negative [(target, factor)], basic or None)."""
    table = {
        "VERTICAL_JAW": ([("jawOpen", 1.0)], [], "JAW_MAX"),
        "COMPRESSED_LIP": ([("mouthPress_L", 1.0), ("mouthPress_R", 1.0), ("mouthRollUpper", 0.3),
                            ("mouthRollLower", 0.3)], [], None),
        "MOUTH_BEAK": ([("mouthPucker", 1.0), ("mouthFunnel", 0.35)], [], None),
    }
    for S in ("LEFT", "RIGHT"):
        s = _side(S)
        table[f"{S}_LIP_RAISER"] = ([(f"mouthUpperUp_{s}", 1.0)], [], None)
        table[f"{S}_ZYGOMATIC"] = ([(f"mouthSmile_{s}", 1.0)], [], None)
        table[f"{S}_RISORIUS"] = ([(f"mouthStretch_{s}", 1.0)], [], None)
        table[f"{S}_DEPRESSOR"] = ([(f"mouthFrown_{s}", 1.0)], [], None)
        table[f"{S}_EYELID"] = ([(f"eyeBlink_{s}", 1.0)], [(f"eyeWide_{s}", 1.0)], None)
        table[f"MOVE_{S}_EYEBROW"] = ([(f"browInnerUp_{s}", 1.0), (f"browOuterUp_{s}", 1.0)],
                                      [(f"browDown_{s}", 1.0)], "BROW_MAX")
        table[f"MOVE_{S}_EYE_VERTICAL"] = ([(f"eyeLookUp_{s}", 1.0)], [(f"eyeLookDown_{s}", 1.0)], "V_MAX")
        towards_left, away = ("eyeLookOut", "eyeLookIn") if s == "L" else ("eyeLookIn", "eyeLookOut")
        table[f"MOVE_{S}_EYE_HORIZONTAL"] = ([(f"{towards_left}_{s}", 1.0)], [(f"{away}_{s}", 1.0)], "H_MAX")
    # the lips close the gap the jaw left: mouthClose at the jaw's weight closes it fully
    for name in ("CLOSE_UPPER_LIP", "CLOSE_LOWER_LIP"):
        table[name] = ([("mouthClose", 0.5)], [], "VERTICAL_JAW")
    return table


PROCEDURE_TARGETS = MappingProxyType(_procedure_targets())
# the eye procedures also turn the eyeball geometrically (ICT's shapes only move the lids)
ALSO_GEOMETRIC = frozenset(n for n in PROCEDURE_TARGETS if "_EYE_" in n)


def target_weights(procedure: str, value: float, targets, basics: dict, values: dict) -> list | None:
    """[(target name, weight)] for a procedure at ``value`` on an actor with these targets, or
    None when the actor lacks one of the procedure's targets (it then stays geometric)."""
    entry = PROCEDURE_TARGETS.get(procedure)
    if entry is None:
        return None
    positive, negative, scale_by = entry
    if not all(name in targets for name, _ in positive + negative):
        return None
    if not value:
        return []
    if scale_by == "VERTICAL_JAW":
        scale = values.get("VERTICAL_JAW", 0.0) * basics["JAW_MAX"] / REFERENCE["JAW_MAX"]
    elif scale_by is not None:
        scale = basics[scale_by] / REFERENCE[scale_by]
    else:
        scale = 1.0
    chosen = positive if value > 0 else negative
    return [(name, abs(value) * factor * scale) for name, factor in chosen]


def _arkit_to_ama() -> dict:
    """ARKit name -> [(procedure, factor)]."""
    table = {"jawOpen": [("VERTICAL_JAW", 1.0)],
             "mouthPucker": [("MOUTH_BEAK", 1.0)], "mouthFunnel": [("MOUTH_BEAK", 0.5)],
             "mouthPressLeft": [("COMPRESSED_LIP", 0.5)], "mouthPressRight": [("COMPRESSED_LIP", 0.5)],
             "mouthRollUpper": [("COMPRESSED_LIP", 0.3)], "mouthRollLower": [("COMPRESSED_LIP", 0.3)],
             "browInnerUp": [("MOVE_LEFT_EYEBROW", 0.5), ("MOVE_RIGHT_EYEBROW", 0.5)]}
    for side, S in (("Left", "LEFT"), ("Right", "RIGHT")):
        table[f"eyeBlink{side}"] = [(f"{S}_EYELID", 1.0)]
        table[f"eyeWide{side}"] = [(f"{S}_EYELID", -1.0)]
        table[f"eyeSquint{side}"] = [(f"{S}_EYELID", 0.3)]
        table[f"mouthSmile{side}"] = [(f"{S}_ZYGOMATIC", 1.0)]
        table[f"mouthStretch{side}"] = [(f"{S}_RISORIUS", 1.0)]
        table[f"mouthFrown{side}"] = [(f"{S}_DEPRESSOR", 1.0)]
        table[f"mouthUpperUp{side}"] = [(f"{S}_LIP_RAISER", 1.0)]
        table[f"browOuterUp{side}"] = [(f"MOVE_{S}_EYEBROW", 0.5)]
        table[f"browDown{side}"] = [(f"MOVE_{S}_EYEBROW", -1.0)]
        table[f"eyeLookUp{side}"] = [(f"MOVE_{S}_EYE_VERTICAL", 1.0)]
        table[f"eyeLookDown{side}"] = [(f"MOVE_{S}_EYE_VERTICAL", -1.0)]
    # horizontal: + looks towards the actor's left, which is "out" for the left eye
    table["eyeLookOutLeft"] = [("MOVE_LEFT_EYE_HORIZONTAL", 1.0)]
    table["eyeLookInLeft"] = [("MOVE_LEFT_EYE_HORIZONTAL", -1.0)]
    table["eyeLookInRight"] = [("MOVE_RIGHT_EYE_HORIZONTAL", 1.0)]
    table["eyeLookOutRight"] = [("MOVE_RIGHT_EYE_HORIZONTAL", -1.0)]
    return table


ARKIT_TO_AMA = MappingProxyType(_arkit_to_ama())


def arkit_to_parameters(weights: dict, targets=None) -> dict:
    """{parameter: value} for one frame of ARKit weights {ARKit name: 0..1}: the actor's own
    targets where it has them (``targets``: the actor's), else the AMA procedures by
    ``ARKIT_TO_AMA``."""
    targets = targets or {}
    if has_arkit_targets(targets):
        out = {}
        for name, w in weights.items():
            for target in arkit_targets(targets, name):
                out[target] = out.get(target, 0.0) + float(w)
        return out
    out: dict[str, float] = {}
    for name, w in weights.items():
        for procedure, factor in ARKIT_TO_AMA.get(name, ()):
            out[procedure] = out.get(procedure, 0.0) + float(w) * factor
    jaw = float(weights.get("jawOpen", 0.0))
    close = float(weights.get("mouthClose", 0.0))
    if close > 0 and jaw > 1e-6:   # ARKit's mouthClose is the part of jawOpen the lips stay shut
        out["CLOSE_UPPER_LIP"] = out["CLOSE_LOWER_LIP"] = min(close / jaw, 1.0)
    return out
