"""Shared assertions of the CLI tests (imported by the test modules of this folder)."""


def assert_user_error(result, *fragments: str) -> None:
    """Exit 2, no traceback, exactly one stderr line `lce: error: ...` holding the fragments."""
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("lce: error: ")
    for fragment in fragments:
        assert fragment in lines[0]
