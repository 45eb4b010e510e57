"""prr3.explore.voilaserver: the app's prepared kernel is used only once its refill has begun."""
import pytest

from prr3.explore import voilaserver
from prr3.explore.app import voila_command


class _Pool:
    """The part of Voila's pooling kernel manager that ready_pool relies on."""

    fill_delay = 60.0

    def __init__(self):
        self._pools = {}
        self.fill_if_needed(delay=0, notebook_name="nb")  # as Voila's __init__ fills the pool

    def fill_if_needed(self, delay=None, notebook_name=None, **kwargs):
        pool = self._pools.setdefault(notebook_name, [])
        while len(pool) < 1:
            pool.append(object())

    def get_pool_size(self, notebook_name):
        return len(self._pools.get(notebook_name, []))

    def take(self, notebook_name):  # as get_rendered_notebook: pop the first, refill after fill_delay
        item = self._pools[notebook_name].pop(0)
        self.fill_if_needed(delay=None, notebook_name=notebook_name)
        return item


def test_pool_counts_a_kernel_only_once_its_start_has_begun(monkeypatch):
    clock = [1000.0]
    monkeypatch.setattr(voilaserver.time, "monotonic", lambda: clock[0])
    m = voilaserver.ready_pool(_Pool)()
    assert m.get_pool_size("nb") == 1  # filled at start-up, with no delay
    m.take("nb")
    assert len(m._pools["nb"]) == 1  # Voila's refill is queued ...
    assert m.get_pool_size("nb") == 0  # ... but a page now starts its own kernel instead of waiting for it
    clock[0] += _Pool.fill_delay - 1
    assert m.get_pool_size("nb") == 0
    clock[0] += 1
    assert m.get_pool_size("nb") == 1
    assert m.get_pool_size("other") == 0


def test_voila_kernel_managers_are_what_ready_pool_expects():
    factory = pytest.importorskip("voila.voila_kernel_manager").voila_kernel_manager_factory
    from jupyter_server.services.kernels.kernelmanager import AsyncMappingKernelManager

    pooled = factory(AsyncMappingKernelManager, True, 1)
    for name in ("fill_if_needed", "get_pool_size", "get_rendered_notebook"):
        assert callable(getattr(pooled, name)), name
    assert pooled.class_traits()["fill_delay"].default_value == 1  # Voila's own, which the app overrides
    plain = factory(AsyncMappingKernelManager, False, 0)
    assert voilaserver.ready_pool(plain) is plain
    assert voilaserver.ready_pool(pooled).__name__ == pooled.__name__  # its config section is unchanged


def test_app_command_runs_voila_through_voilaserver_with_one_prepared_kernel():
    cmd = voila_command("nb.ipynb", 8866)
    assert cmd[1:3] == ["-m", "prr3.explore.voilaserver"]
    assert "--preheat_kernel=True" in cmd and "--pool_size=1" in cmd
    assert f"--VoilaKernelManager.fill_delay={voilaserver.REFILL_DELAY:g}" in cmd
