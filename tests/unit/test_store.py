"""Run-directory files get the mode the user's umask gives a new file (0666 less the
umask), whatever writer produced them."""
import os
import stat

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from lco_continuation.store import RunDirectory  # noqa: E402


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
def test_files_follow_the_umask(tmp_path, mask):
    old = os.umask(mask)
    try:
        out = RunDirectory(tmp_path)
        fig, _ = plt.subplots()
        written = [out.write_json("a.json", {"x": 1}), out.write_text("b.html", "<p>"),
                   out.save_npz("c.npz", x=np.arange(3)), out.savefig("d.png", fig)]
    finally:
        os.umask(old)
    for p in written:
        assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask, p.name
