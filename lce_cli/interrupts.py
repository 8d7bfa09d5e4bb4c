"""How a run stops on a signal: ``RunInterrupted``, raised after the step in progress.

Its own module because every stage that records steps must let it through (the scenes'
checkpointing helpers catch it to checkpoint the step just written) while the pipeline,
which installs the signal handlers, sits above the scenes.
"""

from __future__ import annotations

import signal


class RunInterrupted(BaseException):  # noqa: N818 - named like KeyboardInterrupt
    """SIGINT or SIGTERM stopped the run after its current step.

    A ``BaseException`` like ``KeyboardInterrupt``, so no ``except Exception`` in a scene
    swallows it. ``exit_code`` is the shell's convention, 128 + the signal number (130, 143);
    ``resume_command`` is the line that continues the run (set by ``run_case``).
    """

    def __init__(self, signum: int) -> None:
        self.signum = int(signum)
        try:
            self.signal_name = signal.Signals(self.signum).name
        except ValueError:
            self.signal_name = f"signal {self.signum}"
        self.resume_command = ""
        super().__init__(f"interrupted by {self.signal_name}")

    @property
    def exit_code(self) -> int:
        return 128 + self.signum
