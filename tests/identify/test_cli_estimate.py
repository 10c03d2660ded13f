"""``pendulab estimate`` on what an IMU logs: raw MPU-6050 counts, °/s, ms stamps (002, 003)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pendulab.cli import main


@pytest.fixture(scope="module")
def imu_log(tmp_path_factory):
    """The simulated cart IMU written as 003's firmware reads the MPU-6050 registers: int16
    counts at ±250 °/s and ±2 g, time in ms."""
    from pendulab.estimation.imu import simulate_cart_imu

    rec = simulate_cart_imu(rng=np.random.default_rng(3))
    d = tmp_path_factory.mktemp("imu")
    gx = np.round(np.rad2deg(rec.gyro) * 131.0)
    acc = [np.round(a / 9.80665 * 16384.0) for a in (rec.ax, rec.ay, rec.az)]
    raw = d / "mpu_raw.csv"
    np.savetxt(raw, np.column_stack([rec.t * 1e3, gx, *acc, rec.theta]), delimiter=",",
               header="millis,gx,ax,ay,az,theta", comments="", fmt="%.6g")
    si = d / "imu_si.csv"
    np.savetxt(si, np.column_stack([rec.t, rec.gyro, rec.ax, rec.ay, rec.az, rec.theta]), delimiter=",",
               header="t,gyro,ax,ay,az,theta", comments="")
    return str(raw), str(si)


def _run(capsys, *argv):
    assert main(list(argv)) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("kind", ["complementary", "kalman"])
def test_raw_counts_go_in_as_recorded(imu_log, capsys, kind):
    raw, si = imu_log
    ref = _run(capsys, "estimate", kind, si, "--json")
    got = _run(capsys, "estimate", kind, raw, "--column", "t=millis", "--column", "gyro=gx",
               "--time-unit", "ms", "--gyro-unit", "counts", "--gyro-range", "250",
               "--accel-unit", "counts", "--accel-range", "2", "--json")
    assert got["dt"] == pytest.approx(ref["dt"], rel=1e-6)
    assert got["rms_error"] == pytest.approx(ref["rms_error"], rel=0.05, abs=2e-4)
    assert got["final_angle"] == pytest.approx(ref["final_angle"], abs=5e-3)


def test_counts_read_as_rad_s_name_the_unit(imu_log, capsys):
    raw, _ = imu_log
    rc = main(["estimate", "complementary", raw, "--column", "t=millis", "--column", "gyro=gx",
               "--time-unit", "ms", "--accel-unit", "counts"])
    err = capsys.readouterr().err
    assert rc == 2 and "pass --gyro-unit counts" in err and len(err.strip().splitlines()) == 1
    rc = main(["estimate", "complementary", raw, "--column", "t=millis", "--column", "gyro=gx",
               "--time-unit", "ms", "--gyro-unit", "counts", "--accel-unit", "g"])
    err = capsys.readouterr().err
    assert rc == 2 and "pass --accel-unit counts with --accel-range 2" in err
    d = _run(capsys, "estimate", "complementary", raw, "--column", "t=millis", "--column", "gyro=gx",
             "--time-unit", "ms", "--gyro-unit", "counts", "--json")
    assert len(d["warnings"]) == 1 and d["warnings"][0].endswith("taken as MPU-6050 counts at ±2 g")
