"""The serve / history / bridge subcommands: lazy imports, argument handling, errors."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from pendulab.errors import ParameterError, PendulabError


def _parser():
    from pendulab.commands import bridge, history, serve

    p = argparse.ArgumentParser(prog="pendulab")
    sub = p.add_subparsers()
    for m in (serve, history, bridge):
        m.register(sub)
    return p


def test_command_modules_import_nothing_heavy():
    code = ("import sys, pendulab.commands.serve, pendulab.commands.history, pendulab.commands.bridge;"
            "print([m for m in ('numpy', 'scipy', 'pymodbus', 'aiohttp', 'serial', 'pandas') "
            "if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("cmd", ["serve", "history", "bridge"])
def test_help_has_an_example(cmd, capsys):
    with pytest.raises(SystemExit):
        _parser().parse_args([cmd, "--help"])
    assert f"pendulab {cmd}" in capsys.readouterr().out


def _build(argv):
    from pendulab.commands.serve import options
    from pendulab.live.server import build_server

    return build_server(options(_parser().parse_args(argv)))


def test_serve_refuses_remote_binding_without_allow_remote():
    with pytest.raises(ParameterError, match="allow_remote"):
        _build(["serve", "--modbus", "0.0.0.0:5020", "--http", "off"])


@pytest.mark.parametrize("token, match", [("", "empty"), ("short", "at least 16")])
def test_serve_refuses_empty_and_short_tokens(token, match):
    with pytest.raises(ParameterError, match=match):
        _build(["serve", "--http", "0.0.0.0:0", "--modbus", "off", "--allow-remote", "--token", token])


def test_library_takes_typed_options_not_a_namespace():
    """No import cycle: live.server imports nothing of commands at import time."""
    code = ("import sys, pendulab.live.server;"
            "print('pendulab.commands.serve' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_serve_help_names_existing_examples(capsys):
    from pathlib import Path

    with pytest.raises(SystemExit):
        _parser().parse_args(["serve", "--help"])
    text = capsys.readouterr().out
    root = Path(__file__).resolve().parents[2]
    for word in text.split():
        if word.startswith("examples/") and word.endswith(".toml"):
            assert (root / word).is_file(), word


@pytest.mark.parametrize("addr, want", [
    ("127.0.0.1:5020", ("127.0.0.1", 5020)), (":1502", ("127.0.0.1", 1502)),
    ("[::1]:8050", ("::1", 8050)), ("off", None), ("localhost", ("localhost", 5020)),
])
def test_parse_address(addr, want):
    from pendulab.live.server import parse_address

    assert parse_address(addr, 5020, what="modbus") == want


def test_bad_port_and_missing_scenario_are_pendulab_errors(tmp_path):
    from pendulab.live.server import parse_address

    with pytest.raises(ParameterError, match="port"):
        parse_address("127.0.0.1:99999", 5020, what="modbus")
    with pytest.raises(PendulabError, match="not found"):
        _build(["serve", str(tmp_path / "nope.toml")])


def test_history_on_a_missing_file_is_a_pendulab_error(tmp_path):
    args = _parser().parse_args(["history", str(tmp_path / "missing.sqlite")])
    with pytest.raises(PendulabError, match="not found"):
        args.run(args)


def test_serve_registers_json(capsys, tmp_path):
    import json

    from .conftest import SCENARIO_TOML

    f = tmp_path / "rw.toml"
    f.write_text(SCENARIO_TOML)
    args = _parser().parse_args(["serve", str(f), "--registers", "--json"])
    assert args.run(args) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert rows["K0"]["address"] == 200 and rows["K0"]["doc"] == "theta"
    assert rows["angle_deg"]["access"] == "R" and rows["swing_gain"]["access"] == "RW"


def test_serve_registers_001_map(capsys, tmp_path):
    import json

    from .conftest import SCENARIO_TOML

    f = tmp_path / "rw.toml"
    f.write_text(SCENARIO_TOML)
    args = _parser().parse_args(["serve", str(f), "--registers", "--register-map", "001", "--json"])
    assert args.run(args) == 0
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)}
    assert [rows[n]["address"] for n in ("swing_gain", "K0", "K1", "K2")] == [100, 200, 201, 202]
    assert [rows[n]["address"] for n in ("angle_deg", "wheel_rpm", "pendulum_rpm", "u_stab", "u_swing")] \
        == [300, 301, 302, 303, 304]
    assert all(rows[n]["type"] == "i16" for n in ("K0", "angle_deg", "u_swing"))
    args = _parser().parse_args(["serve", str(f), "--registers", "--register-map", "001"])
    assert args.run(args) == 0
    text = capsys.readouterr().out
    assert "two's complement" in text and "float map" in text and "heartbeat" in text


def test_banner_brackets_ipv6_addresses():
    from pendulab.live.server import Endpoints

    lines = Endpoints(modbus=("::1", 5041), http=("::1", 8050), rtu="/dev/ttyUSB0 19200 baud 8E1").lines()
    assert lines[0] == "modbus tcp://[::1]:5041" and "http://[::1]:8050/" in lines[2]
    assert lines[1] == "modbus rtu /dev/ttyUSB0 19200 baud 8E1"
