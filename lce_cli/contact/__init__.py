"""Contact with rigid walls (penalty on the gap at surface quadrature points)."""

from lce_cli.contact.walls import PenaltyWall, auto_penalty, resolve_penalty

__all__ = ["PenaltyWall", "auto_penalty", "resolve_penalty"]
