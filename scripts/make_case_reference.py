"""Generate docs/case_reference.md from the case schema (lco_continuation.cases):
every key, its type, default and description, so the docs cannot drift from the code.

    python scripts/make_case_reference.py [--check]
"""
from __future__ import annotations

import argparse
import sys
import typing
from pathlib import Path

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from lco_continuation.cases.load import MAX_FILE_BYTES
from lco_continuation.cases.schema import CaseSpec
from lco_continuation.cases.yaml_reader import MAX_DEPTH, MAX_VALUES
from lco_continuation.preflight import SCHEDULER_TIMEOUT
from lco_continuation.stages.map_rows import NO_WORKER_TIMEOUT

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "docs" / "case_reference.md"


def _models(annotation):
    """BaseModel classes inside an annotation (Optional[X], List[X], X)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    out = []
    for a in typing.get_args(annotation):
        out += _models(a)
    return out


def _type_name(annotation) -> str:
    """Readable type: float, int, list of X, X or null, one of 'a', 'b'."""
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Annotated:
        return _type_name(args[0])
    if origin is typing.Union:
        rest = [a for a in args if a is not type(None)]
        name = " or ".join(_type_name(a) for a in rest)
        return name + " or null" if len(rest) < len(args) else name
    if origin in (list, typing.List):
        return f"list of {_type_name(args[0])}"
    if origin is typing.Literal:
        return "one of " + ", ".join(f"'{a}'" for a in args)
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "mapping"
    return getattr(annotation, "__name__", str(annotation))


def _constraints(info) -> str:
    parts = []
    for m in info.metadata:
        for attr, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="),
                          ("min_length", "min length"), ("max_length", "max length")):
            v = getattr(m, attr, None)
            if v is not None:
                parts.append(f"{sym} {v}")
    return ", ".join(parts)


def _default(info) -> str:
    if info.default is not PydanticUndefined:
        return f"`{info.default!r}`"
    if info.default_factory is not None:
        v = info.default_factory()
        return "(defaults below)" if isinstance(v, BaseModel) else f"`{v!r}`"
    return "**required**"


def document(model, prefix: str, lines: list, seen: set):
    lines.append(f"\n### `{prefix or '(top level)'}`\n")
    if model.__doc__ and model is not CaseSpec:
        lines.append(" ".join(model.__doc__.split()) + "\n")
    lines.append("| key | type | default | constraints | description |")
    lines.append("|---|---|---|---|---|")
    nested = []
    for name, info in model.model_fields.items():
        key = f"{prefix}.{name}" if prefix else name
        lines.append(f"| `{key}` | {_type_name(info.annotation)} | {_default(info)} | "
                     f"{_constraints(info)} | {info.description or ''} |")
        for sub in _models(info.annotation):
            list_like = typing.get_origin(info.annotation) in (list, typing.List)
            nested.append((sub, key + (".N" if list_like else "")))
    for sub, key in nested:
        document(sub, key, lines, seen)


def _rules() -> list:
    """What is checked before any work, beyond the keys' own constraints."""
    return [
        "", "## Checked before any work", "",
        "Each of these is bad input: `lco check` and `lco run` exit with status 2, the "
        "message names the key (or file) and what is expected, and nothing is written.", "",
        f"- **The file.** At most {MAX_FILE_BYTES} bytes. A key given twice in one mapping "
        "is refused, naming its key path and both lines. YAML aliases may not expand to "
        f"more than {MAX_VALUES} values (a \"billion laughs\" file is refused before it is "
        f"expanded), nor refer to themselves; nesting is at most {MAX_DEPTH} levels. Error "
        "messages quote at most a short excerpt of a value.",
        "- **Ranges** (`flight.speeds`, `map.speeds`): the values are start, start + step, "
        "...; stop is the last value when the steps reach it exactly (to 1e-9 of a step) "
        "and is never exceeded. start > stop and a step larger than stop - start are "
        "errors; start = stop is the one value start. `flutter.hinge_sweep` needs "
        "stop > start, `branches.parameter_range` min < max.",
        "- **Limits** (`limits`, below): before any work the case's cost is estimated from "
        "the case alone: finite-element degrees of freedom, aerodynamic boxes and AIC "
        "entries (boxes^2 x reduced frequencies), flight speeds, flutter eigenproblems, "
        "time responses and their samples (each at most duration x the highest output "
        "rate), and the expected peak memory of the largest stage. An estimate above its "
        "limit is refused, naming the keys that set it, the estimate and the limit. The "
        "defaults fit a 2-core, 24 GiB machine with room to spare; raise a limit in the "
        "case file to run a larger case.",
        "- **The run folder** (`lco run --out DIR`): DIR must be a directory this process "
        "can write in (or one it can create). The run files a rerun reads back "
        "(`results.json`, `.stages.json`) must be readable JSON objects: a corrupt one is "
        "refused and named, and left as it is (move it away or delete it and the run "
        "recomputes the stages it recorded). Corrupt map rows in `.cache/map/` are "
        "recomputed.",
        "- **The scheduler** (`lco run --scheduler ADDRESS`): the address must be "
        "`scheme://host:port` (schemes of dask.distributed: tcp, tls, ws, wss, ucx; tcp "
        "when none is given; port 1-65535); the scheduler must answer and have a worker "
        f"within `LCO_SCHEDULER_TIMEOUT` seconds (default {SCHEDULER_TIMEOUT:g}). If every "
        f"worker goes away during the map (none for {NO_WORKER_TIMEOUT:g} s), the run ends "
        "with status 1 and a message saying so; the rows already finished are kept in "
        "`.cache/map/` and a rerun with a worker completes the map.",
    ]


def render() -> str:
    lines = ["# Case-file reference", "",
             "Generated by `python scripts/make_case_reference.py` from the schema in "
             "`lco_continuation/cases/`; do not edit by hand. Unknown keys are errors. "
             "Lists are indexed from 0 in error messages (`simulate.0.speed`)."]
    lines += _rules()
    lines += ["", "## Keys"]
    document(CaseSpec, "", lines, set())
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--check", action="store_true", help="fail if the file is out of date")
    args = p.parse_args(argv)
    text = render()
    if args.check:
        ok = TARGET.exists() and TARGET.read_text() == text
        print("up to date" if ok else f"{TARGET} is out of date")
        return 0 if ok else 1
    TARGET.write_text(text)
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
