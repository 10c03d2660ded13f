"""The one CSV reader and its checks (pendulab.records): every message names the real cause."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from pendulab.records import (
    ACCEL_LSB_PER_G,
    GYRO_LSB_PER_DPS,
    DataError,
    DataWarning,
    accel_to_g,
    angle_to_upright,
    check_clipping,
    check_time,
    gyro_to_rad_s,
    read_csv,
    seconds,
)


def _write(tmp_path, text, name="d.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_the_estimators_import_path_is_the_same_code():
    import pendulab.identify._data as old
    import pendulab.records as new

    assert old.as_1d is new.as_1d and old.DataError is new.DataError and old.read_csv is new.read_csv


def test_empty_cell_is_a_missing_value_not_a_dropped_column(tmp_path):
    p = _write(tmp_path, "# logged by the rig\nt,theta\n0,1.0\n\n0.1,\n0.2,1.2\n0.3,1.3\n")
    d = read_csv(p)
    assert set(d.columns) == {"t", "theta"}
    with pytest.raises(DataError, match=r"column 'theta' is empty or NaN at line 5 \(1 such rows\); "
                                        r"pass nan='drop' or nan='interpolate'"):
        d.get("theta")
    sig = read_csv(p, nan="interpolate").signals(("t", "theta"), time="t")
    assert sig["theta"][1] == pytest.approx(1.1)
    with pytest.warns(DataWarning, match="dropped 1 rows"):
        sig = read_csv(p, nan="drop").signals(("t", "theta"))
    assert sig["t"].tolist() == [0, 0.2, 0.3]


def test_interpolation_refuses_the_record_edges(tmp_path):
    p = _write(tmp_path, "t,theta\n0,\n1,2\n2,3\n")
    with pytest.raises(DataError, match="line 2, the record's edge"):
        read_csv(p, nan="interpolate").get("theta")


def test_text_in_a_numeric_column_names_its_line(tmp_path):
    p = _write(tmp_path, "t,theta,label\n0,1,a\n1,oops,b\n2,3,c\n")
    d = read_csv(p)
    assert d.text_columns == ("label",)
    with pytest.raises(DataError, match="column 'theta', line 3: 'oops' is not a number"):
        d.get("theta")
    with pytest.raises(DataError, match="column 'label' for 'theta' holds no numbers"):
        d.get("theta", {"theta": "label"})


def test_bad_files(tmp_path):
    with pytest.raises(DataError, match="no such file"):
        read_csv(tmp_path / "nope.csv")
    with pytest.raises(DataError, match="header row and at least one data row"):
        read_csv(_write(tmp_path, "t,theta\n"))
    with pytest.raises(DataError, match="Expected 2 fields in line 3, saw 3"):
        read_csv(_write(tmp_path, "t,theta\n0,1\n1,2,3\n"))


def test_missing_column_suggests_the_likely_one(tmp_path):
    d = read_csv(_write(tmp_path, "time_us,encoder_counts\n0,1\n1,2\n"))
    with pytest.raises(DataError, match=r"missing column for 't'.*did you mean 'time_us' \(map it with "
                                        r"t=time_us\)\? \(valid: time_us, encoder_counts\)"):
        d.get("t")
    with pytest.raises(DataError, match="did you mean 'encoder_counts'"):
        d.get("theta")


@pytest.mark.parametrize("raw,unit,guess", [(1.0, "s", "ms"), (1000.0, "s", "us"), (1000.0, "ms", "us")])
def test_time_unit_mistakes(raw, unit, guess):
    t = raw * np.arange(100)
    with pytest.raises(DataError, match=f"time looks like .*; pass time_unit='{guess}'"):
        seconds(t, unit)
    assert seconds(t * 0 + np.arange(100) * 1e-3 / {"s": 1, "ms": 1e-3, "us": 1e-6}[unit], unit)[1] == (
        pytest.approx(1e-3))
    with pytest.raises(DataError, match="looks like seconds already; pass time_unit='s'"):
        seconds(np.arange(100) * 1e-3, "us")


def test_jitter_is_tolerated_gaps_follow_the_policy(rng):
    t = np.arange(1000) * 1e-3 + 5e-5 * rng.standard_normal(1000)
    tt, _ = check_time(t, np.zeros(1000), uneven="error")  # 5 % jitter: not a gap
    assert tt is not None
    tg = np.delete(t, [100, 101, 500])
    with pytest.raises(DataError, match="unevenly spaced: 2 steps .* pass uneven='resample'"):
        check_time(tg, np.zeros(tg.size), uneven="error")
    kept, _ = check_time(tg, np.zeros(tg.size), uneven="keep")
    assert np.array_equal(kept, tg)
    with pytest.warns(DataWarning, match="resampled linearly"):
        tu, (yu,) = check_time(tg, np.sin(tg), uneven="resample")
    assert np.allclose(np.diff(tu), np.median(np.diff(tg)))
    assert np.allclose(yu, np.sin(tu), atol=1e-5)


def test_clipping_warning_only_for_real_clipping(rng):
    t = np.arange(0, 10, 1e-3)
    th = math.pi + 1.6 * np.exp(-0.05 * t) * np.cos(6.5 * t)
    q = 2 * math.pi / 4096
    enc = np.round((th + 3e-4 * rng.standard_normal(t.size)) / q) * q  # encoder: steps at the peaks
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_clipping(enc, "theta") is False
    with pytest.warns(DataWarning, match="saturated or clipped"):
        assert check_clipping(np.minimum(enc, math.pi + 1.3), "theta") is True


def test_angle_conversions_agree():
    th = math.pi + 1.5 * np.sin(np.linspace(0, 30, 3000))  # toolkit convention
    down_deg = np.rad2deg(th - math.pi)
    wrapped_deg = (np.rad2deg(th) + 180) % 360 - 180  # upright reference, wrapped at ±180°: hangs at the seam
    assert np.allclose(angle_to_upright(down_deg, unit="deg", reference="down"), th)
    with pytest.warns(DataWarning, match="was wrapped: unwrapped"):
        got = angle_to_upright(wrapped_deg, unit="deg")
    assert np.allclose(got, th)
    with pytest.raises(DataError, match="looks like degrees; pass angle_unit='deg'"):
        angle_to_upright(down_deg, unit="rad")


def test_mpu6050_presets_and_unit_mistakes(rng):
    rate = 2.0 * np.sin(np.linspace(0, 20, 500))  # rad/s
    dps = np.rad2deg(rate)
    for fs, lsb in GYRO_LSB_PER_DPS.items():
        counts = np.round(dps * lsb)
        got = gyro_to_rad_s(counts, unit="counts", full_scale=fs)
        assert np.allclose(got, rate, atol=np.radians(0.5 / lsb))
    assert np.allclose(gyro_to_rad_s(dps, unit="deg/s"), rate)
    with pytest.raises(DataError, match="looks like raw counts; pass gyro_unit='counts'"):
        gyro_to_rad_s(np.round(dps * 131), unit="rad/s")
    with pytest.raises(DataError, match="looks like degrees per second; pass gyro_unit='deg/s'"):
        gyro_to_rad_s(dps * 5, unit="rad/s")
    g = np.column_stack([0.1 * np.ones(10), np.sin(0.3) * np.ones(10), np.cos(0.3) * np.ones(10)])
    for fs, lsb in ACCEL_LSB_PER_G.items():
        ax, ay, az = accel_to_g(*(np.round(g * lsb).T), unit="counts", full_scale=fs)
        assert np.allclose(ay, g[:, 1], atol=1 / lsb)
    assert np.allclose(accel_to_g(*(g * 9.80665).T, unit="m/s2")[2], g[:, 2])
    with pytest.raises(DataError, match="pass accel_unit='counts' with accel_range=2"):
        accel_to_g(*(np.round(g * 16384).T), unit="g")
    with pytest.raises(DataError, match="pass accel_unit='m/s2'"):
        accel_to_g(*(g * 9.81).T, unit="g")
    with pytest.warns(DataWarning, match="taken as MPU-6050 counts at ±4 g"):
        assert np.allclose(accel_to_g(*(np.round(g * 8192).T))[1], g[:, 1], atol=1e-3)
