"""Moved: the topological graph is its own package, :mod:`revolt.topograph` (this module keeps
the old import path working)."""
from revolt.topograph import LEVEL1_TYPES, TYPE_CODE, Node, NodeType, TopoGraph, TreeStats

__all__ = ["LEVEL1_TYPES", "TYPE_CODE", "Node", "NodeType", "TopoGraph", "TreeStats"]
