"""The executors share one interface (railmj.optimise.executors.Executor)."""

from __future__ import annotations

import pytest

from railmj.optimise import executors as ex


def _square(x: int) -> int:
    return x * x


@pytest.mark.parametrize(
    "cls", [ex.SerialExecutor, ex.ProcessExecutor, ex.DaskExecutor, ex.ThreadExecutor]
)
def test_every_executor_is_an_executor(cls):
    assert issubclass(cls, ex.Executor)
    assert callable(cls.map) and callable(cls.close)


def test_make_executor_returns_one_that_maps_in_order_and_closes_on_exit(monkeypatch):
    closed = []
    for kwargs in ({"workers": 1}, {"workers": 2, "threads": True}):
        with ex.make_executor(**kwargs) as e:
            assert isinstance(e, ex.Executor) and e.workers == kwargs["workers"]
            monkeypatch.setattr(e, "close", lambda: closed.append(True))
            assert e.map(_square, [3, 1, 2]) == [9, 1, 4]
    assert closed == [True, True]
