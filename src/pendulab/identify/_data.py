"""Data plumbing of the identifiers, re-exported from :mod:`pendulab.records` (the one CSV
reader and its checks); kept under this name because the estimators import from it."""

from __future__ import annotations

from ..records import (
    CsvData,
    DataError,
    DataWarning,
    as_1d,
    check_clipping,
    check_min_samples,
    check_time,
    fit_percent,
    nrmse,
    parse_column_map,
    read_csv,
)

__all__ = [
    "DataError",
    "DataWarning",
    "CsvData",
    "read_csv",
    "parse_column_map",
    "as_1d",
    "check_time",
    "check_min_samples",
    "check_clipping",
    "nrmse",
    "fit_percent",
]
