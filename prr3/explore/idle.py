"""Work done while the explorer waits for its user: small tasks run between the kernel's messages.

A view hands :class:`IdleWork` the tasks worth doing before the next change (e.g. the loci of the
designs one slider step away) with :meth:`IdleWork.replace`.  They run one at a time on the event
loop the call was made from, which in a Jupyter or Voilà kernel is the loop that also reads the
kernel's messages.  A message takes several turns of that loop to reach its handler (ipykernel 7
passes it from its shell-channel thread through an in-process socket), and a task due at every
turn would run at each of them: the pause between two tasks is long enough for a message that
came in to be handled first, so a user's change waits at most for the task under way.  The next
``replace`` drops what is left.  Where no event loop runs (a script, the tests calling a view's
``refresh``), nothing is scheduled and the views compute what they need when they need it.
"""
from __future__ import annotations

import asyncio
from typing import Callable, Iterable

__all__ = ["IdleWork"]


class IdleWork:
    """One queue of idle tasks, each a callable without arguments, replaced as a whole.

    Parameters
    ----------
    delay : float
        s after :meth:`replace` before the first task (the picture just drawn is sent and shown first).
    pause : float
        s between two tasks, in which the loop waits for input: the shell-channel thread (which
        needs the interpreter, held by a compiled kernel during a task) forwards a message that
        came in, and the loop hands it to its handler.
    """

    def __init__(self, delay: float = 0.05, pause: float = 0.03):
        self.delay, self.pause = float(delay), float(pause)
        self._generation = 0
        #: tasks run since the last replace (for tests and benchmarks)
        self.done = 0

    def replace(self, tasks: Iterable[Callable[[], object]]) -> bool:
        """Drop the tasks not yet run and schedule ``tasks`` (consumed lazily, in order).

        Returns whether they were scheduled: False where no event loop is running.
        """
        self._generation += 1
        self.done = 0
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            return False
        generation, pending = self._generation, iter(tasks)

        def run_next():
            if generation != self._generation:  # a later replace took over
                return
            task = next(pending, None)
            if task is None:
                return
            task()
            self.done += 1
            loop.call_later(self.pause, run_next)

        loop.call_later(self.delay, run_next)
        return True
