"""Pictures of a checked mission tree: text for a terminal, Graphviz for a
document. Each node shows its name, its type and the parameters it is
given; `${key}` references show as written."""
from __future__ import annotations

from typing import Any

from .mission import NodeSpec

# py_trees' own ascii symbols, so the picture reads like py_trees.display's
SYMBOLS = {"sequence": "{-}", "selector": "[o]", "parallel": "/_/", "subtree": "{-}"}
LEAF, DECORATOR = "-->", "-^-"
MAX_VALUE = 40   # characters of one parameter value before it is cut


def _value(v: Any) -> str:
    text = str(v) if not isinstance(v, str) else v
    if isinstance(v, (list, tuple)):
        text = "[" + ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v) + "]"
    elif isinstance(v, float):
        text = f"{v:g}"
    return text if len(text) <= MAX_VALUE else text[:MAX_VALUE - 1] + "…"


def _declared(spec: NodeSpec) -> tuple:
    if spec.kind == "leaf":
        return tuple(spec.cls.PORTS)
    return tuple(spec.node_kind.ports) if spec.node_kind is not None else ()


def params_text(spec: NodeSpec) -> str:
    """`key: value, …` of the parameters that differ from their declared defaults
    (references as `${key}`; a remapped output as the key it writes)."""
    defaults = {p.name: p.default for p in _declared(spec) if not p.required}
    items = {k: v for k, v in spec.params.items() if k not in defaults or defaults[k] != v}
    items.update({k: str(r) for k, r in spec.refs.items()})
    order = [p.name for p in _declared(spec)]
    keys = sorted(items, key=lambda k: order.index(k) if k in order else len(order))
    return ", ".join(f"{k}: {_value(items[k])}" for k in keys)


def _symbol(spec: NodeSpec) -> str:
    if spec.kind == "leaf":
        return LEAF
    if spec.kind == "decorator":
        return DECORATOR
    return SYMBOLS.get(spec.type, "{-}")


def ascii_lines(spec: NodeSpec, depth: int = 0) -> list[str]:
    """One line a node, indented by depth: symbol, name, [type], {parameters}."""
    kind = f" [{spec.type}]" if spec.type != spec.name else ""
    params = params_text(spec)
    line = "    " * depth + f"{_symbol(spec)} {spec.name}{kind}" + (f" {{{params}}}" if params else "")
    out = [line]
    for child in spec.children:
        out += ascii_lines(child, depth + 1)
    return out


def dot_graph(spec: NodeSpec, title: str = ""):
    """A pydot graph of the tree, top-down, composites as boxes, leaves as ellipses."""
    import pydot

    graph = pydot.Dot(graph_type="digraph", rankdir="TB", ordering="out", label=title, labelloc="t")
    graph.set_node_defaults(fontname="Helvetica", fontsize="10")

    made: list[str] = []

    def add(node: NodeSpec, parent: str | None) -> None:
        name = f"n{len(made)}"
        made.append(name)
        label = node.name if node.type == node.name else f"{node.name}\\n[{node.type}]"
        params = params_text(node)
        if params:
            label += "\\n" + params.replace(", ", "\\n")
        shape = "ellipse" if node.kind == "leaf" else ("octagon" if node.kind == "decorator" else "box")
        graph.add_node(pydot.Node(name, label=_escape(label), shape=shape))
        if parent is not None:
            graph.add_edge(pydot.Edge(parent, name))
        for child in node.children:
            add(child, name)

    add(spec, None)
    return graph


def _escape(label: str) -> str:
    return '"' + label.replace('"', '\\"') + '"'
