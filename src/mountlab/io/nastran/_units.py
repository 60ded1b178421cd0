"""Consistent unit systems of Nastran decks (Nastran itself has none: the user states them).

Each system is a length, a mass and a time unit; force, stiffness, damping, inertia and frequency follow
(frequency in cycles per time unit: kHz when the time unit is the millisecond).
"""

from __future__ import annotations

from dataclasses import dataclass

from mountlab.errors import InputError

__all__ = ["UNIT_SYSTEMS", "UnitSystem", "unit_system"]

_LBF = 4.4482216152605  # [N], exact by definition (avoirdupois pound times standard gravity)


@dataclass(frozen=True)
class UnitSystem:
    """Scale factors from deck units to SI: ``value_SI = value_deck * factor``.

    Parameters
    ----------
    name : str
    length, mass, time : float [m, kg, s]
    description : str
        The units in words, for messages and deck headers.
    """

    name: str
    length: float
    mass: float
    time: float
    description: str

    @property
    def force(self) -> float:
        return self.mass * self.length / self.time**2

    @property
    def moment(self) -> float:
        return self.force * self.length

    @property
    def stiffness(self) -> float:
        return self.mass / self.time**2

    @property
    def damping(self) -> float:
        return self.mass / self.time

    @property
    def inertia(self) -> float:
        return self.mass * self.length**2

    @property
    def frequency(self) -> float:
        return 1.0 / self.time


UNIT_SYSTEMS: dict[str, UnitSystem] = {
    s.name: s
    for s in (
        UnitSystem("SI", 1.0, 1.0, 1.0, "m, kg, s; force N"),
        UnitSystem("mm-t-s", 1e-3, 1e3, 1.0, "mm, tonne, s; force N, stiffness N/mm"),
        UnitSystem("mm-kg-ms", 1e-3, 1.0, 1e-3, "mm, kg, ms; force kN, stiffness kN/mm, frequency kHz"),
        UnitSystem("mm-kg-s", 1e-3, 1.0, 1.0, "mm, kg, s; force mN, stiffness N/m"),
        UnitSystem("mm-g-ms", 1e-3, 1e-3, 1e-3, "mm, g, ms; force N, stiffness N/mm, frequency kHz"),
        UnitSystem("m-t-s", 1.0, 1e3, 1.0, "m, tonne, s; force kN, stiffness kN/m"),
        UnitSystem("cm-g-s", 1e-2, 1e-3, 1.0, "cm, g, s; force dyn"),
        UnitSystem("in-lbf-s", 0.0254, _LBF / 0.0254, 1.0, "in, lbf*s^2/in, s; force lbf, stiffness lbf/in"),
        UnitSystem("ft-lbf-s", 0.3048, _LBF / 0.3048, 1.0, "ft, slug, s; force lbf, stiffness lbf/ft"),
    )
}
_ALIASES = {"m-kg-s": "SI", "mm-mg-s": "mm-t-s", "ft-slug-s": "ft-lbf-s", "in-slinch-s": "in-lbf-s"}


def unit_system(name: str | None) -> UnitSystem:
    """The unit system called ``name`` (case-insensitive; aliases m-kg-s, mm-Mg-s, ft-slug-s, in-slinch-s).

    Raises
    ------
    InputError
        No name (a deck has no units of its own) or an unknown one; the message lists the systems.
    """
    listing = ", ".join(UNIT_SYSTEMS)
    if name is None or not str(name).strip():
        raise InputError(
            "a Nastran deck has no units of its own: give its consistent unit system with --units "
            f"(one of {listing})"
        )
    key = str(name).strip().lower()
    key = _ALIASES.get(key, key)
    for system_name, system in UNIT_SYSTEMS.items():
        if system_name.lower() == key:
            return system
    raise InputError(f"--units {name!r} is not a known unit system; give one of {listing}")
