"""The classes a mesh harmonic falls into, for the law and for the measurement alike.

The phase-tuning law (the paper's Table 1) predicts, for each harmonic of a mesh
frequency, whether it excites (E) or suppresses (S) the central members' translation (T)
and rotation (R); the analyser measures the same classes from the signals, and may find
a line neither clearly excited nor clearly suppressed: indeterminate (?). Both speak this
one vocabulary, which sits below the physics and the signal processing so that neither
has to import the other. The strings ("TE", "R?", ...) are what messages and JSON carry.

The rule from a tuning factor to the classes (:func:`classify`) lives here too: the law of a
gear set (:mod:`planetary_ros.gears.phasing`, k from its tooth counts) and the alternative
laws a verdict weighs the signals against (:mod:`planetary_ros.dsp.verdict`, k = mod(l r, N)
for every residue r and planet count N) are the one rule applied to different k.
"""

from __future__ import annotations

from collections.abc import Mapping
from enum import StrEnum
from typing import NamedTuple

#: The central members judged by default: both suns, whose housing accelerometers and input
#: encoder the rig has (the paper's test rig measures sun 1).
MEMBERS = ("sun1", "sun2")


class Direction(StrEnum):
    """The motion of a central member that a class is about."""

    TRANSLATIONAL = "translational"
    ROTATIONAL = "rotational"

    @property
    def letter(self) -> str:
        return "T" if self is Direction.TRANSLATIONAL else "R"


class TuningClass(StrEnum):
    """Excited, suppressed or indeterminate, in translation or rotation."""

    TE = "TE"
    TS = "TS"
    T_INDETERMINATE = "T?"
    RE = "RE"
    RS = "RS"
    R_INDETERMINATE = "R?"

    @classmethod
    def of(cls, direction: Direction, excited: bool | None) -> TuningClass:
        """The class of a line in ``direction``: excited, suppressed, or (None) neither."""
        return _CLASS_OF[direction, excited]

    @property
    def determinate(self) -> bool:
        """Excited or suppressed (a measurement that could tell)."""
        # The member is its string: str's method, not the enum's slower ``value``.
        return not str.endswith(self, "?")

    @property
    def excited(self) -> bool:
        """TE or RE."""
        return str.endswith(self, "E")


_CLASS_OF = {
    (d, excited): TuningClass(d.letter + ("?" if excited is None else "E" if excited else "S"))
    for d in Direction
    for excited in (True, False, None)
}


class Prediction(NamedTuple):
    """The law's classes of one harmonic of one mesh frequency, with the tuning factor and
    planet count they come from (so the law also says on which fixed-frame sideband a
    translational excitation appears: :attr:`sidebands`)."""

    translational: TuningClass
    rotational: TuningClass
    #: k = mod(l r, N) [-].
    k: int = 0
    #: N [-]; 0 where the law's source does not say (no sideband is then predicted).
    planets: int = 0

    @property
    def classes(self) -> tuple[TuningClass, TuningClass]:
        """(translational, rotational): what the paper's tables list."""
        return self.translational, self.rotational

    @property
    def sidebands(self) -> frozenset[int]:
        """The fixed-frame sideband(s) of a translationally excited harmonic: +1 for
        l f_m + f_c, -1 for |l f_m - f_c| (:func:`translational_sidebands`); both where the
        planet count is not known, none where the harmonic is suppressed in translation."""
        if not self.translational.excited:
            return frozenset()
        if not self.planets:
            return frozenset((1, -1))
        return frozenset(translational_sidebands(self.k, self.planets))


#: The law as the analysis is compared against it: (stage, harmonic) -> prediction.
PredictedLaw = Mapping[tuple[int, int], Prediction]


def tuning_factor(harmonic: int, residue: int, planets: int) -> int:
    """k = mod(l r, N) [-]: for a gear set r is its sun's tooth count Zs (the paper's Eq. 8)."""
    return (harmonic * residue) % planets


def classify(k: int, planets: int) -> Prediction:
    """(translational, rotational) class of a harmonic with tuning factor k (Table 1).

    TE when l Zs = +-1 (mod N), i.e. k = 1 or N - 1; RE when k = 0.
    """
    translational = (k - 1) % planets == 0 or (k + 1) % planets == 0
    return Prediction(
        TuningClass.of(Direction.TRANSLATIONAL, translational),
        TuningClass.of(Direction.ROTATIONAL, k % planets == 0),
        k % planets,
        planets,
    )


def excites_planet_modes(k: int, planets: int) -> bool:
    """Both central-member classes suppressed (k not 0, 1 or N - 1, N >= 4): only the
    planet modes respond to the harmonic."""
    p = classify(k, planets)
    return planets >= 4 and not p.translational.excited and not p.rotational.excited


def translational_sidebands(k: int, planets: int) -> set[int]:
    """The fixed-frame carrier sideband(s), +1 for l f_m + f_c and -1 for l f_m - f_c, a
    translationally excited harmonic appears at: its net force turns forward in the
    carrier frame for k = 1 and backward for k = N - 1 (the model's sign convention, seen
    on the rig's spectra: 3 f_m1 with k = 1 at + f_c1, 1 and 5 f_m1 with k = 3 at - f_c1);
    none where the harmonic is suppressed in translation."""
    sides = set()
    if k % planets == 1 % planets:
        sides.add(1)
    if k % planets == (planets - 1) % planets:
        sides.add(-1)
    return sides


def pattern(planets: int, residue: int, harmonics: int) -> tuple[Prediction, ...]:
    """The classes of harmonics 1..``harmonics`` of a stage of ``planets`` planets whose sun
    tooth count is ``residue`` modulo ``planets``."""
    return tuple(
        classify(tuning_factor(h, residue, planets), planets) for h in range(1, harmonics + 1)
    )
