"""The sweep's table: peaks and the finite check against their per-signal definitions, the written CSV and
Parquet against the returned table, variants of equal values, a store read back equal to the run."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

from bondbench.compare import sweep_run
from bondbench.compare.sweep_table import Block, columns, gather, peaks, store, table
from bondbench.mjcf.errors import SimulationError
from bondbench.mjcf.results import RunStats, SimResult

BASE = "quarter_car_bump_30kmh"
SHORT = '\n[[sweep.vary]]\nscenario = "duration"\nvalues = [0.3]\n'


def _result(signals: dict[str, np.ndarray]) -> SimResult:
    t = np.arange(len(next(iter(signals.values())))) * 0.01
    return SimResult("reduced", t, {"t": t, **signals}, RunStats(0.0, 0, 0, "rk4", 0.01))


def test_peaks_are_the_first_sample_of_largest_magnitude_bit_for_bit():
    rng = np.random.default_rng(3)
    signals = {
        "mixed": rng.normal(size=200),
        "negative": -np.abs(rng.normal(size=200)) - 1.0,
        "tie": np.array([0.0, -2.0, 1.0, 2.0, -2.0]).repeat(40),  # -2 comes before +2: the peak is -2
        "tie_later": np.array([0.0, 2.0, 1.0, -2.0, 2.0]).repeat(40),  # +2 first
        "zeros": np.array([-0.0, 0.0] * 100),  # the first zero, its sign kept
        "flat": np.full(200, 3.5),
    }
    result = _result(signals)
    names = list(signals)[::-1]  # the rows' order, not the result's
    got = peaks(result, names, "test")
    expect = np.array([float(v[np.abs(v).argmax()]) for v in (signals[n] for n in names)])
    assert got.tobytes() == expect.tobytes()  # equal bit for bit, signs of zero included
    assert got[names.index("tie")] == -2.0 and got[names.index("tie_later")] == 2.0
    assert math.copysign(1.0, got[names.index("zeros")]) == -1.0


def test_a_signal_that_is_not_finite_raises_the_finite_checks_error():
    values = np.linspace(0.0, 1.0, 50)
    values[17] = np.nan
    result = _result({"ok": np.ones(50), "bad": values})
    with pytest.raises(SimulationError, match=r"who: reduced signal 'bad' is nan at t = 0\.17 s"):
        peaks(result, ["ok", "bad"], "who")


def test_blocks_give_typed_columns_in_order_missing_values_empty():
    names = columns(["speed_kmh"], ("reduced",))
    ok = Block(2, {"variant": 0, "key": "k0", "speed_kmh": 20.0, "status": "ok", "reason": "", "passed": None},
               {"signal": ["a", "b"], "peak_reduced": np.array([1.5, -2.0])})  # fmt: skip
    failed = Block(1, {"variant": 1, "key": "k1", "speed_kmh": 30.0, "status": "failed", "reason": "why", "signal": ""})
    rows = table([ok, failed], names)
    assert rows.column_names == ["variant", "key", "speed_kmh", "status", "reason", "signal", "peak_reduced", "passed"]
    assert rows.column("variant").to_pylist() == [0, 0, 1] and rows.column("signal").to_pylist() == ["a", "b", ""]
    assert rows.column("peak_reduced").to_pylist() == [1.5, -2.0, None]
    assert rows.schema.field("passed").type == pa.bool_() and rows.column("passed").null_count == 3


def test_gather_orders_by_variant_reads_the_store_and_repeats_shared_keys(tmp_path):
    names = columns([], ("reduced",))

    def block(index: int, key: str) -> Block:
        return Block(
            2, {"variant": index, "key": key, "status": "ok"}, {"signal": ["a", "b"], "peak_reduced": [index, -index]}
        )

    first, second = table([block(0, "k0"), block(1, "k1")], names), table([block(2, "k2")], names)
    assert store(tmp_path, first) == 2
    # k2 from this run, k0 and k1 from the store; k1 asked twice (variants 3 and 1 of equal values)
    rows = gather([second], tmp_path, [(3, "k1"), (0, "k0"), (1, "k1"), (2, "k2")], names)
    assert rows.column("variant").to_pylist() == [3, 3, 0, 0, 1, 1, 2, 2]
    assert rows.column("key").to_pylist() == ["k1", "k1", "k0", "k0", "k1", "k1", "k2", "k2"]
    assert rows.column("signal").to_pylist() == ["a", "b"] * 4
    assert rows.column("peak_reduced").to_pylist() == [1, -1, 0, 0, 1, -1, 2, -2]


def test_csv_and_parquet_read_back_to_the_returned_table_and_equal_values_share_one_run(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(f'[sweep]\nbase = "{BASE}"\nmodels = "reduced"\n[[sweep.vary]]\nscenario = "speed_kmh"\n'
                    f"values = [20.0, 30.0, 20.0]\n{SHORT}")  # fmt: skip
    out = tmp_path / "out"
    got = sweep_run.run(path, out, runner="local", plots=False)
    assert got.attrs == {"ran": 2, "skipped": 1}  # variant 2 repeats variant 0: run once, rows for both
    assert sorted(set(got.variant)) == [0, 1, 2]
    one, three = (sweep_run.comparable(got[got.variant == v]).drop(columns="variant") for v in (0, 2))
    assert one.equals(three)
    parquet = pd.read_parquet(out / "results.parquet")
    assert parquet.equals(got)
    csv = pd.read_csv(out / "results.csv", keep_default_na=False, na_values=[""])
    assert list(csv.columns) == list(got.columns)
    for name in got.columns:  # every number reads back to the same double; a missing value is an empty cell
        if name in ("key", "status", "reason", "signal", "passed"):
            continue
        left, right = got[name].to_numpy(float), csv[name].to_numpy(float)
        assert np.array_equal(left, right, equal_nan=True), name
    assert (csv.signal.astype(str) == got.signal.astype(str)).all() and csv.passed.isna().all()
