"""One scale table (issue 27): every command's --scale is a ``scales.ScaleTable`` with one
lookup, one listing and one ``to_dict``; ``python -m sandbox scales`` and docs/scales.md list
them all; a bad name is one line naming --scale and the allowed names, exit code 2."""

import json
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from sandbox.cli import main
from sandbox.manifest import configuration, read
from sandbox.parser import SCALED, build_parser, scale_table, scale_tables
from sandbox.scales import RANKS, ScaleTable, describe, lines, markdown, to_dict

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class _Inner:
    alpha: float = 0.1


@dataclass(frozen=True)
class _Sizes:
    name: str
    seeds: tuple = (0, 1, 2, 3)
    inner: _Inner = field(default_factory=_Inner)


@dataclass
class _Loose:
    name: str


TABLE = ScaleTable({"paper": _Sizes("paper"), "quick": _Sizes("quick", (5, 9))},
                   about={"paper": "the paper's sizes", "quick": "a smoke test"})


def test_pick_returns_the_record_and_refuses_other_names_in_one_line():
    assert TABLE.pick("quick") == _Sizes("quick", (5, 9))
    for bad in ("full", "Paper", "", None):
        with pytest.raises(ValueError) as error:
            TABLE.pick(bad)
        assert str(error.value) == f"--scale must be one of paper, quick, got {bad!r}"
    with pytest.raises(ValueError, match="^SANDBOX_SCALE must be one of paper, quick, got 'huge'$"):
        TABLE.pick("huge", "SANDBOX_SCALE")


def test_a_table_is_read_only_and_checks_its_records():
    assert list(TABLE) == ["paper", "quick"] and len(TABLE) == 2 and TABLE["paper"].name == "paper"
    with pytest.raises(TypeError):
        TABLE.sizes["medium"] = _Sizes("medium")
    with pytest.raises(ValueError, match="scale's name must be one of quick, medium, paper, got 'full'"):
        ScaleTable({"full": _Sizes("full")})
    with pytest.raises(TypeError, match="frozen dataclass"):
        ScaleTable({"paper": _Loose("paper")})
    with pytest.raises(ValueError, match="named 'quick'"):
        ScaleTable({"paper": _Sizes("quick")})
    with pytest.raises(ValueError, match="about names scales"):
        ScaleTable({"paper": _Sizes("paper")}, about={"quick": "x"})


def test_listing_to_dict_and_description():
    assert TABLE.listing() == "paper: the paper's sizes; quick: a smoke test"
    assert ScaleTable({"quick": _Sizes("quick")}).listing() == "quick"
    assert TABLE.to_dict("paper") == {"inner": {"alpha": 0.1}, "name": "paper", "seeds": [0, 1, 2, 3]}
    assert list(to_dict(_Sizes("paper"))) == ["inner", "name", "seeds"]  # keys sorted, as MANIFEST
    assert describe(TABLE["paper"]) == "seeds=0..3 inner=(alpha=0.1)"
    assert describe(TABLE["quick"]) == "seeds=(5,9) inner=(alpha=0.1)"
    assert lines({"x": TABLE}) == ["x  paper   seeds=0..3 inner=(alpha=0.1)",
                                   "x  quick   seeds=(5,9) inner=(alpha=0.1)"]


def test_every_command_has_one_table_and_the_registry_names_them_all():
    tables = scale_tables()
    assert tuple(tables) == SCALED
    assert all(isinstance(t, ScaleTable) for t in tables.values())
    assert all(set(t) <= set(RANKS) for t in tables.values())
    # the claims command's --scale reads protocol 1's names; protocols 2 and 3 share them
    assert list(tables["claims"]) == list(tables["claims --protocol 2"]) == list(tables["claims --protocol 3"])
    parser_scales = {}
    for name, sub in build_parser()._subparsers._group_actions[0].choices.items():
        for action in sub._actions:
            if action.dest == "scale":
                parser_scales[name] = (action.scale_table, action.default, action.choices)
    assert set(parser_scales) == {c.split()[0] for c in SCALED}
    for command, (table, default, choices) in parser_scales.items():
        assert table == command and default in scale_table(table) and choices is None
    with pytest.raises(ValueError, match="command must be one of"):
        scale_table("bench")


def test_the_committed_manifests_record_what_the_tables_say():
    """MANIFEST.json of figures/ (and figures/data/) stays byte-identical: every committed
    entry's configuration is what ``configuration`` makes of its table's record today."""
    tables = {"reproduce": "reproduce", "claims": "claims", "downstream": "downstream",
              "transfer": "transfer", "slider-grid": "slider-grid"}
    seen = set()
    for folder in (ROOT / "figures", ROOT / "figures" / "data"):
        for name, made in read(folder).items():
            if made.kind not in tables or made.config is None:
                continue
            table = scale_table(tables[made.kind])
            scale = made.config["scale"]
            assert made.config["sizes"] == table.to_dict(scale), name
            assert made.config == configuration(made.config["setting"], scale, table[scale]), name
            seen.add(made.kind)
    assert seen == set(tables)


def test_the_doc_page_is_the_code():
    page = (ROOT / "docs" / "scales.md").read_text(encoding="utf-8")
    assert page == markdown(scale_tables()) + "\n", (
        "docs/scales.md is stale: python -m sandbox scales --markdown > docs/scales.md")


def test_the_scales_command_prints_one_line_per_command_and_scale(capsys):
    assert main(["scales"]) == 0
    out = capsys.readouterr().out.splitlines()
    tables = scale_tables()
    assert len(out) == sum(len(t) for t in tables.values())
    assert out[0].split()[:2] == ["reproduce", "paper"] and "resets=200" in out[0]
    assert main(["scales", "--markdown"]) == 0
    assert capsys.readouterr().out == markdown(tables) + "\n"


@pytest.mark.parametrize("command", sorted({c.split()[0] for c in SCALED}))
def test_help_lists_the_command_s_table(capsys, command):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    shown = " ".join(capsys.readouterr().out.split())
    assert " ".join(scale_table(command).listing().split()) in shown


@pytest.mark.parametrize("command", [*SCALED, "transfer --deep"])
@pytest.mark.parametrize("bad", ["nope", "full"])
def test_a_bad_scale_is_one_line_exit_2_and_creates_nothing(tmp_path, capsys, command, bad):
    words = command.split()
    out = tmp_path / "out"
    assert main([*words, "--scale", bad, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    names = ", ".join(scale_table(command.replace(" --deep", "")))
    assert err == f"sandbox {words[0]}: error: --scale must be one of {names}, got '{bad}'"
    assert not out.exists()
