"""Bad input: each malformed case (each a different fault) exits with status 2 from both
``lco check`` and ``lco run``, the message names the key path, there is no traceback
and nothing is written. Run through the real CLI entry point."""
import copy

import pytest
import yaml

from lco_continuation.cli import main

WING = {
    "name": "bad_input_wing",
    "structure": {
        "material": {"youngs_modulus": 72e9, "density": 2800.0, "poisson": 0.33},
        "thickness": 0.006,
        "planform": {"root_chord": 0.5, "tip_chord": 0.25, "semi_span": 0.8, "le_sweep_deg": 30.0},
        "control_surface": {"span_start": 0.3, "span_end": 0.8, "chord_fraction": 0.25},
        "mesh": {"chordwise": 6, "spanwise": 8},
        "n_modes": 8,
    },
    "hinge": {"stiffness": 3000.0, "freeplay_deg": 0.125, "stiffness_ratio": 0.0},
    "flight": {"mach": 0.7, "density": 1.23, "speeds": {"start": 10.0, "stop": 250.0, "step": 10.0}},
    "simulate": [{"speed": 160.0, "theta0_over_delta": 1.0, "duration": 1.0}],
    "map": {"speeds": {"start": 20.0, "stop": 100.0, "step": 40.0}, "theta0_over_delta": [1.0, 2.0]},
}


def _set(path, value):
    def edit(d):
        *head, last = path.split(".")
        node = d
        for p in head:
            node = node[int(p)] if isinstance(node, list) else node[p]
        if value is _DELETE:
            del node[last]
        else:
            node[last] = value
    return edit


_DELETE = object()

VARIANTS = [
    # (id, edit, text the message must contain)
    ("unknown_top", _set("colour", "red"), "colour: unknown key"),
    ("unknown_nested", _set("hinge.gap", 1.0), "hinge.gap: unknown key"),
    ("unknown_deep", _set("structure.planform.twist", 2.0), "structure.planform.twist: unknown key"),
    ("missing_name", _set("name", _DELETE), "name: Field required"),
    ("missing_flight", _set("flight", _DELETE), "flight: Field required"),
    ("missing_mach", _set("flight.mach", _DELETE), "flight.mach: Field required"),
    ("missing_speeds", _set("flight.speeds", _DELETE), "flight.speeds: Field required"),
    ("missing_hinge", _set("hinge", _DELETE), "hinge: required"),
    ("missing_planform", _set("structure.planform", _DELETE), "structure.planform: Field required"),
    ("text_stiffness", _set("hinge.stiffness", "stiff"), "hinge.stiffness"),
    ("quoted_number", _set("hinge.stiffness", "3000"), "hinge.stiffness"),
    ("negative_stiffness", _set("hinge.stiffness", -1.0), "hinge.stiffness"),
    ("negative_freeplay", _set("hinge.freeplay_deg", -0.1), "hinge.freeplay_deg"),
    ("ratio_above_one", _set("hinge.stiffness_ratio", 1.5), "hinge.stiffness_ratio"),
    ("supersonic", _set("flight.mach", 1.3), "flight.mach"),
    ("zero_density", _set("flight.density", 0.0), "flight.density"),
    ("list_density", _set("flight.density", [1.2]), "flight.density"),
    ("reversed_speeds", _set("flight.speeds.stop", 5.0), "flight.speeds"),
    ("zero_step", _set("flight.speeds.step", 0.0), "flight.speeds.step"),
    ("negative_thickness", _set("structure.thickness", -0.006), "structure.thickness"),
    ("text_thickness", _set("structure.thickness", "6 mm"), "structure.thickness"),
    ("poisson_half", _set("structure.material.poisson", 0.5), "structure.material.poisson"),
    ("negative_modulus", _set("structure.material.youngs_modulus", -1.0), "structure.material.youngs_modulus"),
    ("cs_outside_span", _set("structure.control_surface.span_end", 1.4), "structure.control_surface.span_end"),
    ("cs_reversed", _set("structure.control_surface.span_start", 0.9), "structure.control_surface"),
    ("cs_chord_one", _set("structure.control_surface.chord_fraction", 1.0), "structure.control_surface.chord_fraction"),
    ("mesh_zero", _set("structure.mesh.spanwise", 0), "structure.mesh.spanwise"),
    ("mesh_float", _set("structure.mesh.chordwise", 6.5), "structure.mesh.chordwise"),
    ("modes_text", _set("structure.n_modes", "eight"), "structure.n_modes"),
    ("sweep_too_large", _set("structure.planform.le_sweep_deg", 89.0), "structure.planform.le_sweep_deg"),
    ("model_unknown", _set("model", "aircraft"), "model"),
    ("sim_missing_speed", _set("simulate.0.speed", _DELETE), "simulate.0.speed: Field required"),
    ("sim_unknown_key", _set("simulate.0.speeed", 1.0), "simulate.0.speeed: unknown key"),
    ("sim_not_list", _set("simulate", {"speed": 1.0}), "simulate"),
    ("map_empty_ics", _set("map.theta0_over_delta", []), "map.theta0_over_delta"),
    ("map_text_ic", _set("map.theta0_over_delta", [1.0, "two"]), "map.theta0_over_delta.1"),
    ("aero_method", _set("aero", {"method": "panel"}), "aero.method"),
    ("aero_k_unsorted", _set("aero", {"reduced_frequencies": [0.0, 0.5, 0.2, 1.0]}), "aero"),
    ("aero_k_no_zero", _set("aero", {"reduced_frequencies": [0.1, 0.2, 0.5, 1.0]}), "aero"),
    ("rfa_lags_mismatch", _set("rfa", {"n_lags": 2, "lag_roots": [-0.1]}), "rfa"),
    ("rfa_positive_root", _set("rfa", {"n_lags": 1, "lag_roots": [0.3]}), "rfa"),
    ("aero_k_margin_below_1", _set("aero", {"k_margin": 0.5}), "aero.k_margin"),
    ("aero_k_table_unknown", _set("aero", {"k_table": "fine"}), "aero.k_table"),
    ("rfa_normalization_unknown", _set("rfa", {"normalization": "max"}), "rfa.normalization"),
    ("rfa_k_max_negative", _set("rfa", {"k_max": -1.0}), "rfa.k_max"),
    ("theodorsen_on_wing", _set("aero", {"method": "theodorsen"}), "aero.method"),
    ("bad_name", _set("name", "two words"), "name"),
    # ranges: stop is the last value; start > stop and a step beyond the range are errors
    ("flight_step_beyond_range", _set("flight.speeds.step", 500.0), "flight.speeds: step (500) is larger"),
    ("map_reversed", _set("map.speeds", {"start": 100.0, "stop": 20.0, "step": 10.0}), "map.speeds: start (100) must not exceed stop"),
    ("map_step_beyond_range", _set("map.speeds.step", 90.0), "map.speeds: step (90) is larger"),
    ("sweep_reversed", _set("flutter", {"hinge_sweep": {"start": 1e4, "stop": 1.0}}), "flutter.hinge_sweep: stop (1) must be greater"),
    ("sweep_count_float", _set("flutter", {"hinge_sweep": {"count": 1e9}}), "flutter.hinge_sweep.count"),
    ("parameter_range_reversed", _set("branches", {"parameter": "freeplay", "parameter_range": [2.0, 0.1]}), "branches: parameter_range: expected [min, max]"),
    # sizes: estimated from the case, refused above the case's limits
    ("mesh_huge", _set("structure.mesh", {"chordwise": 10000, "spanwise": 10000}), "structure.mesh: finite-element degrees of freedom: about 3.001e+08, more than the limit 6e+04 (limits.fe_dofs"),
    ("boxes_huge", _set("aero", {"chordwise_boxes": 100000, "spanwise_boxes": 100000}), "limits.aero_boxes"),
    ("aic_too_large", _set("aero", {"chordwise_boxes": 60, "control_surface_chordwise_boxes": 20, "spanwise_boxes": 60}), "aero (boxes and reduced_frequencies): AIC entries (boxes^2 x k): about 2.765e+08, more than the limit 5e+07 (limits.aic_entries"),
    ("map_duration_huge", _set("map.duration", 1e12), "map.speeds, map.theta0_over_delta, map.duration: time-response samples: about 1.2e+17"),
    ("map_step_tiny", _set("map.speeds.step", 1e-9), "map.speeds, map.theta0_over_delta: time responses: about 1.6e+11, more than the limit 2e+04 (limits.responses"),
    ("flight_step_tiny", _set("flight.speeds.step", 1e-9), "flight.speeds: flight speeds: about 2.4e+11, more than the limit 1e+04 (limits.speeds"),
    ("sweep_count_huge", _set("flutter", {"hinge_sweep": {"count": 1000000000}}), "flutter.hinge_sweep.count, flight.speeds: flutter eigenproblems: about 2.5e+10, more than the limit 1e+06"),
    ("seed_duration_huge", _set("branches", {"seeds": [{"speed": 100.0, "theta0_over_delta": 2.0, "duration": 1e12}]}),
     "branches.seeds.0.duration: time-response samples: about 2e+16, more than the limit 1e+08 (limits.time_samples"),
    ("seed_speed_outside", _set("branches", {"seeds": [{"speed": 400.0, "theta0_over_delta": 2.0}]}),
     "branches.seeds.0.speed: 400 m/s is outside flight.speeds (10-250 m/s)"),
    ("simulate_duration_huge", _set("simulate.0.duration", 1e12), "simulate.0.duration: time-response samples: about 2e+16, more than the limit 1e+08 (limits.time_samples"),
    ("simulate_memory", _set("simulate.0.duration", 3000.0), "simulate: expected peak memory (GiB, a stored time response): about 43.22, more than the limit 8 (limits.memory_gib"),
    ("map_too_many_responses", _set("map.theta0_over_delta", [0.001 * i for i in range(1, 7001)]), "map.speeds, map.theta0_over_delta: time responses: about 2.1e+04, more than the limit 2e+04"),
    ("limits_unknown", _set("limits", {"fe_dof": 10}), "limits.fe_dof: unknown key"),
    ("limits_zero", _set("limits", {"fe_dofs": 0}), "limits.fe_dofs"),
    ("limits_below_case", _set("limits", {"speeds": 10}), "flight.speeds: flight speeds: about 25, more than the limit 10 (limits.speeds"),
]


def _write(tmp_path, data, text=None):
    p = tmp_path / "case.yaml"
    p.write_text(text if text is not None else yaml.safe_dump(data))
    return p


def _check_rejected(capsys, tmp_path, case_path, must_contain):
    out = tmp_path / "out"
    rc = main(["run", str(case_path), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert must_contain in err, err
    assert "Traceback" not in err
    assert not out.exists(), "bad input must write nothing"
    assert main(["check", str(case_path)]) == 2
    err = capsys.readouterr().err
    assert must_contain in err and "Traceback" not in err, err
    assert len(err) < 2000, "the message quotes excerpts, not whole values"


def test_base_case_is_valid(tmp_path):
    assert main(["check", str(_write(tmp_path, WING))]) == 0


@pytest.mark.parametrize("name, edit, must_contain", VARIANTS, ids=[v[0] for v in VARIANTS])
def test_malformed_case(name, edit, must_contain, tmp_path, capsys):
    data = copy.deepcopy(WING)
    edit(data)
    _check_rejected(capsys, tmp_path, _write(tmp_path, data), must_contain)


def alias_bomb(levels=9, width=9) -> str:
    """A "billion laughs" list, anchors and all (about ``width ** levels`` numbers)."""
    items = ["&l0 [" + ", ".join(["1.0"] * width) + "]"]
    items += [f"&l{i} [" + ", ".join([f"*l{i - 1}"] * width) + "]" for i in range(1, levels)]
    return "[" + ", ".join(items) + "]"


_BASE_TEXT = yaml.safe_dump(WING, sort_keys=False)

TEXT_VARIANTS = [
    ("broken_brace", "name: x\nhinge: {stiffness: 3000\n", "broken YAML at line"),
    ("top_level_list", "- just\n- a list\n", "expected a mapping"),
    ("empty_file", "", "expected a mapping"),
    ("tab_indent", "name: x\n\tflight: 1\n", "broken YAML"),
    ("duplicate_nested_key", _BASE_TEXT.replace("  freeplay_deg: 0.125\n", "  freeplay_deg: 0.125\n  freeplay_deg: 0.5\n"),
     "hinge.freeplay_deg: duplicate key at line"),
    ("duplicate_top_key", _BASE_TEXT + "name: second_name\n", "name: duplicate key at line"),
    ("alias_bomb", _BASE_TEXT.replace("theta0_over_delta:\n  - 1.0\n  - 2.0\n", f"theta0_over_delta: {alias_bomb()}\n"),
     "map.theta0_over_delta.5: holds more than 100000 values with its YAML aliases expanded"),
    ("too_many_values", _BASE_TEXT + "extra: [" + ",".join(["1"] * 100001) + "]\n", "extra: holds more than 100000 values"),
    ("recursive_alias", _BASE_TEXT + "colours: &c [1, *c]\n", "colours.1: recursive YAML alias"),
    ("nested_too_deep", _BASE_TEXT + "deep: " + "[" * 40 + "]" * 40 + "\n", "nested more than 32 levels deep"),
    ("file_too_large", _BASE_TEXT + "#" * (256 * 1024) + "\n", "bytes; a case file has at most 262144"),
]


@pytest.mark.parametrize("text, must_contain", [v[1:] for v in TEXT_VARIANTS], ids=[v[0] for v in TEXT_VARIANTS])
def test_malformed_yaml(text, must_contain, tmp_path, capsys):
    _check_rejected(capsys, tmp_path, _write(tmp_path, None, text), must_contain)


def test_not_text(tmp_path, capsys):
    p = tmp_path / "case.yaml"
    p.write_bytes(b"name: \xff\xfe\x00x\n")
    _check_rejected(capsys, tmp_path, p, "not a text file")


def test_every_fault_is_different():
    """The malformed cases above are each a different fault: at least 40, no repeats."""
    ids = [v[0] for v in VARIANTS] + [v[0] for v in TEXT_VARIANTS]
    assert len(ids) == len(set(ids)) >= 40
    edits = [repr(v[1].__closure__[0].cell_contents) + repr(v[1].__closure__[1].cell_contents)
             for v in VARIANTS]
    assert len(set(edits)) == len(edits)


def test_missing_file(tmp_path, capsys):
    _check_rejected(capsys, tmp_path, tmp_path / "nope.yaml", "case file not found")


def test_bad_arguments(tmp_path, capsys):
    case = _write(tmp_path, WING)
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out), "--only", "flutterr"]) == 2
    assert "--only" in capsys.readouterr().err
    assert main(["run", str(case), "--out", str(out), "--workers", "0"]) == 2
    assert main(["run", str(case), "--out", str(out), "--workers", "100000"]) == 2
    assert "--workers: expected a whole number from 1 to" in capsys.readouterr().err
    assert main(["run", str(case)]) == 2          # --out missing
    assert main(["frobnicate"]) == 2
    assert not out.exists()
