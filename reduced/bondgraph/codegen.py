"""Derive the state equations of a causal bond graph as straight-line Python source.

States are the momenta of the I's and the displacements of the C's (all in integral causality), followed by
the sensors (integrals of a flow, kept for outputs). Every bond variable is computed once, in causal order, as
a named temporary (``e12``, ``f12``); variables that only copy another (a 0-junction's common effort, a
1-junction's common flow, a unit transformer) are aliased, not recomputed.
"""

from __future__ import annotations

import keyword
from dataclasses import dataclass

from .causality import Causality
from .errors import AlgebraicLoopError, GraphError
from .expressions import rewrite
from .graph import BondGraph


@dataclass(frozen=True)
class State:
    """One state: ``kind`` "p" (momentum of an I), "q" (displacement of a C) or "sensor" (integral of a flow)."""

    name: str
    kind: str
    element: str


@dataclass(frozen=True)
class Equations:
    """Straight-line source bodies (indented, ready for a ``def``) and what they refer to."""

    states: tuple[State, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    rhs: str
    out: str
    bonds: str


def derive(graph: BondGraph, causality: Causality) -> Equations:
    """Derive the RHS ``dx = f(x, u)``, the outputs ``y = h(x, u)`` and all bond variables as Python source."""
    states = [State(n, "p" if el.kind == "I" else "q", n) for n, el in graph.elements.items() if el.kind in ("I", "C")]
    states += [State(s, "sensor", target) for s, target in graph.sensors.items()]
    inputs: list[str] = []
    for el in graph.elements.values():
        for text in (el.value, el.law, el.inverse):
            if isinstance(text, str):
                _collect_inputs(text, el, graph, inputs)

    def block(build) -> str:
        d = _Deriver(graph, causality, states, inputs)
        build(d)
        return d.source()

    def rhs(d: _Deriver) -> None:
        for j, s in enumerate(states):
            d.result(f"dx[{j}]", d.state_rate(s))

    def out(d: _Deriver) -> None:
        for j, probe in enumerate(graph.outputs.values()):
            d.result(f"y[{j}]", d.probe(probe.target, probe.quantity, probe.name))

    def bonds(d: _Deriver) -> None:
        for k in range(len(graph.bonds)):
            d.result(f"e[{k}]", d.effort(k))
            d.result(f"f[{k}]", d.flow(k))

    return Equations(tuple(states), tuple(inputs), tuple(graph.outputs), block(rhs), block(out), block(bonds))


LAW_VARIABLES = ("q", "f", "e")  # the variable of a C law, an R law and an R inverse law


def _collect_inputs(text: str, el, graph: BondGraph, inputs: list[str]) -> None:
    """Add the free names of ``text`` that are neither parameters, signals, nor law variables to ``inputs``."""

    def seen(name: str) -> str:
        target = el.signals.get(name, name)
        if name not in el.params and name not in LAW_VARIABLES and target not in graph.sensors:
            if target not in inputs:
                inputs.append(target)
        return "0.0"

    rewrite(text, seen, f"{graph.name}: {el.describe()}")


class _Deriver:
    def __init__(self, graph: BondGraph, causality: Causality, states: list[State], inputs: list[str]) -> None:
        self.g = graph
        self.cause = causality.effort_from
        self.state_index = {s.name: j for j, s in enumerate(states)}
        self.element_state = {s.element: j for j, s in enumerate(states) if s.kind != "sensor"}
        self.input_index = {u: j for j, u in enumerate(inputs)}
        self.at: dict[str, list[int]] = {n: [] for n in graph.elements}
        for k, b in enumerate(graph.bonds):
            self.at[b.src].append(k)
            self.at[b.dst].append(k)
        self.lines: list[str] = []
        self.memo: dict[tuple[str, object], str] = {}
        self.loaded: set[str] = set()
        self.busy: set[tuple[str, object]] = set()

    # --- bookkeeping -----------------------------------------------------------------------------
    def source(self) -> str:
        header = sorted(self.loaded, key=lambda v: (v[0], int(v[1:])))
        loads = [f"{v} = {'x' if v[0] == 'x' else 'u'}[{v[1:]}]" for v in header]
        return "\n".join("    " + line for line in loads + self.lines) or "    pass"

    def result(self, target: str, code: str) -> None:
        self.lines.append(f"{target} = {code}")

    def x(self, j: int) -> str:
        self.loaded.add(f"x{j}")
        return f"x{j}"

    def u(self, j: int) -> str:
        self.loaded.add(f"u{j}")
        return f"u{j}"

    def cached(self, key: tuple[str, object], name: str, make) -> str:
        if key in self.memo:
            return self.memo[key]
        if key in self.busy:
            raise AlgebraicLoopError(f"{self.g.name}: algebraic loop through {name} while deriving equations")
        self.busy.add(key)
        code = make()
        self.busy.discard(key)
        if not (code.isidentifier() or _is_number(code)):
            self.lines.append(f"{name} = {code}")
            code = name
        self.memo[key] = code
        return code

    def other(self, k: int, node: str) -> str:
        b = self.g.bonds[k]
        return b.dst if b.src == node else b.src

    def sign(self, k: int, node: str) -> int:
        """+1 if bond k points into ``node``, -1 if out of it."""
        return 1 if self.g.bonds[k].dst == node else -1

    # --- expressions of elements -----------------------------------------------------------------
    def expr(self, name: str, text: str, variables: dict[str, str]) -> str:
        el = self.g.elements[name]

        def resolve(n: str) -> str | None:
            if n in variables:
                return variables[n]
            if n in el.params:
                return repr(float(el.params[n]))
            target = el.signals.get(n, n)
            if target in self.g.sensors:
                return self.x(self.state_index[target])
            if target in self.input_index:
                return self.u(self.input_index[target])
            return None

        return rewrite(text, resolve, f"{self.g.name}: {el.describe()}")

    def modulus(self, name: str) -> str:
        el = self.g.elements[name]
        if isinstance(el.value, float):
            return repr(el.value)
        return self.cached(("m", name), f"m_{_ident(name)}", lambda: self.expr(name, el.value, {}))

    def source_value(self, name: str) -> str:
        el = self.g.elements[name]
        return repr(el.value) if isinstance(el.value, float) else self.expr(name, el.value, {})

    # --- bond variables --------------------------------------------------------------------------
    def effort(self, k: int) -> str:
        return self.cached(("e", k), f"e{k}", lambda: self._effort(k))

    def flow(self, k: int) -> str:
        return self.cached(("f", k), f"f{k}", lambda: self._flow(k))

    def _effort(self, k: int) -> str:
        node = self.cause[k]
        el = self.g.elements[node]
        if el.kind == "Se":
            return self.source_value(node)
        if el.kind == "C":
            q = self.x(self.element_state[node])
            return _times(el.value, q) if el.law is None else self.expr(node, el.law, {"q": q})
        if el.kind == "R":
            f = self.flow(k)
            return _times(el.value, f) if el.law is None else self.expr(node, el.law, {"f": f})
        if el.kind == "0":
            (strong,) = [j for j in self.at[node] if self.cause[j] != node]
            return self.effort(strong)
        if el.kind == "1":
            return self.balance(node, k, self.effort)
        ks = self.at[node]
        j = ks[1] if ks[0] == k else ks[0]
        port1 = self.g.bonds[k].dst == node
        if el.kind in ("TF", "MTF"):
            m = self.modulus(node)
            return _times(m, self.effort(j)) if port1 else _divide(self.effort(j), m)
        if el.kind in ("GY", "MGY"):
            return _times(self.modulus(node), self.flow(j))
        raise GraphError(f"{self.g.name}: {el.describe()} cannot compute the effort of bond {k}")

    def _flow(self, k: int) -> str:
        node = self.other(k, self.cause[k])
        el = self.g.elements[node]
        if el.kind == "Sf":
            return self.source_value(node)
        if el.kind == "I":
            return _times(1.0 / el.value, self.x(self.element_state[node]))
        if el.kind == "R":
            e = self.effort(k)
            if el.law is None:
                return _times(1.0 / el.value, e)
            if el.inverse is None:
                raise GraphError(
                    f"{self.g.name}: {el.describe()} receives effort (bond {k}) but its law gives effort from flow; "
                    f"give the inverse law f(e)"
                )
            return self.expr(node, el.inverse, {"e": e})
        if el.kind == "1":
            (strong,) = [j for j in self.at[node] if self.cause[j] == node]
            return self.flow(strong)
        if el.kind == "0":
            return self.balance(node, k, self.flow)
        ks = self.at[node]
        j = ks[1] if ks[0] == k else ks[0]
        port1 = self.g.bonds[k].dst == node
        if el.kind in ("TF", "MTF"):
            m = self.modulus(node)
            return _divide(self.flow(j), m) if port1 else _times(m, self.flow(j))
        if el.kind in ("GY", "MGY"):
            return _divide(self.effort(j), self.modulus(node))
        raise GraphError(f"{self.g.name}: {el.describe()} cannot compute the flow of bond {k}")

    def balance(self, node: str, k: int, var) -> str:
        """Sum rule at a junction solved for bond k: in-bonds total = out-bonds total."""
        s = self.sign(k, node)
        terms = [(-s * self.sign(j, node), var(j)) for j in self.at[node] if j != k]
        return _sum(terms)

    # --- states and probes -----------------------------------------------------------------------
    def state_rate(self, s: State) -> str:
        if s.kind == "sensor":
            return self.probe(s.element, "flow", s.name)
        (k,) = self.at[s.element]
        return self.effort(k) if s.kind == "p" else self.flow(k)

    def probe(self, target: str, quantity: str, name: str) -> str:
        el = self.g.elements[target]
        ks = self.at[target]
        if quantity == "state":
            if target in self.element_state:
                return self.x(self.element_state[target])
            raise GraphError(f"{self.g.name}: '{name}' asks for the state of {el.describe()}, which has none")
        common = {"0": "effort", "1": "flow"}.get(el.kind)
        if el.kind in ("0", "1") and quantity != common:
            raise GraphError(f"{self.g.name}: '{name}': a {el.kind}-junction has no common {quantity}")
        if el.kind not in ("0", "1") and len(ks) != 1:
            raise GraphError(f"{self.g.name}: '{name}': {el.describe()} has no single {quantity}")
        return self.effort(ks[0]) if quantity == "effort" else self.flow(ks[0])


def _is_number(code: str) -> bool:
    try:
        float(code)
    except ValueError:
        return False
    return True


def _ident(name: str) -> str:
    text = "".join(ch if ch.isalnum() else "_" for ch in name)
    return text + "_" if keyword.iskeyword(text) else text


def _times(m: float | str, code: str) -> str:
    if isinstance(m, str) and _is_number(m):
        m = float(m)
    if isinstance(m, float):
        if m == 1.0:
            return code
        if m == -1.0:
            return f"-{code}"
        if m == 0.0:
            return "0.0"
        return f"{m!r} * {code}"
    return f"{m} * {code}"


def _divide(code: str, m: float | str) -> str:
    if isinstance(m, str) and _is_number(m):
        m = float(m)
    if isinstance(m, float):
        if m == 0.0:
            raise GraphError(f"division by a zero transformer/gyrator modulus (in {code})")
        return _times(1.0 / m, code)
    return f"{code} / {m}"


def _sum(terms: list[tuple[int, str]]) -> str:
    terms = [(s, c) for s, c in terms if c != "0.0"]
    if not terms:
        return "0.0"
    terms.sort(key=lambda t: -t[0])  # positive terms first: fewer negations
    out = ""
    for s, c in terms:
        c = f"({c})" if c.startswith("-") else c
        out = (c if s > 0 else f"-{c}") if not out else f"{out} {'+' if s > 0 else '-'} {c}"
    return out
