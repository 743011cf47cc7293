"""The value contract suite over every registered value (``value=``; plugins' too)."""
from __future__ import annotations

from revolt.testing.contracts.value import ValueContract


class TestValues(ValueContract):
    pass
