"""Errors of the bond-graph core: malformed graphs and causality problems, in a modeller's words."""

from bondbench.mjcf.errors import BondbenchError


class GraphError(BondbenchError):
    """A malformed bond graph: unknown or duplicate element, wrong number of bonds, a bad law expression."""


class CausalityError(BondbenchError):
    """Causality cannot be assigned so that the graph yields explicit state equations."""


class CausalConflictError(CausalityError):
    """Two elements impose the same variable on one junction (e.g. two flow sources on a 1-junction)."""


class DifferentialCausalityError(CausalityError):
    """A storage element is forced into derivative causality (its state depends on others)."""


class AlgebraicLoopError(CausalityError):
    """Resistors or junction bonds whose causality sources and storage leave open: an algebraic loop."""
