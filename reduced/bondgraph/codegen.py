"""Derive the state equations of a causal bond graph as straight-line Python source.

States are the momenta of the I's and the displacements of the C's in integral causality, followed by the
sensors (integrals of a flow, kept for outputs). Every bond variable is computed once, in causal order, as a
named temporary (``e12``, ``f12``); variables that only copy another (a 0-junction's common effort, a
1-junction's common flow, a unit transformer) are aliased, not recomputed.

Two implicit cases are solved at generation time:

* a storage element in derivative causality (linear, rigidly coupled through junctions, TF and GY) is no
  state: its flow (I) or effort (C) is a fixed combination ``c . x`` of the states, so its effort is
  ``m c . dx/dt`` (its flow ``c . dx/dt / k``); that closes an algebraic loop, whose solution folds it into the
  storage it depends on (two inertias on a gear TF of ratio N move as one of J1 + J2/N^2);
* an algebraic loop (a variable that its own computation needs, e.g. a network of linear resistors): the
  loop's value ``z = a + b z`` is affine in ``z``; ``b`` is found numerically from the generated code, ``a`` by
  generating the loop once more with ``z = 0``, and ``z = a/(1 - b)``. A nonlinear or singular loop is refused.
"""

from __future__ import annotations

import ast
import keyword
import math
from dataclasses import dataclass

import numpy as np

from .causality import Causality
from .errors import AlgebraicLoopError, DifferentialCausalityError, GraphError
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
    """Straight-line source bodies (indented, ready for a ``def``) and what they refer to. ``dependents``: storage
    elements in derivative causality -> coefficients c over the energy states of their flow (I) or effort (C)."""

    states: tuple[State, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    rhs: str
    out: str
    bonds: str
    dependents: dict[str, tuple[float, ...]]


def derive(graph: BondGraph, causality: Causality) -> Equations:
    """Derive the RHS ``dx = f(x, u)``, the outputs ``y = h(x, u)`` and all bond variables as Python source."""
    states = [
        State(n, "p" if el.kind == "I" else "q", n)
        for n, el in graph.elements.items()
        if el.kind in ("I", "C") and n not in causality.derivative
    ]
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

    coefficients = _Deriver(graph, causality, states, inputs)
    dependents = {name: coefficients.coefficients(name) for name in causality.derivative}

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

    return Equations(
        tuple(states), tuple(inputs), tuple(graph.outputs), block(rhs), block(out), block(bonds), dependents
    )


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
        self.causality = causality
        self.cause = causality.effort_from
        self.states = states
        self.n_energy = sum(s.kind != "sensor" for s in states)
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
        self.placeholder: dict[tuple[str, object], str] = {}  # loop variables by the key they stand for
        self.looped: set[tuple[str, object]] = set()
        self.suffix = ""  # names of the temporaries of a loop's zero pass
        self.passes = 0
        self.dependent: dict[str, tuple[float, ...]] = {}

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
        if key in self.busy:  # its own computation needs it: an algebraic loop, closed when ``make`` returns
            self.looped.add(key)
            return self.placeholder.setdefault(key, f"z{len(self.placeholder)}")
        self.busy.add(key)
        n_memo, n_lines = len(self.memo), len(self.lines)
        code = make()
        if key in self.looped:
            code = self.close_loop(key, make, n_memo, n_lines, code)
        self.busy.discard(key)
        if not (code.isidentifier() or _is_number(code)):
            self.lines.append(f"{name}{self.suffix} = {code}")
            code = name + self.suffix
        self.memo[key] = code
        return code

    def close_loop(self, key: tuple[str, object], make, n_memo: int, n_lines: int, code: str) -> str:
        """Solve ``z = code`` (affine in the loop variable z of ``key``) and return z's name, its line emitted."""
        z = self.placeholder[key]
        gain = self.loop_gain(self.lines[n_lines:], code, z)
        if abs(1.0 - gain) < 1e-12:
            raise AlgebraicLoopError(self.loop_text("its equations are singular (no unique solution)"))
        self.forget(n_memo)
        del self.lines[n_lines:]
        self.looped.discard(key)
        self.memo[key] = "0.0"  # the zero pass: the loop's value with z = 0 is a
        outer, self.suffix = self.suffix, f"_{self.passes}"
        self.passes += 1
        offset = make()
        self.suffix = outer
        self.forget(n_memo)
        name = z + self.suffix
        offset = offset if offset.isidentifier() or _is_number(offset) else f"({offset})"
        self.lines.append(f"{name} = {_times(1.0 / (1.0 - gain), offset)}")
        return name

    def forget(self, n_memo: int) -> None:
        """Drop the memo entries added after the first ``n_memo`` (they may depend on a loop variable)."""
        for key in list(self.memo)[n_memo:]:
            del self.memo[key]

    def loop_gain(self, lines: list[str], code: str, z: str) -> float:
        """b in ``code = a + b*z`` after ``lines``, at random values of every other free name; checks that
        ``code`` is affine in z with a constant b."""
        run, free = _compiled(lines, code)
        rng = np.random.default_rng(0)
        gains = []
        for _ in range(3):
            point = {n: float(rng.uniform(0.5, 2.0)) for n in sorted(free)}  # sorted: the same draws in every process
            at = lambda value, p=point: _evaluate(run, {**p, z: value})  # noqa: E731
            a = at(0.0)
            scale = 1.0 + abs(a or 0.0)
            one, two = at(scale), at(2.0 * scale)
            if a is None or one is None or two is None:
                raise AlgebraicLoopError(self.loop_text("evaluating it failed"))
            gains += [(one - a) / scale, (two - a) / (2.0 * scale)]
        if not all(math.isclose(g, gains[0], rel_tol=1e-9, abs_tol=1e-12) for g in gains):
            raise AlgebraicLoopError(self.loop_text("it is nonlinear (a nonlinear law or a modulated element)"))
        return gains[0]

    def loop_text(self, reason: str) -> str:
        found = [*self.causality.loops.values(), *self.causality.derivative.values()]
        return (
            f"{self.g.name}: algebraic loop: cannot solve it as a linear system, {reason}; "
            f"{'; '.join(found) or 'a variable needs itself'}; add a storage element to break the loop"
        )

    def coefficients(self, name: str) -> tuple[float, ...]:
        """Coefficients c (over the energy states) of the flow (I) or effort (C) of storage element ``name`` in
        derivative causality: that variable is ``c . x``. Refused if it also depends on inputs or sensors."""
        if name in self.dependent:
            return self.dependent[name]
        el = self.g.elements[name]
        (k,) = self.at[name]
        what = "flow" if el.kind == "I" else "effort"
        code = self.flow(k) if el.kind == "I" else self.effort(k)
        run, free = _compiled(self.lines, code)
        rng = np.random.default_rng(0)
        point = {n: float(rng.uniform(0.5, 2.0)) for n in sorted(free)}  # sorted: the same draws in every process
        base = _evaluate(run, point)
        energy = {f"x{j}" for j in range(self.n_energy)}
        coefficients = [0.0] * self.n_energy
        for n in sorted(free):
            one, two = (_evaluate(run, {**point, n: point[n] + step}) for step in (1.0, 2.0))
            if (
                base is None
                or one is None
                or two is None
                or not math.isclose(two - base, 2 * (one - base), rel_tol=1e-9, abs_tol=1e-12)
            ):
                raise DifferentialCausalityError(self.derivative_text(name, f"its {what} is nonlinear in the states"))
            if n in energy:
                coefficients[int(n[1:])] = one - base
            elif abs(one - base) > 1e-12 * (1.0 + abs(base)):
                source = self.source_of(n)
                raise DifferentialCausalityError(self.derivative_text(name, f"its {what} follows {source}"))
        self.dependent[name] = tuple(coefficients)
        return self.dependent[name]

    def source_of(self, code: str) -> str:
        """How messages name a free variable of the generated code: an input, a sensor or a loop variable."""
        if code[0] == "u":
            return f"input '{list(self.input_index)[int(code[1:])]}' (its derivative would be needed)"
        if code[0] == "x":
            return f"sensor '{self.states[int(code[1:])].name}'"
        return "an algebraic loop"

    def derivative_text(self, name: str, reason: str) -> str:
        return (
            f"{self.g.name}: differential causality: {self.causality.derivative[name]}; {reason}, so its state is "
            f"not a fixed combination of the others (rigidly joined to another storage element, or driven by a "
            f"source): merge them or put a compliance/inertia between them"
        )

    def rate_of(self, name: str) -> str:
        """Rate of change of the flow (I) or effort (C) of storage ``name`` in derivative causality: c . dx/dt."""
        terms = [(c, self.state_rate(self.states[j])) for j, c in enumerate(self.coefficients(name)) if c != 0.0]
        return _sum([(1 if c > 0 else -1, _times(abs(c), rate)) for c, rate in terms if rate != "0.0"])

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
        if el.kind == "I":  # derivative causality: e = m df/dt
            return _times(el.value, self.rate_of(node))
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
        if el.kind == "C":  # derivative causality: f = dq/dt = (de/dt)/k
            if el.law is not None:
                raise DifferentialCausalityError(self.derivative_text(node, "its law is nonlinear"))
            return _times(1.0 / el.value, self.rate_of(node))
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
            if target in self.causality.derivative:  # p = m f, q = e/k
                if el.kind == "I":
                    return _times(el.value, self.flow(ks[0]))
                if el.law is None:
                    return _times(1.0 / el.value, self.effort(ks[0]))
            raise GraphError(f"{self.g.name}: '{name}' asks for the state of {el.describe()}, which has none")
        common = {"0": "effort", "1": "flow"}.get(el.kind)
        if el.kind in ("0", "1") and quantity != common:
            raise GraphError(f"{self.g.name}: '{name}': a {el.kind}-junction has no common {quantity}")
        if el.kind not in ("0", "1") and len(ks) != 1:
            raise GraphError(f"{self.g.name}: '{name}': {el.describe()} has no single {quantity}")
        return self.effort(ks[0]) if quantity == "effort" else self.flow(ks[0])


def _compiled(lines: list[str], code: str):
    """``lines`` then ``__out = code`` compiled, and the free names it reads (states, inputs, loop variables)."""
    source = "\n".join([*(line.strip() for line in lines), f"__out = {code}"])
    tree = ast.parse(source)
    tree.body = [node for node in tree.body if isinstance(node.targets[0], ast.Name)]  # not the dx[j] = ... results
    assigned = {node.targets[0].id for node in tree.body}
    read = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
    return compile(tree, "<bond graph>", "exec"), read - assigned - {"math", "abs", "min", "max"}


def _evaluate(run, values: dict[str, float]) -> float | None:
    """The value of ``__out`` after running ``run`` with ``values`` (None where the arithmetic fails)."""
    space = {"math": math, **values}
    try:
        exec(run, space)
    except (ArithmeticError, ValueError):
        return None
    out = space["__out"]
    return float(out) if math.isfinite(out) else None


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
    if code == "0.0":
        return code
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
