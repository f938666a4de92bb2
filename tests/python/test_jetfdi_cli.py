"""The jetfdi command."""

from __future__ import annotations

import json

import pytest
from jetfdi.cli import COMMANDS, build_parser, main


def test_design_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["design"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["bpr"] == 5.0


def test_signatures_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["signatures", "--phase", "takeoff", "--severity", "2", "--n", "5"]) == 0
    sig = json.loads(capsys.readouterr().out)
    assert set(sig) == {
        "LC_eff",
        "LC_flow",
        "HC_eff",
        "HC_flow",
        "HT_eff",
        "HT_flow",
        "LT_eff",
        "LT_flow",
    }


def test_bad_severity_is_an_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["signatures", "--phase", "takeoff", "--severity", "40"]) == 1
    assert "--severity 40: percent in (0, 10]" in capsys.readouterr().err


def test_version() -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0


def test_help_of_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    # from COMMANDS, so a new command is covered without touching this test
    parser = build_parser()
    with pytest.raises(SystemExit) as exc:
        parser.parse_args(["--help"])
    assert exc.value.code == 0
    top = capsys.readouterr().out
    for name, _, run in COMMANDS:
        assert name in top
        with pytest.raises(SystemExit) as exc:
            parser.parse_args([name, "--help"])
        assert exc.value.code == 0, name
        out = capsys.readouterr().out
        assert out.startswith(f"usage: jetfdi {name}"), name
        assert run.__doc__ and run.__doc__.split()[0] in out, name  # the command says what it does
