"""The abnormal-extremal checks of docs/model.md §5 (`nauplius abnormal verify`)."""

import json as _json

from . import _nauplius


def verify():
    """The document `nauplius abnormal verify --json` writes: every printed and corrected
    curve checked numerically, the reduced abnormal flow, the findings."""
    return _json.loads(_nauplius.abnormal_verify())
