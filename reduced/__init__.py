"""Reduced bond-graph models: the bond-graph core (:mod:`.bondgraph`) and the reduced truck and loader."""
