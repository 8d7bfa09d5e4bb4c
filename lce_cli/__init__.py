"""lce: finite-element buckling, wrinkling and contact of constrained liquid crystal elastomers."""

__version__ = "0.1.0"


def run_case(case, out=None, overrides=None, quiet=True):
    """Run one case (a path to YAML or a dict) end to end; see :func:`lce_cli.pipeline.run_case`."""
    from lce_cli.pipeline import run_case as _run_case

    return _run_case(case, out=out, overrides=overrides, quiet=quiet)


__all__ = ["__version__", "run_case"]
