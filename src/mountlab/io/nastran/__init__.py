"""Nastran bulk data in and out: read a deck into a System, write a System as a deck.

Nastran has no units: reading and writing name a consistent unit system (:data:`UNIT_SYSTEMS`).
"""

from mountlab.io.nastran._read import NASTRAN_SUFFIXES, read_bdf
from mountlab.io.nastran._springs import RotationalRatesWarning
from mountlab.io.nastran._units import UNIT_SYSTEMS, UnitSystem, unit_system
from mountlab.io.nastran._write import dump_bdf, write_bdf

__all__ = [
    "NASTRAN_SUFFIXES",
    "UNIT_SYSTEMS",
    "RotationalRatesWarning",
    "UnitSystem",
    "dump_bdf",
    "read_bdf",
    "unit_system",
    "write_bdf",
]
