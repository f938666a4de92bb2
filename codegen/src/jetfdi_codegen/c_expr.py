"""A formula of the bundle as C99: our own printer over the prefix tree.

Not sympy's C printer: sympy canonicalises (reorders sums and products,
folds constants), and a floating-point sum in another order is another
number. Printing the tree as it is, one parenthesised operation per node with
the operators' C forms from ``jetfdi.gp.primitives``, makes the C compute
exactly the operations the specification evaluates, in the same order, so
that the float build matches the float32 reference to the last bit except
where libm's powf itself differs.
"""

from __future__ import annotations

import math

import numpy as np
from jetfdi import normalisation
from jetfdi.bundle import BOUND_COLUMNS
from jetfdi.gp.primitives import OPERATORS
from jetfdi.gp.tree import CONST, OP, PARAM, VAR
from jetfdi.model import ExplicitModel
from jetfdi.snapshots import FAULTS


class CodegenError(ValueError):
    pass


def literal(v: float) -> str:
    """``FDI_K(float literal, double literal)``: each the shortest decimal
    that reads back as the value rounded to that precision, so the C holds
    exactly what the float32 and float64 references hold."""
    if math.isinf(v):
        return "FDI_K(-INFINITY, -INFINITY)" if v < 0 else "FDI_K(INFINITY, INFINITY)"
    if not math.isfinite(v):
        raise CodegenError(f"non-finite constant {v!r}")
    if not fits_float(v):  # the header then #errors unless FDI_DOUBLE
        return f"FDI_K({'-' if v < 0 else ''}INFINITY, {_c_float(v)})"
    return f"FDI_K({_c_float(np.float32(v))}f, {_c_float(v)})"


def fits_float(v: float) -> bool:
    """True when ``v`` is finite in single precision (or an intended infinity)."""
    with np.errstate(over="ignore"):
        return math.isinf(v) or math.isfinite(float(np.float32(v)))


def _c_float(v: float | np.float32) -> str:
    s = repr(float(v)) if isinstance(v, float) else str(v)
    if "e" not in s and "." not in s:
        s += ".0"
    return s


# Snapshot field -> its fdi_field enumerator (fdi_types.h's FDI_FIELDS lists them in
# this order; tests/python/test_one_source.py holds the two equal).
FIELD_MACRO = {c: "FDI_" + c.upper() for c in BOUND_COLUMNS}


def fault_enum(fault: str) -> str:
    """A fault's fdi_fault enumerator (fdi_types.h's FDI_FAULTS), as a
    ``uint8_t`` table entry: ``(uint8_t)FDI_FAULT_HT_EFF``."""
    if fault not in FAULTS:
        raise CodegenError(f"{fault!r} is not a fault ({', '.join(FAULTS)})")
    return f"(uint8_t)FDI_FAULT_{fault.upper()}"


def uses_pow(model: ExplicitModel) -> bool:
    return any(k == OP and OPERATORS[int(v)].symbol == "^" for k, v in model.tree)


def function(name: str, model: ExplicitModel, comment: str, normalised: bool = False) -> str:
    """``static fdi_real name(const fdi_real *f)``: normalise the inputs the
    formula uses, name its fitted constants, return the expression. With
    ``normalised`` the argument already holds the normalised fields (see
    ``normaliser``), indexed like the snapshot."""
    used = sorted({int(v) for k, v in model.tree if k == VAR})
    lines = [
        f"/* {comment}: {model.expression()} */",
        f"static fdi_real {name}(const fdi_real *{'x' if normalised else 'f'})",
        "{",
    ]
    sp = spans(model)
    for j in used:
        col = model.inputs[j]
        if col not in FIELD_MACRO:
            raise CodegenError(f"{name}: input {col!r} is not a snapshot field")
        if normalised:
            lines.append(f"    const fdi_real x{j} = x[{FIELD_MACRO[col]}]; /* {col} */")
        else:
            lines.append(
                f"    const fdi_real x{j} = (f[{FIELD_MACRO[col]}] - {literal(model.lo[j])}) / "
                f"{literal(sp[j])}; /* {col} */"
            )
    used_p = sorted({int(v) for k, v in model.tree if k == PARAM})
    for k in used_p:
        lines.append(f"    const fdi_real p{k} = {literal(model.params[k])};")
    lines.append(f"    return {expression(model)};")
    lines.append("}")
    return "\n".join(lines)


def spans(model: ExplicitModel) -> list[float]:
    """The normalisation span of each input, as ``jetfdi.normalisation``."""
    return [float(v) for v in normalisation.span(np.asarray(model.lo), np.asarray(model.hi))]


def shared_normalisation(models: list[ExplicitModel]) -> bool:
    """True when every model normalises every input it has in common with
    another the same way (the fault indices of a phase, trained on the same
    rows): then one normaliser serves them all, bit for bit."""
    seen: dict[str, tuple[float, float]] = {}
    for m in models:
        for c, lo, hi in zip(m.inputs, m.lo, m.hi, strict=True):
            if seen.setdefault(c, (lo, hi)) != (lo, hi):
                return False
    return bool(models)


def normaliser(name: str, models: list[ExplicitModel], comment: str) -> str:
    """``static void name(const fdi_real *f, fdi_real *x)``: x[c] = (f[c] -
    min) / span for every field any of ``models`` uses (the others are left
    as they are: no model reads them)."""
    cols: dict[str, tuple[float, float]] = {}
    for m in models:
        used = {int(v) for k, v in m.tree if k == VAR}
        sp = spans(m)
        for j in sorted(used):
            cols[m.inputs[j]] = (m.lo[j], sp[j])
    lines = [f"/* {comment} */", f"static void {name}(const fdi_real *f, fdi_real *x)", "{"]
    for c in FIELD_MACRO:
        if c in cols:
            lo, width = cols[c]
            m_ = FIELD_MACRO[c]
            lines.append(f"    x[{m_}] = (f[{m_}] - {literal(lo)}) / {literal(width)};")
    lines.append("}")
    return "\n".join(lines)


def expression(model: ExplicitModel) -> str:
    """The prefix tree as one C expression over x<j> and p<k>, evaluated in
    the specification's order (``jetfdi.gp.tree.evaluate``'s stack walk)."""
    stack: list[str] = []
    for kind, value in reversed(model.tree):
        if kind == VAR:
            stack.append(f"x{int(value)}")
        elif kind == CONST:
            stack.append(literal(float(value)))
        elif kind == PARAM:
            stack.append(f"p{int(value)}")
        else:
            a = stack.pop()
            b = stack.pop()
            stack.append(OPERATORS[int(value)].c_format.format(a=a, b=b))
    if len(stack) != 1:
        raise CodegenError("malformed prefix tree")
    out = stack[0]
    if out.startswith("(") and out.endswith(")") and _balanced(out[1:-1]):
        out = out[1:-1]
    return out


def _balanced(s: str) -> bool:
    depth = 0
    for ch in s:
        depth += 1 if ch == "(" else -1 if ch == ")" else 0
        if depth < 0:
            return False
    return depth == 0


def constants(model: ExplicitModel) -> list[float]:
    """Every number the C of ``model`` holds (for the float range check)."""
    out = [*model.lo, *spans(model), *model.params]
    out.extend(float(v) for k, v in model.tree if k == CONST)
    return out


WIDTH = 120  # the longest generated line


def wrap_text(text: str) -> str:
    """Every line of ``text`` through ``wrap``."""
    return "\n".join(w for line in text.split("\n") for w in wrap(line))


def c_list(items: list[str], indent: str = "    ") -> list[str]:
    """The items of an initializer list, ``item, item,`` on lines of at most
    ``WIDTH`` characters."""
    lines: list[str] = []
    cur = indent
    for it in items:
        cell = f"{it},"
        if cur.strip() and len(cur) + 1 + len(cell) > WIDTH:
            lines.append(cur)
            cur = indent
        cur += cell if not cur.strip() else " " + cell
    return [*lines, cur] if cur.strip() else lines


def wrap(line: str, width: int = WIDTH) -> list[str]:
    """``line`` of generated C as lines of at most ``width`` characters,
    where it can break: a comment of its own (``/* ... */``) at spaces, its
    continuation lines starting `` * ``; code at a space outside comments,
    the one least deep in parentheses and braces, else the rightmost, the
    continuation indented 8 further. A preprocessor line and a word longer
    than the width stay as they are. Whitespace only: the C is the same."""
    if len(line) <= width or line.lstrip().startswith("#"):
        return [line]
    indent = line[: len(line) - len(line.lstrip())]
    body = line.strip()
    if body.startswith("/*") and body.endswith("*/") and "*/" not in body[2:-2]:
        return _wrap_comment(indent, body[2:-2].strip(), width)
    out: list[str] = []
    rest, lead = line, indent + " " * 8
    while len(rest) > width:
        cut = _code_break(rest, width, len(lead) + 8)
        if cut is None:
            break
        out.append(rest[:cut].rstrip())
        rest = lead + rest[cut:].lstrip()
    return [*out, rest]


def _wrap_comment(indent: str, text: str, width: int) -> list[str]:
    """``/* text */`` in lines of at most ``width``, breaking at spaces; a
    line never starts with a ``*`` operator (it would read as the margin)."""
    lines: list[list[str]] = [[]]
    first, cont = f"{indent}/*", f"{indent} *"

    def length(ws: list[str], head: str) -> int:
        return len(head) + sum(1 + len(w) for w in ws)

    for w in text.split(" "):
        head = first if len(lines) == 1 else cont
        if lines[-1] and length([*lines[-1], w], head) > width:
            carry = [lines[-1].pop()] if w.startswith("*") and len(lines[-1]) > 1 else []
            lines.append(carry)
        lines[-1].append(w)
    out = [(first if i == 0 else cont) + "".join(" " + w for w in ws) for i, ws in enumerate(lines)]
    if len(out[-1]) + 3 > width:
        return [*out, f"{indent} */"]
    return [*out[:-1], out[-1] + " */"]


def _code_break(s: str, width: int, least: int) -> int | None:
    """Where to break ``s``: the index of a space at most ``width`` in and
    at least ``least``, outside comments, least nested, rightmost."""
    best: tuple[int, int] | None = None  # (depth, -index)
    depth, i, in_comment = 0, 0, False
    while i < len(s) and i <= width:
        two = s[i : i + 2]
        if in_comment:
            if two == "*/":
                in_comment, i = False, i + 2
                continue
        elif two == "/*":
            in_comment, i = True, i + 2
            continue
        elif s[i] in "([{":
            depth += 1
        elif s[i] in ")]}":
            depth -= 1
        elif (
            s[i] == " "
            and i >= least
            and s[i + 1 : i + 3] != "/*"  # a trailing comment stays with its code
            and (best is None or (depth, -i) <= best)
        ):
            best = (depth, -i)
        i += 1
    return None if best is None else -best[1]


def real_table(name: str, values: list[float], comment: str) -> list[str]:
    """A ``static const fdi_real`` table with a comment: the tables methods
    emit (their numbers as ``literal`` writes them)."""
    return [
        f"/* {comment} */",
        f"static const fdi_real {name}[] = {{",
        *c_list([literal(v) for v in values]),
        "};",
    ]
