"""Idle work (prr3.explore.idle) and the map view's preparation of the maps a user may ask for next."""
from __future__ import annotations

import asyncio

import pytest

import prr3.analysis.boundary as boundary
import prr3.explore.explorer as explorer
from prr3.explore.idle import IdleWork
from prr3.explore.widgets import IDLE, MapExplorer


async def _until_idle(work: IdleWork, timeout: float = 120.0):
    """Wait until ``work`` has nothing left (no task ran for a while)."""
    loop = asyncio.get_running_loop()
    end, last, quiet_since = loop.time() + timeout, -1, loop.time()
    while loop.time() < end:
        await asyncio.sleep(0.05)
        if work.done != last:
            last, quiet_since = work.done, loop.time()
        elif loop.time() - quiet_since > 0.5:
            return
    raise AssertionError("idle work did not finish")


def test_idle_work_needs_a_running_loop():
    ran = []
    assert IdleWork().replace([lambda: ran.append(1)]) is False
    assert ran == []


def test_idle_tasks_run_in_order_between_messages_and_replace_drops_the_rest():
    ran = []

    async def main():
        work = IdleWork(delay=0.0, pause=0.01)
        assert work.replace(lambda k=k: ran.append(("old", k)) for k in range(100))
        await asyncio.sleep(0.035)  # a few tasks, then a "message" arrives and takes over
        assert 0 < len(ran) < 100
        n_old = len(ran)
        work.replace(lambda k=k: ran.append(("new", k)) for k in range(3))
        await _until_idle(work)
        return n_old

    n_old = asyncio.run(main())
    assert ran[:n_old] == [("old", k) for k in range(n_old)]
    assert ran[n_old:] == [("new", k) for k in range(3)]


def test_next_maps_likeliest_first(design):
    v = MapExplorer(design, mode=3)
    first = list(v.next_maps())
    R, r, step = design.R, design.r, v.controls["R"].step
    modes = [m for d, m in first if d == v._design_of(v.values())[0]]
    assert modes == [2, 4, 1, 5, 6, 7, 8]  # nearest first, the lower one of a tie first
    assert [m for _, m in first[:2]] == [2, 4] and {d.R for d, _ in first[2:4]} == {R + step, R - step}
    v.set(r=r + step)  # the last design change: r one step up
    nxt = list(v.next_maps())
    assert nxt[0][0].r == r + 2 * step and nxt[0][1] == 3
    stepped = {(d.R, d.r, d.l) for d, m in nxt[3:8]}
    assert (R + step, r + step, design.l) in stepped and (R - step, r + step, design.l) in stepped
    assert (R, r, design.l) in stepped  # r one step back
    assert len(nxt) == 1 + 7 + 5


def test_a_prepared_map_is_drawn_without_computing(design, monkeypatch):
    """In an event loop, the view prepares the next maps while idle; drawing one computes nothing."""
    explorer._CACHE.clear()
    calls = {"grid": 0, "boundary": 0}
    real_best, real_curves = explorer.best_over_theta, boundary.boundary_curves

    def best(d, x, y, **kw):
        calls["grid"] += getattr(x, "size", 1) > 1
        return real_best(d, x, y, **kw)

    def curves(*a, **kw):
        calls["boundary"] += 1
        return real_curves(*a, **kw)

    monkeypatch.setattr(explorer, "best_over_theta", best)
    monkeypatch.setattr(boundary, "boundary_curves", curves)

    async def main():
        v = MapExplorer(design, mode=1)
        v.set(R=design.R + v.controls["R"].step)
        await _until_idle(IDLE)
        assert IDLE.done == 2 * len(list(v.next_maps()))  # the loci, then the boundary
        before = dict(calls)
        v.set(R=design.R + 2 * v.controls["R"].step)  # the continued step
        v.set(R=design.R + v.controls["R"].step)  # back: drawn before
        v.set(mode=2)  # another mode of that design
        v.set(mode=1, r=design.r - v.controls["r"].step)  # another slider's step
        return before, v

    before, v = asyncio.run(main())
    assert calls == before, "a prepared map was computed again"
    assert v.report.note is None and v.report.reachable
    v.set(R=design.R + 7 * v.controls["R"].step)  # a jump: computed now (and the counters see it)
    assert calls["grid"] == before["grid"] + 1 and calls["boundary"] == before["boundary"] + 1


@pytest.mark.parametrize("arch", ["3-RPR", "3-RRR"])
def test_next_maps_of_other_architectures_are_valid_designs(arch):
    import prr3
    d = prr3.architecture(arch).design()
    v = MapExplorer(d)
    maps = list(v.next_maps())
    assert len({m for _, m in maps}) == len(d.architecture.modes)
    assert all(type(x) is type(d) for x, _ in maps)
