"""Process modules, one per capability and platform, as CRAM has them: navigation, arm motion, gripper,
tray, button. ``operators_for(platform)`` maps each operator of the fixtures/README.md contract to the
module that runs it on that platform; an operator the platform cannot run is absent."""

from __future__ import annotations

from collections.abc import Callable

from ..platforms import Platform
from . import arm_motion, button, gripper, navigation, tray

ProcessModule = Callable[..., str | None]
"""Runs one operator: ``(ctx, *arguments)``, raising ``StepFailure`` with the reason when it cannot; it
may return a note on what it did (a grasp's contacts, what a released object rests on)."""

# Operator -> (capability, function). Argument order is the contract's.
CONTRACT: dict[str, tuple[str, ProcessModule]] = {
    "!move-to": ("navigation", navigation.move_to),
    "!move-arm-to": ("arm motion", arm_motion.move_arm_to),
    "!park-arm": ("arm motion", arm_motion.park_arm),
    "!change-gripper-state": ("gripper", gripper.change_gripper_state),
    "!grasp": ("gripper", gripper.grasp),
    "!release": ("gripper", gripper.release),
    "!press-button": ("button", button.press_button),
    "!move-tray": ("tray", tray.move_tray),
    "!put-on-tray": ("tray", tray.put_on_tray),
    "!take-from-tray": ("tray", tray.take_from_tray),
}
# What each argument names, so that a plan with a symbol the world or robot lacks is refused up front.
SIGNATURES: dict[str, tuple[str, ...]] = {
    "!move-to": ("robot", "region", "region"),
    "!move-arm-to": ("arm", "pose"),
    "!park-arm": ("arm",),
    "!change-gripper-state": ("arm", "gripper-state"),
    "!grasp": ("arm", "object"),
    "!release": ("arm", "object", "location"),
    "!press-button": ("arm", "object"),
    "!move-tray": ("tray", "tray-configuration"),
    "!put-on-tray": ("arm", "object", "tray"),
    "!take-from-tray": ("arm", "object", "tray"),
}
ARITY = {name: len(kinds) for name, kinds in SIGNATURES.items()}


def operators_for(platform: Platform) -> dict[str, tuple[str, ProcessModule]]:
    ops = dict(CONTRACT)
    if platform.tray is None:
        for name, (capability, _) in CONTRACT.items():
            if capability == "tray":
                ops.pop(name)
    return ops
