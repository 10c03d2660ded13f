"""Scenario files: every example runs (shortened), errors name the key."""

from __future__ import annotations

from pathlib import Path

import pytest

from pendulab.errors import ScenarioError
from pendulab.sim.scenario import load_scenario

EXAMPLES = sorted((Path(__file__).parents[2] / "examples").glob("*.toml"))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_every_example_runs_from_the_cli(path, tmp_path, capsys):
    from pendulab.cli import main

    rc = main(["simulate", str(path), "--set", "run.duration=0.3", "--out", str(tmp_path), "--json"])
    assert rc == 0
    assert (tmp_path / f"{load_scenario(path).name}.parquet").exists()


def test_reaction_wheel_swings_up_and_holds():
    r = load_scenario(Path(__file__).parents[2] / "examples/reaction-wheel-swingup.toml").simulate()
    assert r.metrics["caught_at"] is not None
    assert r.metrics["fell_at"] is None
    assert r.metrics["max_abs_angle"] > 3.0  # it really started at the bottom
    last = r.t > r.t[-1] - 3.0
    from pendulab._jit import wrap

    assert max(abs(wrap(a)) for a in r.x[last, 0]) < 0.05  # held upright for the last 3 s


def test_vertical_chassis_firmware_falls_and_fixed_balances():
    root = Path(__file__).parents[2] / "examples"
    bad = load_scenario(root / "seeds/002-as-printed.toml").simulate()
    good = load_scenario(root / "vertical-chassis-fixed.toml").simulate()
    assert bad.metrics["fell_at"] is not None
    assert good.metrics["fell_at"] is None


def _write(tmp_path, text):
    p = tmp_path / "s.toml"
    p.write_text(text)
    return p


BASE = """
[plant]
kind = "cartpole"
[controller]
type = "lqr"
Q = [1, 0, 10, 0]
[run]
duration = 0.1
"""


@pytest.mark.parametrize(
    ("patch", "msg"),
    [
        (["controller.Q=[1, 0, 10]"], r"controller.Q: expected 4 values for 4 states, got 3"),
        (["controller.R=-1"], r"controller.R: must be > 0"),
        (["controller.Q=[1, 0, -10, 0]"], r"controller.Q: must be positive semi-definite"),
        (["controller.type='lqrr'"], r"controller.type: unknown 'lqrr'"),
        (["plant.kind='cartpol'"], r"did you mean 'cartpole'"),
        (["plant.params.mm=1"], r"did you mean 'm'"),
        (["run.dt=-1"], r"run.dt must be > 0"),
        (["run.durration=1"], r"run.durration: unknown key; did you mean 'duration'"),
        (["initial.thetaa=1"], r"initial.thetaa: unknown key"),
        (["actuator.u_max='ten'"], r"actuator.u_max must be >= 0"),
    ],
)
def test_errors_name_the_key(tmp_path, patch, msg):
    with pytest.raises(ScenarioError, match=msg):
        load_scenario(_write(tmp_path, BASE), patch)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(ScenarioError, match="not found"):
        load_scenario(tmp_path / "nope.toml")
    with pytest.raises(ScenarioError, match="invalid TOML"):
        load_scenario(_write(tmp_path, "[plant\nkind="))


def test_cli_error_is_one_line(tmp_path, capsys):
    from pendulab.cli import main

    rc = main(["simulate", str(_write(tmp_path, BASE)), "--set", "controller.Q=[1,2]"])
    err = capsys.readouterr().err
    assert rc == 2 and "controller.Q" in err and len(err.strip().splitlines()) == 1


def test_simulate_text_output_for_runs_that_do_not_settle_or_fall(capsys):
    """Text output (not only --json) for every kind of outcome: a run that never settles shows
    'not settled', a fall is named, and the verdict line says which criterion failed."""
    from pendulab.cli import main

    root = Path(__file__).parents[2] / "examples"
    for f, expect in (("seeds/002-as-printed.toml", "FELL OVER"),
                      ("seeds/002-pid-corrected.toml", "drifts"),
                      ("furuta-lqr.toml", "verdict: holds")):
        assert main(["simulate", str(root / f)]) == 0
        out = capsys.readouterr().out
        assert expect in out and "settling_time" in out
    # furuta-lqr's band (2 % of its 0.1 rad peak) is finer than its encoder: it never settles in it
    assert "not settled" in out
