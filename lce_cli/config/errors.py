"""The one exception type the case configuration raises.

A case file is written by a person, so every problem with it becomes a single message that tells
them where (file and dotted key path), what they wrote and what would have been accepted. The CLI
prints that message as it is and exits with status 2; Python callers can read the parts.
"""

from __future__ import annotations


class CaseError(Exception):
    """A case (file, dict or ``--set`` override) that cannot be turned into a valid ``Case``.

    ``str(error)`` is the complete user-facing message. ``file`` and ``key`` are kept separately so
    that tools (sweeps, notebooks) can react to the key without parsing the text.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None) -> None:
        self.detail = message
        self.file = file
        self.key = key
        parts = [part for part in (file, key) if part]
        super().__init__(": ".join([*parts, message]))

    def with_file(self, file: str | None) -> CaseError:
        """The same error attributed to ``file``, once the loader knows where data came from."""
        if file is None or self.file is not None:
            return self
        return CaseError(self.detail, file=file, key=self.key)
