"""``pendulab report`` on the command line."""

from __future__ import annotations

import argparse

from pendulab.commands import report as cmd


def _args(**kw):
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    cmd.register(sub)
    argv = ["report"]
    if "out" in kw:
        argv += ["--out", str(kw["out"])]
    if kw.get("force"):
        argv.append("--force")
    return parser.parse_args(argv)


def test_refusal_is_one_line_error(tmp_path, capsys):
    from pendulab.errors import PendulabError

    (tmp_path / "x").write_text("")
    args = _args(out=tmp_path)
    try:
        args.run(args)
    except PendulabError as exc:
        assert "\n" not in str(exc)
        assert "non-empty directory" in str(exc)  # the library speaks of the directory...
    else:  # pragma: no cover
        raise AssertionError("expected a refusal")
    from pendulab.cli import main  # ... and the command line of its flag, in one line

    assert main(["report", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "use --force" in err[0]


def test_help_has_an_example():
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    cmd.register(sub)
    assert "pendulab report --out" in sub.choices["report"].format_help()


def test_json_summary_and_written_file(tmp_path, monkeypatch, capsys):
    """The command writes what make_report returns and prints its summary as JSON."""
    import json

    import pendulab.report as report
    from pendulab.report import Chapter, Report

    ch = Chapter("000", "two-wheeled/drone", "Seed 000: x", "<section></section>", 3, 2, 1, 0.0)
    monkeypatch.setattr(report, "make_report", lambda: Report("<!DOCTYPE html>stub", [ch], 0.5))
    args = _args(out=tmp_path / "out")
    args.json = True
    assert args.run(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["path"] == str(tmp_path / "out" / "index.html")
    assert (out["checked"], out["agree"], out["differ"]) == (3, 2, 1)
    assert out["chapters"][0]["seed"] == "000"
    assert (tmp_path / "out" / "index.html").read_text() == "<!DOCTYPE html>stub"
