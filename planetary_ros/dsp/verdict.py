"""The verdict on a law: does the evidence of a stage confirm it, contradict it, or not tell?

Line-by-line agreement cannot answer that on data from a real gear set: gear errors excite
lines the tuning suppresses (the paper's Section 4.4), so a good law disagrees somewhere on
every measured run. The question a careful engineer asks instead is comparative: do the
measured levels follow this law better than they follow the laws the stage could have had?

Lines. Translation is weighed at both fixed-frame lines of every harmonic, l f_m + f_c and
|l f_m - f_c|, as two lines: a tuning-excited harmonic puts its net force on one of them
(k = 1: + f_c, k = N - 1: - f_c; :func:`planetary_ros.tuning_class.translational_sidebands`),
gear errors modulate both. A law therefore calls one sideband excited and the other
suppressed, which is what tells r from N - r (the same classes, mirrored sides) and an
error-excited line (both sides alike) from a tuned one. Rotation has one line a harmonic.

Rivals: the question each answer asks. A stage's planet count N is known (the law carries
it, from the config or the rig info), so the verdict answers "does this gear set's phasing
hold?" against the laws a user can mean: every other residue r' = 0..N-1 of that N
(k = mod(l r', N), the paper's Eq. 8, Table 1), and errors alone, the pattern of a stage
without phasing (one planet: every line of every harmonic excited, k = 0). Rivals with equal
lines over the judged harmonics cannot be told apart by any measurement and are one rival,
named by its smallest (N', r). Only where a law does not carry its planet count are the
rivals every (N', r) for N' = 2..``max_planets``; that blind search is what ``identify``
does (:func:`ranked`).

Evidence. A judged line's level is its amplitude in dB under the strongest detected line of
its channel. A line under the detection limit (SNR < ``snr_db``) is known only to lie under
that limit: an interval reaching down to -inf. Levels within ``tie_db`` of each other are
not told apart.

Score of a pattern in one direction (rank-based, so robust to the frequency response that
makes one excited harmonic 30 dB stronger than another): over every channel of the
direction, the fraction of ordered pairs (a, b) with a predicted excited and b predicted
suppressed in which a lies above b, a tie counting one half. An anchor at ``anchor_db``
(the level under which nothing is called excitation) joins both sides, so a pattern that
calls everything excited (or suppressed) is scored too: its excited lines must lie above
the anchor, its suppressed ones under it. 1 is a perfect separation, 0.5 no evidence either
way: what errors alone give any pattern, lines unordered by the phasing. A stage's score
averages its measured directions; it ranks the blind search, while a verdict weighs each
direction on its own lines (calibration: averaging lets a rotation that errors have blurred
drag down a translation that shows the law plainly, and the reverse).

Law against rival (head to head). The pairs both patterns order alike say nothing between
them; what tells a law from a rival are the pairs one orders and the other does not. Their
balance, 2 h - 1 of the fraction h that favour the law, is +1 where every such pair bears
the law out and -1 where every one bears out the rival, so it does not shrink as harmonics
they agree on are added. Pairs of a line against a line and of a line against the anchor
are two kinds, averaged alike: a law that calls no line excited (an in-phase stage's
translation) has pairs of the second kind only, its rival dozens of the first.

Verdict per stage and direction. The competitors are the rivals whose lines in that
direction differ from the law's. ``confirmed`` when the law's balance against every one of
them (errors alone included) is at least ``confirm_margin`` and it separates the
direction's lines at least ``confirm_score``; ``contradicted`` when another residue of the
planet count has a balance of ``contradict_margin`` over the law, separates the lines well
(``contradict_score``), and has that balance over errors alone too. Errors alone never
contradict a law: data that gear errors dominate hide the phasing, they do not disprove it,
and such a run is ``inconclusive``, as is one with too little measured. The thresholds are
calibrated by Monte Carlo on held-out runs (docs/analysis.md, bench/verdict_calibration.py).
The lines that decided (:attr:`StageVerdict.deciding`) are those where the law and its
closest rival differ, the most telling first.

A law that calls every line excited (an in-phase stage's rotation) claims no order among
its lines, so pairs of a line against a line cannot bear it out, and its pairs against the
anchor measure the levels against the channel's strongest line, not against the law: on
gears as made one line can stand far over the rest (the profile error lifts harmonic 1 of
an in-phase rotation 25-51 dB over its other harmonics at ISO classes 5-8, on the rig), and
every other line then falls under the anchor whatever the phasing. Such a law is weighed
instead by what it does claim: its lines are there (its separation is the share of its
lines detected), and the laws that would suppress some of them show that suppression in
the levels. A rival stands against it only where its own lines separate, line against
line, by at least ``rival_separation``; one whose claimed suppression the levels do not
show is no alternative (docs/analysis.md, "What the levels can tell").
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, NamedTuple

import numpy as np

from planetary_ros.dsp.classify import LineLevel
from planetary_ros.dsp.settings import Thresholds
from planetary_ros.tuning_class import Direction, PredictedLaw, Prediction, pattern


class Verdict(StrEnum):
    """What the evidence of a stage says of a law's classes in one direction."""

    CONFIRMED = "confirmed"
    CONTRADICTED = "contradicted"
    INCONCLUSIVE = "inconclusive"


@dataclass(frozen=True)
class VerdictSettings:
    """The statistic's constants (module docstring; calibration in docs/analysis.md).

    Attributes:
        snr_db: detection threshold [dB] (the classifier's).
        anchor_db: level under the channel's strongest line that separates excitation from
            its absence [dB].
        tie_db: levels closer than this are not told apart [dB].
        confirm_margin, contradict_margin: margins of the direction's score [-].
        confirm_score: the least separation of the direction's lines to confirm the law [-].
        contradict_score: the least score of a rival that contradicts the law: it must
            explain the signals well, not merely less badly [-]. Over 14400 right-law
            judgements of the calibration (3600 runs, 7 gear sets, measured-like and ISO
            classes 5-8) the closest other residue scored 0.83 at most.
        rival_separation: the least separation of its own lines, line against line, a
            rival needs to stand against a law that calls every line of the direction
            excited (module docstring, "A law that calls every line excited") [-].
        max_planets: the largest planet count of the blind search (a law without its
            planet count; ``identify``).
    """

    snr_db: float = 10.0
    anchor_db: float = -30.0
    tie_db: float = 3.0
    confirm_margin: float = 0.1
    contradict_margin: float = 0.1
    confirm_score: float = 0.6
    contradict_score: float = 0.85
    rival_separation: float = 0.6
    max_planets: int = 8

    @classmethod
    def from_thresholds(cls, thresholds: Thresholds, **overrides: Any) -> VerdictSettings:
        """The verdict's settings on the classifier's thresholds: the same detection limit,
        and the anchor where an excited line is expected (``expected_within_db``)."""
        return cls(snr_db=thresholds.snr_db, anchor_db=-thresholds.expected_within_db, **overrides)


#: The rival "errors alone": a stage without phasing (one planet, k = 0 for every l), whose
#: gear errors excite every line of every harmonic.
ERRORS_ALONE = (1, 0)


@dataclass(frozen=True)
class Candidate:
    """A law the stage could have had, with how well the signals follow it."""

    planets: int
    residue: int
    score: float
    direction_scores: dict[Direction, float]
    #: Equivalent candidates (equal lines over the judged harmonics), as (N', r).
    equivalent: tuple[tuple[int, int], ...] = ()
    #: Its excited flags over the evidence's lines, per direction.
    pattern: Pattern = ((), ())

    @property
    def errors_alone(self) -> bool:
        """The rival without phasing (every line excited), or one no line tells from it."""
        return ERRORS_ALONE in ((self.planets, self.residue), *self.equivalent)

    def to_dict(self) -> dict[str, Any]:
        return {
            "planets": self.planets,
            "residue": self.residue,
            "errors_alone": self.errors_alone,
            "score": _num(self.score),
            "translational_score": _num(self.direction_scores.get(Direction.TRANSLATIONAL)),
            "rotational_score": _num(self.direction_scores.get(Direction.ROTATIONAL)),
            "equivalent": [list(x) for x in self.equivalent],
        }


@dataclass(frozen=True)
class DecidingLine:
    """A line on which the law and its closest rival differ: its level and which of the two
    it bears out."""

    harmonic: int
    #: +1: l f_m + f_c, -1: |l f_m - f_c|, 0: rotation's line l f_m.
    side: int
    channel: str
    #: Level under the channel's strongest detected line [dB]: (low, high), low -inf for a
    #: line under the detection limit.
    level_db: tuple[float, float]
    law_excited: bool
    #: True: the level bears out the law; False: the rival; None: neither (near the anchor).
    supports_law: bool | None

    def to_dict(self) -> dict[str, Any]:
        low, high = self.level_db
        return {
            "harmonic": self.harmonic,
            "side": self.side,
            "channel": self.channel,
            "level_db": _num(high),
            "detected": math.isfinite(low),
            "law": "excited" if self.law_excited else "suppressed",
            "rival": "suppressed" if self.law_excited else "excited",
            "supports": ""
            if self.supports_law is None
            else "law"
            if self.supports_law
            else "rival",
        }

    def describe(self) -> str:
        """``3f_m+f_c sun1_acc_x -12 dB (law E, rival S: law)``."""
        line = f"{self.harmonic}f_m" + {1: "+f_c", -1: "-f_c", 0: ""}[self.side]
        low, high = self.level_db
        level = f"{high:.0f} dB" if math.isfinite(low) else f"<{high:.0f} dB"
        law, rival = ("E", "S") if self.law_excited else ("S", "E")
        who = {None: "neither", True: "law", False: "rival"}[self.supports_law]
        return f"{line} {self.channel} {level} (law {law}, rival {rival}: {who})"


@dataclass(frozen=True)
class StageVerdict:
    """The verdict on the law's classes of one stage in one direction."""

    stage: int
    direction: Direction
    verdict: Verdict
    score: float
    #: :attr:`Assessment.direction_score`.
    direction_score: float
    best_alternative: Candidate | None
    margin: float
    #: The lines that separate the law from its closest rival the most (the verdict's why).
    deciding: tuple[DecidingLine, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        return {
            "stage": self.stage,
            "direction": str(self.direction),
            "verdict": str(self.verdict),
            "score": _num(self.score),
            "direction_score": _num(self.direction_score),
            "best_alternative": None
            if self.best_alternative is None
            else self.best_alternative.to_dict(),
            "margin": _num(self.margin),
            "deciding_lines": [d.to_dict() for d in self.deciding],
        }


def _num(x: float | None) -> float | None:
    """JSON has neither NaN nor infinity: an unknown value is null."""
    return None if x is None or not math.isfinite(x) else round(x, 4)


class Observation(NamedTuple):
    """One judged line of one channel: what the verdict weighs."""

    stage: int
    harmonic: int
    direction: Direction
    channel: str
    line: LineLevel
    #: The smallest level worth calling vibration in this channel's quantity (0: none).
    significance: float = 0.0
    #: A translational line's side: +1 l f_m + f_c, -1 |l f_m - f_c|; 0 for rotation, or a
    #: translational line read without its side (the stronger of the two).
    side: int = 0


#: A pattern's excited flags over the evidence's lines, per direction.
Pattern = tuple[tuple[bool, ...], tuple[bool, ...]]
_DIRECTIONS = (Direction.TRANSLATIONAL, Direction.ROTATIONAL)
#: A line of a stage's evidence: (harmonic, side).
LineKey = tuple[int, int]


@dataclass(frozen=True)
class _Channel:
    """One channel's lines of one stage in one direction: level intervals [dB] per line
    (index into the direction's line keys), and the pairwise 'above' matrix with the anchor
    appended as the last row and column."""

    name: str
    line_index: tuple[int, ...]
    levels: tuple[tuple[float, float], ...]
    above: np.ndarray

    @functools.cached_property
    def known(self) -> np.ndarray:
        """Per pair (flattened), rows: 'above' where the order is known, 'below' where it
        is known, and known (a tie, 0.5, tells neither): what a head-to-head counts, so
        that one matrix product per channel counts it (the entries are 0 or 1, their
        sums exact)."""
        known = (self.above != 0.5).ravel()
        return np.stack([self.above.ravel() * known, (1.0 - self.above.ravel()) * known, known])


@dataclass(frozen=True)
class StageEvidence:
    """Everything measured of one stage: its judged harmonics and, per direction, the lines
    (harmonic, side) and the channels that read them."""

    stage: int
    harmonics: tuple[int, ...]
    channels: dict[Direction, tuple[_Channel, ...]]
    lines: dict[Direction, tuple[LineKey, ...]]
    #: The level under which nothing is called excitation [dB] (the settings').
    anchor_db: float = VerdictSettings.anchor_db

    def direction_score(self, direction: Direction, excited: tuple[bool, ...]) -> float | None:
        """Rank separation of ``excited`` over the rest in ``direction`` (None: unmeasured)."""
        chans = self.channels.get(direction, ())
        if not chans:
            return None
        total = pairs = 0.0
        for ch in chans:
            rows, cols = _score_cells(ch.line_index, excited)
            block = ch.above[rows, cols]
            total += block.sum() - 0.5  # the anchor against itself is not a pair
            pairs += block.size - 1
        return total / pairs if pairs else None

    def line_separation(self, direction: Direction, excited: tuple[bool, ...]) -> float:
        """Rank separation of ``excited`` over the rest in ``direction``, line against line
        only (no anchor): how plainly the levels show the suppression a pattern claims (nan
        where it calls every line of each channel alike)."""
        total = pairs = 0.0
        for ch in self.channels.get(direction, ()):
            rows, cols = _separation_cells(ch.line_index, excited)
            block = ch.above[rows, cols]
            total += block.sum()
            pairs += block.size
        return total / pairs if pairs else math.nan

    def detected_share(self, direction: Direction) -> float | None:
        """The share of the direction's measured lines above the detection limit (None:
        unmeasured)."""
        lows = [low for ch in self.channels.get(direction, ()) for low, _ in ch.levels]
        return sum(math.isfinite(x) for x in lows) / len(lows) if lows else None

    def head_to_head(
        self, direction: Direction, law: tuple[bool, ...], rival: tuple[bool, ...]
    ) -> float:
        """How the pairs that tell ``law`` from ``rival`` fall, in ``direction``: their
        balance 2 h - 1 of the fraction h that favour the law (a pair one of them predicts
        ordered and the other not, or the other way round, whose order the levels tell); 0
        where there is none. Pairs of a line against a line and of a line against the anchor are
        two kinds, weighed alike: a law that calls no line excited (an in-phase stage's
        translation) has pairs of the second kind only, while its rival has dozens of the
        first, and counted together the many would drown the few."""
        favour = np.zeros(2)
        count = np.zeros(2)
        for ch in self.channels.get(direction, ()):
            # Rows: law-only pairs (line-line, line-anchor), rival-only pairs (the same);
            # columns: above, below, known (:attr:`_Channel.known`).
            sums = _telling_pairs(ch.line_index, law, rival) @ ch.known.T
            favour += sums[:2, 0] + sums[2:, 1]
            count += sums[:2, 2] + sums[2:, 2]
        kinds = count > 0
        if not kinds.any():
            return 0.0
        return 2.0 * float((favour[kinds] / count[kinds]).mean()) - 1.0

    def score(self, pat: Pattern) -> tuple[float, dict[Direction, float]]:
        """The stage score of a pattern (mean over measured directions) and each direction's."""
        per = {}
        for d, excited in zip(_DIRECTIONS, pat, strict=True):
            s = self.direction_score(d, excited)
            if s is not None:
                per[d] = s
        return (sum(per.values()) / len(per) if per else math.nan), per

    def pattern(self, predictions: dict[int, Prediction]) -> Pattern:
        """A law's excited flags over these lines (``predictions``: harmonic -> classes)."""
        return tuple(  # type: ignore[return-value]
            tuple(_excited(predictions[h], d, side) for h, side in self.lines[d])
            for d in _DIRECTIONS
        )


# The index sets below depend only on which lines a channel read and on the patterns
# weighed, which recur every window of a stream (the same lines, the same laws): cached,
# each window pays only for its own levels. Read-only by their callers.


@functools.lru_cache(maxsize=4096)
def _score_cells(
    line_index: tuple[int, ...], excited: tuple[bool, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """Rows (excited lines and the anchor) and columns (the rest and the anchor) of a
    channel's ``above`` matrix that :meth:`StageEvidence.direction_score` sums."""
    flags = np.array([excited[i] for i in line_index] + [True])
    sup = np.array([not excited[i] for i in line_index] + [True])
    return _frozen(np.ix_(flags, sup))


@functools.lru_cache(maxsize=4096)
def _separation_cells(
    line_index: tuple[int, ...], excited: tuple[bool, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """Rows (excited lines) and columns (the rest) of a channel's ``above`` matrix, without
    the anchor (:meth:`StageEvidence.line_separation`)."""
    flags = np.array([excited[i] for i in line_index], dtype=bool)
    return _frozen(np.ix_(flags, ~flags))


# Each entry is 4 n^2 floats (35 kB for the 33 lines of a stage at 25.6 kHz): a stream
# needs a few dozen, a run through changing speed more, so a few hundred are kept.
@functools.lru_cache(maxsize=512)
def _telling_pairs(
    line_index: tuple[int, ...], law: tuple[bool, ...], rival: tuple[bool, ...]
) -> np.ndarray:
    """The pairs of a channel's ``above`` matrix that tell ``law`` from ``rival``
    (:meth:`StageEvidence.head_to_head`), flattened, as rows of 0 and 1: those only the
    law orders, line against line and line against the anchor, then those only the rival
    orders, the same two kinds."""
    n = len(line_index) + 1
    mine = np.array([law[i] for i in line_index] + [True])
    theirs = np.array([rival[i] for i in line_index] + [True])
    pairs_l = np.outer(mine, np.append(~mine[:-1], True))
    pairs_r = np.outer(theirs, np.append(~theirs[:-1], True))
    pairs_l[n - 1, n - 1] = pairs_r[n - 1, n - 1] = False
    only_l, only_r = pairs_l & ~pairs_r, pairs_r & ~pairs_l
    anchor = np.zeros((n, n), dtype=bool)
    anchor[n - 1, :] = anchor[:, n - 1] = True
    kinds = [only_l & ~anchor, only_l & anchor, only_r & ~anchor, only_r & anchor]
    rows = np.stack([k.ravel() for k in kinds]).astype(np.float64)
    rows.flags.writeable = False
    return rows


def _frozen(arrays: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray]:
    for a in arrays:
        a.flags.writeable = False
    return arrays  # type: ignore[return-value]


def _excited(p: Prediction, direction: Direction, side: int) -> bool:
    """Whether a law's prediction calls a line excited: rotation's by its class, a
    translational sideband where the excitation lands on it, a translational line read
    without its side by the class."""
    if direction == Direction.ROTATIONAL:
        return p.rotational.excited
    return p.translational.excited if side == 0 else side in p.sidebands


def _interval(line: LineLevel, strongest: float, snr_db: float) -> tuple[float, float] | None:
    """A line's level [dB under the channel's strongest detected line] as (low, high)."""
    if not (line.amplitude == line.amplitude and line.snr_db == line.snr_db):
        return None  # not measured
    if line.snr_db >= snr_db:
        v = 20 * math.log10(max(line.amplitude, 1e-300) / strongest)
        return v, v
    limit = line.floor * 10 ** (snr_db / 20)
    return -math.inf, 20 * math.log10(max(limit, 1e-300) / strongest)


def _above(levels: list[tuple[float, float]], tie_db: float) -> np.ndarray:
    """m[a, b] = 1 where a lies above b by more than ``tie_db``, 0 where under, else 0.5."""
    lo = np.array([x[0] for x in levels])
    hi = np.array([x[1] for x in levels])
    with np.errstate(invalid="ignore"):
        up = lo[:, None] - hi[None, :] > tie_db
        down = lo[None, :] - hi[:, None] > tie_db
    return np.where(up, 1.0, np.where(down, 0.0, 0.5))


def evidence(observations: list[Observation], settings: VerdictSettings) -> list[StageEvidence]:
    """The stages' evidence from an analysis's judged lines. Levels are relative to each
    channel's strongest detected line over every family, so stages are weighed on one
    scale, and never to less than the channel's significance over the anchor: a line is
    above the anchor only if it is both near the strongest and worth calling vibration, so
    a channel in which nothing is detected is evidence that nothing is excited."""
    strongest: dict[str, float] = {}
    lift = 10 ** (-settings.anchor_db / 20)
    for ob in observations:
        ln = ob.line
        if not ob.channel:
            continue
        ref = strongest.get(ob.channel, 0.0)
        if ln.snr_db == ln.snr_db and ln.snr_db >= settings.snr_db:
            ref = max(ref, ln.amplitude)
        strongest[ob.channel] = max(ref, ob.significance * lift)
    strongest = {ch: ref for ch, ref in strongest.items() if ref > 0}
    out = []
    for stage in sorted({ob.stage for ob in observations}):
        mine = [ob for ob in observations if ob.stage == stage]
        harmonics = tuple(sorted({ob.harmonic for ob in mine}))
        channels: dict[Direction, tuple[_Channel, ...]] = {}
        lines: dict[Direction, tuple[LineKey, ...]] = {}
        for d in _DIRECTIONS:
            keys = tuple(sorted({(ob.harmonic, ob.side) for ob in mine if ob.direction == d}))
            index = {k: i for i, k in enumerate(keys)}
            lines[d] = keys
            by_channel: dict[str, dict[int, tuple[float, float]]] = {}
            for ob in mine:
                if ob.direction != d or ob.channel not in strongest:
                    continue
                iv = _interval(ob.line, strongest[ob.channel], settings.snr_db)
                if iv is not None:
                    by_channel.setdefault(ob.channel, {})[index[ob.harmonic, ob.side]] = iv
            chans = []
            for name, got in by_channel.items():
                idx = tuple(sorted(got))
                levels = [got[i] for i in idx]
                anchored = [*levels, (settings.anchor_db, settings.anchor_db)]
                chans.append(_Channel(name, idx, tuple(levels), _above(anchored, settings.tie_db)))
            if chans:
                channels[d] = tuple(chans)
        out.append(StageEvidence(stage, harmonics, channels, lines, settings.anchor_db))
    return out


@functools.lru_cache(maxsize=256)
def _law_of(n: int, r: int, top: int) -> dict[int, Prediction]:
    # Cached: every window of a stream asks for the same laws. Read-only by its callers.
    return {h + 1: p for h, p in enumerate(pattern(n, r, top))}


def _grouped(
    ev: StageEvidence, names: list[tuple[int, int]]
) -> list[tuple[Pattern, tuple[tuple[int, int], ...]]]:
    """The distinct patterns of the laws ``names`` ((N', r)) over the evidence's lines,
    each with its names."""
    top = max(ev.harmonics)
    lines = tuple(ev.lines[d] for d in _DIRECTIONS)
    out: dict[Pattern, list[tuple[int, int]]] = {}
    for name in names:
        out.setdefault(_law_pattern(lines, *name, top), []).append(name)
    return [(pat, tuple(names)) for pat, names in out.items()]


@functools.lru_cache(maxsize=4096)
def _law_pattern(
    lines: tuple[tuple[LineKey, ...], ...], planets: int, residue: int, top: int
) -> Pattern:
    """:meth:`StageEvidence.pattern` of the law (``planets``, ``residue``) over ``lines``
    (per direction). Cached: a stream's windows weigh the same laws over the same lines."""
    law = _law_of(planets, residue, top)
    return tuple(  # type: ignore[return-value]
        tuple(_excited(law[h], d, side) for h, side in keys)
        for d, keys in zip(_DIRECTIONS, lines, strict=True)
    )


def _blind_laws(max_planets: int) -> list[tuple[int, int]]:
    return [(n, r) for n in range(2, max_planets + 1) for r in range(n)]


def _scored(ev: StageEvidence, names: list[tuple[int, int]]) -> list[Candidate]:
    out = []
    for pat, same in _grouped(ev, names):
        score, per = ev.score(pat)
        if score == score:
            out.append(Candidate(*same[0], score, per, same[1:], pat))
    out.sort(key=lambda c: (-c.score, c.planets, c.residue))
    return out


def candidates(ev: StageEvidence, max_planets: int) -> dict[Pattern, tuple[tuple[int, int], ...]]:
    """Every distinct pattern over the evidence's lines of every (N', r), N' = 2..
    ``max_planets``, with the (N', r) that give it, smallest first."""
    return dict(_grouped(ev, _blind_laws(max_planets)))


def ranked(ev: StageEvidence, max_planets: int) -> list[Candidate]:
    """The blind search: every distinct (N', r) of N' = 2..``max_planets``, best stage score
    first (``identify``)."""
    return _scored(ev, _blind_laws(max_planets))


def rivals(ev: StageEvidence, planets: int, max_planets: int) -> list[Candidate]:
    """The rivals of a law of ``planets`` planets, best first: every residue of that planet
    count and errors alone; every (N', r) of the blind search where ``planets`` is 0."""
    names = [(planets, r) for r in range(planets)] if planets else _blind_laws(max_planets)
    # Errors alone is the law of one planet: k = 0 for every l, every line excited.
    return _scored(ev, [*names, ERRORS_ALONE])


def deciding_lines(
    ev: StageEvidence, direction: Direction, law: Pattern, rival: Pattern, count: int = 4
) -> tuple[DecidingLine, ...]:
    """The lines of ``direction`` on which ``law`` and ``rival`` differ, the most telling
    first: those whose level stands furthest from the anchor, where a line either side of
    it bears out one of the two."""
    i = _DIRECTIONS.index(direction)
    keys = ev.lines[direction]
    anchor_db = ev.anchor_db
    out = []
    for ch in ev.channels.get(direction, ()):
        for j, (low, high) in zip(ch.line_index, ch.levels, strict=True):
            if law[i][j] == rival[i][j]:
                continue
            excited = law[i][j]
            if low - anchor_db > 0:
                supports = excited
                strength = low - anchor_db
            elif high - anchor_db < 0:
                supports = not excited
                strength = anchor_db - high
            else:
                supports, strength = None, 0.0
            h, side = keys[j]
            out.append((strength, DecidingLine(h, side, ch.name, (low, high), excited, supports)))
    out.sort(key=lambda x: -x[0])
    return tuple(d for _, d in out[:count])


@dataclass(frozen=True)
class Assessment:
    """What the evidence of one stage and direction says of a law before any threshold: the
    law's scores, its closest rival (errors alone included) and its closest other residue.
    :meth:`verdict` applies the thresholds, so a calibration can try many on one
    assessment; :meth:`stage_verdict` adds the lines that separate the law from the rival
    it answers to."""

    stage: int
    direction: Direction
    score: float
    #: How well the law separates the direction's lines (:meth:`StageEvidence.direction_score`;
    #: a law that calls every line excited: the share of its lines detected).
    direction_score: float
    #: The closest rival that stands against the law (module docstring).
    best: Candidate | None
    #: The balance of the pairs that tell the law from its closest rival, 2 h - 1 of the
    #: fraction h that favour the law (:meth:`StageEvidence.head_to_head`): +1 all favour the
    #: law, -1 all the rival, 0 no evidence (inf: no rival differs).
    margin: float
    worst: Candidate | None
    #: The same against the closest other residue (nan: none differs).
    residue_margin: float
    #: That residue's balance against errors alone: a residue that does not explain the
    #: lines better than errors alone do is no evidence against the law (nan: it is errors
    #: alone's pattern in this direction).
    residue_over_errors: float
    #: The stage's evidence and the law's pattern over it: the lines that decided are read
    #: from them for the rival the verdict answers to, once the verdict is known.
    evidence: StageEvidence = field(repr=False, compare=False)
    law: Pattern = field(repr=False, compare=False)
    #: Some line of the stage, in either direction, is detected above the anchor: the
    #: stage's mesh is in the signals at all. Silence at every line (a config of another
    #: gear set puts them where nothing is) confirms no law, not even one that calls every
    #: line of this direction suppressed.
    seen: bool = True

    def verdict(self, st: VerdictSettings) -> Verdict:
        if (
            self.seen
            and self.margin >= st.confirm_margin
            and self.direction_score >= st.confirm_score
        ):
            return Verdict.CONFIRMED
        if (
            self.worst is not None
            and self.residue_margin <= -st.contradict_margin
            and self.worst.direction_scores[self.direction] >= st.contradict_score
            and self.residue_over_errors >= st.contradict_margin
        ):
            return Verdict.CONTRADICTED
        return Verdict.INCONCLUSIVE

    def stage_verdict(self, st: VerdictSettings) -> StageVerdict:
        """The verdict, with the rival it answers to: the other residue that contradicts
        the law, else the closest rival."""
        v = self.verdict(st)
        if v == Verdict.CONTRADICTED:
            best, margin = self.worst, self.residue_margin
        else:
            best, margin = self.best, self.margin
        deciding = (
            deciding_lines(self.evidence, self.direction, self.law, best.pattern) if best else ()
        )
        return StageVerdict(
            self.stage, self.direction, v, self.score, self.direction_score, best, margin, deciding
        )


def assess(
    observations: list[Observation],
    predicted: PredictedLaw,
    settings: VerdictSettings | None = None,
) -> list[Assessment]:
    """The assessment of ``predicted`` for every stage and measured direction, against the
    rivals of the law's own planet count (the module docstring)."""
    st = settings or VerdictSettings()
    out = []
    # The harmonics the law covers are judged (a rig info of fewer harmonics: those).
    observations = [o for o in observations if (o.stage, o.harmonic) in predicted]
    for ev in evidence(observations, st):
        mine = {h: predicted[ev.stage, h] for h in ev.harmonics}
        law = ev.pattern(mine)
        planets = max(p.planets for p in mine.values())
        score, per = ev.score(law)
        cands = rivals(ev, planets, st.max_planets)
        seen = any(
            low > ev.anchor_db
            for chans in ev.channels.values()
            for ch in chans
            for low, _ in ch.levels
        )
        for i, d in enumerate(_DIRECTIONS):
            if d not in per:
                continue
            versus = {
                id(c): ev.head_to_head(d, law[i], c.pattern[i])
                for c in cands
                if c.pattern[i] != law[i]
            }
            others = sorted(
                (c for c in cands if id(c) in versus),
                # Equally opposed rivals: the one that explains the lines best first.
                key=lambda c, d=d: (versus[id(c)], -c.direction_scores[d], c.planets, c.residue),
            )
            worst = next((c for c in others if not c.errors_alone), None)
            direction_score = per[d]
            if all(law[i]):
                # Every line excited (an in-phase rotation): the law claims no order among
                # its lines, so what it is weighed by is whether they are there, and a
                # rival counts only where its levels show the suppression it claims.
                direction_score = ev.detected_share(d) or 0.0
                others = [
                    c for c in others if ev.line_separation(d, c.pattern[i]) >= st.rival_separation
                ]
            best = others[0] if others else None
            every = (True,) * len(ev.lines[d])
            over_errors = (
                ev.head_to_head(d, worst.pattern[i], every)
                if worst is not None and worst.pattern[i] != every
                else math.nan
            )
            out.append(
                Assessment(
                    ev.stage,
                    d,
                    score,
                    direction_score,
                    best,
                    versus[id(best)] if best else math.inf,
                    worst,
                    versus[id(worst)] if worst else math.nan,
                    over_errors,
                    ev,
                    law,
                    seen,
                )
            )
    return out


def judge(
    observations: list[Observation],
    predicted: PredictedLaw,
    settings: VerdictSettings | None = None,
) -> list[StageVerdict]:
    """The verdict on ``predicted`` for every stage and measured direction (:func:`assess`,
    then the thresholds)."""
    st = settings or VerdictSettings()
    return [a.stage_verdict(st) for a in assess(observations, predicted, st)]
