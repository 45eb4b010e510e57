"""Voilà with a kernel prepared ahead, refilled late: ``python -m prr3.explore.voilaserver NOTEBOOK [voila options]``.

``prr3 app`` runs Voilà through this module.  Voilà's pre-heated kernel (its
``--preheat_kernel`` option) runs the page's notebook before anybody asks for it,
so the first page only waits for the browser (measured on 2 cores: 3.3 to 3.7 s, against
6.6 to 9.8 s when the kernel starts at the request).  Voilà refills its pool
``fill_delay`` seconds after a page takes the kernel, and a page that arrives in
the meantime waits for the refill's delay to run out before the kernel even starts.

Two changes, made on the kernel-manager class Voilà builds (Voilà 0.5, pinned):

* the refill comes :data:`REFILL_DELAY` seconds after a page takes the kernel, not 1 s:
  on two cores a kernel starting (imports, the loci, both pictures: about 4 s of one core)
  beside the page the user has just opened slowed its first page to 5.7 s;
* a page uses the pool only once the refill has begun (its delay is over); before that it
  starts its own kernel, as Voilà does without a pool, instead of waiting out the delay.
"""
from __future__ import annotations

import time

__all__ = ["REFILL_DELAY", "pool_voila_options", "main"]

#: seconds between a page taking the prepared kernel and the next one being started
REFILL_DELAY = 60.0


def pool_voila_options() -> list:
    """Voilà's command-line options for one prepared kernel refilled after :data:`REFILL_DELAY`."""
    return ["--preheat_kernel=True", "--pool_size=1", f"--VoilaKernelManager.fill_delay={REFILL_DELAY:g}"]


def ready_pool(manager_class):
    """``manager_class`` (Voilà's pooling kernel manager) whose pool counts only refills under way."""
    if not hasattr(manager_class, "fill_if_needed"):  # no pool (preheating off): nothing to change
        return manager_class

    class ReadyPool(manager_class):
        def fill_if_needed(self, delay=None, notebook_name=None, **kwargs):
            super().fill_if_needed(delay=delay, notebook_name=notebook_name, **kwargs)
            # when each kernel of the pool begins to start (Voila's __init__ fills it before ours runs)
            begins = self.__dict__.setdefault("_begins", {}).setdefault(notebook_name, {})
            at = time.monotonic() + (self.fill_delay if delay is None else delay)
            pool = self._pools.get(notebook_name, ())
            self._begins[notebook_name] = {t: begins.get(t, at) for t in pool}

        def get_pool_size(self, notebook_name):
            now, begins = time.monotonic(), self.__dict__.get("_begins", {}).get(notebook_name, {})
            return sum(1 for t in self._pools.get(notebook_name, ()) if begins.get(t, 0.0) <= now)

    ReadyPool.__name__ = ReadyPool.__qualname__ = manager_class.__name__
    return ReadyPool


def main(argv=None) -> None:
    """Run Voilà (``argv``: its command line, default ``sys.argv[1:]``) with :func:`ready_pool`'s pool."""
    import voila.app as voila_app

    factory = voila_app.voila_kernel_manager_factory

    def pooled(*args, **kwargs):
        return ready_pool(factory(*args, **kwargs))

    voila_app.voila_kernel_manager_factory = pooled
    voila_app.main(argv)


if __name__ == "__main__":
    main()
