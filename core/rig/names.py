"""Bone-name parsing for role detection: namespace, Rigify prefix, side, base word, segment index.

Recognised forms (case-insensitive where sensible)::

    thigh.L  thigh_L  thigh-L  thigh.l  Thigh L  thigh_left   L_Thigh  left_thigh  LeftUpLeg  ThighLeft
    DEF-thigh.L.001 (Rigify prefix DEF-/ORG-/MCH-, Blender duplicate / twist number .001)
    mixamorig:LeftUpLeg (any ``namespace:``)   LHipJoint (CMU: one capital L/R glued to a CamelCase word)
    upperleg01.L (MakeHuman: trailing digits are a segment index)   thigh_l / calf_l (Unreal)
"""

from __future__ import annotations

import re
from dataclasses import dataclass

# Role words: the base word of a bone name (lowercase, separators and trailing digits removed).
# Earlier words win when several bones match a role.
THIGH_WORDS: tuple[str, ...] = ("thigh", "upleg", "upperleg", "femur", "hip")
SHIN_WORDS: tuple[str, ...] = ("shin", "calf", "lowerleg", "leg", "knee", "shank", "tibia")
FOOT_WORDS: tuple[str, ...] = ("foot", "ankle")
PREFIX_RANK: dict[str, int] = {"DEF": 0, "": 1, "ORG": 2, "MCH": 3}  # Rigify: deform bones first

_PREFIX = re.compile(r"^(DEF|ORG|MCH)[-_.]", re.IGNORECASE)
_DUPLICATE = re.compile(r"[._](\d+)$")
_SIDE_WORD = r"(?:left|right|Left|Right|LEFT|RIGHT)"
_SIDE_PATTERNS = (
    re.compile(rf"^(?P<stem>.+?)[._\- ](?P<side>[LRlr]|{_SIDE_WORD})$"),  # thigh.L, thigh_left
    re.compile(rf"^(?P<side>{_SIDE_WORD})[._\- ]?(?P<stem>.+)$"),  # LeftUpLeg, left_thigh
    re.compile(r"^(?P<side>[LRlr])[._\- ](?P<stem>.+)$"),  # L_Thigh
    re.compile(r"^(?P<stem>.*[a-z0-9])(?P<side>Left|Right)$"),  # ThighLeft
    re.compile(r"^(?P<side>[LR])(?P<stem>[A-Z][a-z].*)$"),  # LHipJoint
)


@dataclass(frozen=True)
class NameParts:
    """A parsed bone name.

    Attributes:
        name: the full bone name.
        prefix: Rigify prefix ``"DEF"``, ``"ORG"``, ``"MCH"`` or ``""``.
        side: ``"L"``, ``"R"`` or ``None`` (no side marker).
        base: lowercase base word without separators or trailing digits (``"upperleg"``).
        index: (duplicate number, trailing-digit number), e.g. ``DEF-thigh.L.001`` -> (1, 0),
            ``upperleg02.L`` -> (0, 2); (0, 0) when absent.
    """

    name: str
    prefix: str
    side: str | None
    base: str
    index: tuple[int, int]


def parse_bone_name(name: str) -> NameParts:
    """Split a bone name into namespace-free prefix, side, base word and segment index."""
    stem = name.rsplit(":", 1)[-1].strip()
    prefix = ""
    m = _PREFIX.match(stem)
    if m:
        prefix, stem = m.group(1).upper(), stem[m.end():]
    dup = 0
    m = _DUPLICATE.search(stem)
    if m and len(m.group(1)) == 3:  # Blender's .001 numbering (after the side: thigh.L.001)
        dup, stem = int(m.group(1)), stem[:m.start()]
    side = None
    for pat in _SIDE_PATTERNS:
        m = pat.match(stem)
        if m:
            side = "L" if m.group("side")[0] in "Ll" else "R"
            stem = m.group("stem")
            break
    m = _DUPLICATE.search(stem)
    if m and len(m.group(1)) == 3 and dup == 0:  # thigh.001.L
        dup, stem = int(m.group(1)), stem[:m.start()]
    base = re.sub(r"[-_. ]", "", stem).lower()
    digits = re.search(r"\d+$", base)
    number = int(digits.group()) if digits else 0
    if digits:
        base = base[:digits.start()]
    return NameParts(name=name, prefix=prefix, side=side, base=base, index=(dup, number))


def word_rank(parts: NameParts, words: tuple[str, ...]) -> int | None:
    """Position of the name's base word in ``words`` (lower is better), ``None`` if absent."""
    try:
        return words.index(parts.base)
    except ValueError:
        return None


def candidate_key(parts: NameParts, words: tuple[str, ...]) -> tuple:
    """Sort key among bones matching a role: Rigify prefix, then word, then segment index, then name."""
    return (PREFIX_RANK.get(parts.prefix, 9), word_rank(parts, words), parts.index, parts.name)
