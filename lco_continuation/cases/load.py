"""Reading a case file: YAML -> :class:`CaseSpec`, every error named by its key path."""
from __future__ import annotations

from pathlib import Path

from pydantic import ValidationError

from .cost import check_cost
from .deck import check_deck, resolve_deck
from .errors import CaseError, cut, excerpt
from .yaml_reader import read_yaml
from .schema import CaseSpec

#: bytes at most of a case file (the cases in cases/ have fewer than 4000; reading the
#: largest allowed takes under a second)
MAX_FILE_BYTES = 256 * 1024


def _path(loc) -> str:
    parts = []
    for p in loc:
        if isinstance(p, int):
            parts.append(str(p))
        elif p in ("function-after", "function-before") or "[" in str(p):
            continue
        else:
            parts.append(cut(str(p)))
    return ".".join(parts) or "(top level)"


def _message(err: ValidationError) -> str:
    lines = []
    for e in err.errors():
        path = _path(e["loc"])
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        elif msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        if "input" in e and e["type"] not in ("extra_forbidden", "missing") \
                and not isinstance(e["input"], dict):
            msg += f" (got {excerpt(e['input'])})"
        lines.append(f"{path}: {msg}")
    return "\n".join(lines)


def parse_case(data, source: str = "<case>") -> CaseSpec:
    """Validate a parsed YAML mapping into a :class:`CaseSpec`; raise :class:`CaseError`."""
    if not isinstance(data, dict):
        raise CaseError(f"{source}: (top level): expected a mapping of case keys, got "
                        f"{type(data).__name__}")
    try:
        spec = CaseSpec.model_validate(data)
    except ValidationError as err:
        raise CaseError(f"{source}:\n{_message(err)}") from None
    if spec.model == "nastran":
        spec = resolve_deck(spec, source)
        try:
            check_deck(spec, source)
        except CaseError as e:
            text = str(e)
            raise CaseError(text if text.startswith(f"{source}:") else f"{source}:\n{text}") from None
    check_cost(spec, source)
    return spec


def load_case(path) -> CaseSpec:
    """Load and validate a YAML case file; raise :class:`CaseError` on any bad input."""
    p = Path(path)
    if not p.is_file():
        raise CaseError(f"{p}: case file not found")
    size = p.stat().st_size
    if size > MAX_FILE_BYTES:
        raise CaseError(f"{p}: the case file has {size} bytes; a case file has at most "
                        f"{MAX_FILE_BYTES} (a few thousand is usual)")
    try:
        text = p.read_text()
    except UnicodeDecodeError:
        raise CaseError(f"{p}: not a text file") from None
    return parse_case(read_yaml(text, str(p)), str(p))
