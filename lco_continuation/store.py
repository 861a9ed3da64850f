"""The run directory: every file is written atomically (temporary file, then rename), so
an interrupted run never leaves a half-written artifact."""
from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        if not np.isfinite(v):
            raise ValueError(f"non-finite number {v} in results: report the reason instead")
        return v
    return obj


def _umask() -> int:
    """The process's file-mode creation mask (read by setting it and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(target: Path, suffix: str = ""):
    """Yield a temporary path beside ``target`` (hidden, ``.<name>.<random>.tmp`` plus
    ``suffix`` where a writer needs an extension, e.g. ".npz"; never ``target``'s own
    suffix alone, so that a file left by a killed run is not taken for a finished one);
    rename it onto ``target`` on success."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp" + suffix,
                               dir=target.parent)
    os.close(fd)
    # mkstemp creates the file readable by its owner only; the artifact gets the mode a
    # plain open() would give it (0666 less the user's umask)
    os.chmod(tmp, 0o666 & ~_umask())
    try:
        yield Path(tmp)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class RunDirectory:
    """Files of one run (``lco run CASE --out DIR``)."""

    def __init__(self, path):
        self.path = Path(path)

    def __truediv__(self, name) -> Path:
        return self.path / name

    def exists(self, name) -> bool:
        return (self.path / name).exists()

    def write_json(self, name, data) -> Path:
        target = self.path / name
        with atomic_path(target) as tmp:
            tmp.write_text(json.dumps(_jsonable(data), indent=1, sort_keys=False) + "\n")
        return target

    def read_json(self, name, default=None):
        p = self.path / name
        if not p.exists():
            return default
        return json.loads(p.read_text())

    def write_text(self, name, text: str) -> Path:
        target = self.path / name
        with atomic_path(target) as tmp:
            tmp.write_text(text)
        return target

    def save_npz(self, name, **arrays) -> Path:
        target = self.path / name
        with atomic_path(target, suffix=".npz") as tmp:
            np.savez(tmp, **arrays)
        return target

    def load_npz(self, name) -> dict:
        with np.load(self.path / name) as z:
            return {k: z[k] for k in z.files}

    def update_npz(self, name, **arrays) -> Path:
        """Merge ``arrays`` into ``name`` (created if absent), atomically."""
        current = self.load_npz(name) if self.exists(name) else {}
        current.update(arrays)
        return self.save_npz(name, **current)

    def savefig(self, name, fig) -> Path:
        """Save a matplotlib figure as PNG atomically and close it."""
        import matplotlib.pyplot as plt
        target = self.path / name
        with atomic_path(target, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=110, format="png")
        plt.close(fig)
        return target
