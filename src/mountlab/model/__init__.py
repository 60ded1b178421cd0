"""Frozen inputs: body, mounts, element models, system."""

from mountlab.model.body import Body, orientation_angles, rotation_xyz, skew_L
from mountlab.model.elements import (
    Element,
    Hydraulic,
    Hysteretic,
    KelvinVoigt,
    Maxwell,
    MechanicalModel,
    RationalStiffness,
    Table,
    TransferFunction,
)
from mountlab.model.system import AXES, DOF_NAMES, Excitation, Mount, System

__all__ = [
    "AXES",
    "DOF_NAMES",
    "Body",
    "Element",
    "Excitation",
    "Hydraulic",
    "Hysteretic",
    "KelvinVoigt",
    "Maxwell",
    "MechanicalModel",
    "Mount",
    "RationalStiffness",
    "System",
    "Table",
    "TransferFunction",
    "orientation_angles",
    "rotation_xyz",
    "skew_L",
]
