"""Options shared by several commands."""

from __future__ import annotations

import click

set_option = click.option(
    "--set",
    "overrides",
    metavar="KEY.PATH=VALUE",
    multiple=True,
    help="Override one case value (YAML value), e.g. --set lce.E=60kPa; repeatable.",
)
