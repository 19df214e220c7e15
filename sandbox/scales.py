"""The one scale table: how big each command runs at each named scale (``--scale paper``).

A command's sizes are a frozen dataclass of its own (trials, episodes, learning seeds ...:
the fields differ); ``ScaleTable`` maps each scale's name to one such record, with a few
words per scale for ``--help``. It is the one lookup (``pick``: one error line naming the
option and the allowed names), the one listing (``listing``), and the one form MANIFEST.json
records of a scale's sizes (``to_dict``). The names, smallest first: quick < medium < paper
(``RANKS``); ``paper`` is the full scale, the paper's (section 3) or the study's registered
sizes. Every command's table, one line per scale (``lines``, ``markdown``):
``python -m sandbox scales``, and docs/scales.md.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import asdict, dataclass, field, fields, is_dataclass
from types import MappingProxyType

from .limits import check_choice

__all__ = ["RANKS", "ScaleTable", "to_dict", "describe", "lines", "markdown"]

RANKS = MappingProxyType({"quick": 0, "medium": 1, "paper": 2})  # larger = more computation


def to_dict(record) -> dict:
    """A size record (a dataclass, or a mapping) as JSON reads it back: nested dataclasses
    become objects, tuples lists, keys sorted; what MANIFEST.json records as ``sizes``."""
    sizes = asdict(record) if is_dataclass(record) else dict(record)
    return json.loads(json.dumps(sizes, sort_keys=True))


@dataclass(frozen=True)
class ScaleTable(Mapping):
    """name -> frozen size record of one command, and ``about``: name -> a few words (--help).

    Every name is one of ``RANKS``; a record with a ``name`` field carries its own name."""

    sizes: Mapping[str, object]
    about: Mapping[str, str] = field(default_factory=lambda: MappingProxyType({}))

    def __post_init__(self):
        object.__setattr__(self, "sizes", MappingProxyType(dict(self.sizes)))
        object.__setattr__(self, "about", MappingProxyType(dict(self.about)))
        for name, record in self.sizes.items():
            check_choice("a scale's name", name, tuple(RANKS))
            if not (is_dataclass(record) and type(record).__dataclass_params__.frozen):
                raise TypeError(f"the sizes of scale {name} must be a frozen dataclass, got {record!r}")
            if getattr(record, "name", name) != name:
                raise ValueError(f"the sizes of scale {name} are named {record.name!r}")
        if set(self.about) - set(self.sizes):
            raise ValueError(f"about names scales the table has not: {sorted(set(self.about) - set(self.sizes))}")

    def __getitem__(self, name: str):
        return self.sizes[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.sizes)

    def __len__(self) -> int:
        return len(self.sizes)

    def pick(self, name, option: str = "--scale"):
        """The sizes of the scale ``name``; ValueError naming ``option`` and the allowed names."""
        return self.sizes[check_choice(option, name, tuple(self.sizes))]

    def listing(self) -> str:
        """The names, each with its words: ``paper: section 3's protocol; quick: a smoke test``."""
        return "; ".join(f"{name}: {self.about[name]}" if name in self.about else name for name in self)

    def to_dict(self, name: str) -> dict:
        """The sizes of ``name`` as MANIFEST.json records them (``to_dict``)."""
        return to_dict(self[name])


def _short(value) -> str:
    """One size in a few characters: a run of consecutive integers as ``a..b``, a mapping with
    a ``name`` by its name, any other mapping as ``(key=value ...)``."""
    if isinstance(value, dict):
        if "name" in value:
            return str(value["name"])
        return "(" + " ".join(f"{k}={_short(v)}" for k, v in value.items()) + ")"
    if isinstance(value, list):
        ints = all(isinstance(v, int) and not isinstance(v, bool) for v in value)
        if ints and len(value) > 2 and value == list(range(value[0], value[0] + len(value))):
            return f"{value[0]}..{value[-1]}"
        return "(" + ",".join(_short(v) for v in value) + ")"
    return f"{value:g}" if isinstance(value, float) else str(value)


def describe(record) -> str:
    """Every size of ``record`` but its name, in field order: ``trials=10 resets=200 ...``."""
    sizes = to_dict(record)
    return " ".join(f"{f.name}={_short(sizes[f.name])}" for f in fields(record) if f.name != "name")


def lines(tables: Mapping[str, ScaleTable]) -> list[str]:
    """One line per command and scale: ``reproduce  paper  trials=10 resets=200 ...``."""
    width = max(map(len, tables))
    return [f"{command:<{width}}  {name:<6}  {describe(record)}"
            for command, table in tables.items() for name, record in table.items()]


def markdown(tables: Mapping[str, ScaleTable]) -> str:
    """docs/scales.md: every command's table, one row per scale (``python -m sandbox scales
    --markdown`` writes it; a test checks the page against the code)."""
    rows = [f"| `{command}` | `{name}` | {table.about.get(name, '')} | {describe(record)} |"
            for command, table in tables.items() for name, record in table.items()]
    return "\n".join([
        "# Scales", "",
        "How big each command runs at each `--scale` (the notebooks read the `export` rows",
        "through `SANDBOX_SCALE`). `paper` is the full scale, the paper's section 3 or a study's",
        "registered sizes (the claims' full scale is `medium`, the protocols' sizes); `quick` is a",
        "smoke test. Sizes are steps of 0.02 s, episodes (resets), trials and seeds, as each",
        "command's size record names them (`sandbox/scales.py`: one table type, one lookup, one",
        "listing). Generated by `python -m sandbox scales --markdown > docs/scales.md`;",
        "`tests/test_scales.py` checks this page against the code.", "",
        "| command | scale | what it is | sizes |", "|---|---|---|---|", *rows, ""])
