"""Scenario parameters: parsing ``--set`` pairs and files, validation errors."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from crs_py.errors import InputError, ParameterError
from crs_py.scenario import PARAMETERS, Scenario

REPO = Path(__file__).resolve().parents[1]


def test_parameters_table_matches_dataclass_fields() -> None:
    assert list(PARAMETERS) == [f.name for f in dataclasses.fields(Scenario)]


def test_defaults_are_valid_and_typed() -> None:
    s = Scenario()
    s.validate()
    assert isinstance(s.clearance_mm, float)
    assert isinstance(s.seed, int)
    assert s.pos_error_mm == (2.0, 0.5, 0.0)
    assert s.steps_per_tick == 4


def test_overrides_parse_each_kind() -> None:
    s = Scenario.from_overrides(
        ["clearance_mm=0.05", "pos_error_mm=1,2.5,0", "fixture_rpy_deg=(0, 5, -90)",
         "seed=42", "control_hz=500", "physics_hz=2000"])
    assert s.clearance_mm == 0.05
    assert s.pos_error_mm == (1.0, 2.5, 0.0)
    assert s.fixture_rpy_deg == (0.0, 5.0, -90.0)
    assert s.seed == 42 and isinstance(s.seed, int)
    assert s.steps_per_tick == 4
    # Untouched values keep the base's.
    base = Scenario.from_overrides(["noise_n=1.5"])
    s2 = Scenario.from_overrides(["friction=0.5"], base=base)
    assert (s2.noise_n, s2.friction) == (1.5, 0.5)
    # Later pairs win.
    assert Scenario.from_overrides(["seed=1", "seed=2"]).seed == 2


def test_constructor_normalises_and_validates() -> None:
    s = Scenario(pos_error_mm=[1, 1, 1], control_hz=100)  # type: ignore[arg-type]
    assert s.pos_error_mm == (1.0, 1.0, 1.0) and isinstance(s.control_hz, float)
    with pytest.raises(ParameterError) as info:
        dataclasses.replace(Scenario(), force_limit_n=0.0)
    assert info.value.key == "force_limit_n"


def test_unknown_key_suggests_nearest_name() -> None:
    with pytest.raises(ParameterError) as info:
        Scenario.from_overrides(["clearence_mm=0.1"])
    assert info.value.key == "clearence_mm"
    assert "did you mean clearance_mm?" in str(info.value)


@pytest.mark.parametrize(
    ("pair", "key", "fragment"),
    [
        ("clearance_mm=-1", "clearance_mm", "> 0"),
        ("clearance_mm=0", "clearance_mm", "> 0"),
        ("clearance_mm=12", "clearance_mm", "< peg_diameter_mm"),
        ("peg_diameter_mm=0", "peg_diameter_mm", "> 0"),
        ("hole_depth_mm=-3", "hole_depth_mm", "> 0"),
        ("chamfer_mm=-0.1", "chamfer_mm", ">= 0"),
        ("chamfer_mm=6", "chamfer_mm", "peg_diameter_mm / 2"),
        ("noise_n=-0.1", "noise_n", ">= 0"),
        ("spike_rate=1.5", "spike_rate", "[0, 1]"),
        ("dropout_rate=-0.01", "dropout_rate", "[0, 1]"),
        ("friction=-1", "friction", ">= 0"),
        ("force_limit_n=0", "force_limit_n", "> 0"),
        ("control_hz=0", "control_hz", "> 0"),
        ("physics_hz=-1000", "physics_hz", "> 0"),
        ("physics_hz=1100", "physics_hz", "multiple of control_hz"),
        ("physics_hz=125", "physics_hz", "multiple of control_hz"),
        ("pos_error_mm=1,-1,0", "pos_error_mm", ">= 0"),
        ("pos_error_mm=1,2", "pos_error_mm", "three numbers"),
        ("fixture_rpy_deg=0,inf,0", "fixture_rpy_deg", "finite"),
        ("noise_n=nan", "noise_n", "finite"),
        ("noise_n=abc", "noise_n", "expected a number"),
        ("seed=1.5", "seed", "integer"),
        ("seed=-1", "seed", "[0, 2**32 - 1]"),
        ("noise_n", "noise_n", "key=value"),
    ],
)
def test_bad_values_name_the_key(pair: str, key: str, fragment: str) -> None:
    with pytest.raises(ParameterError) as info:
        Scenario.from_overrides([pair])
    assert info.value.key == key
    assert fragment in str(info.value)
    assert isinstance(info.value, InputError)


def test_toml_file_round_trip(tmp_path: Path) -> None:
    s = Scenario.from_overrides(["clearance_mm=0.1", "pos_error_mm=3,1,0.5", "seed=9"])
    path = tmp_path / "s.toml"
    path.write_text(s.to_toml(), encoding="utf-8")
    assert Scenario.from_file(path) == s


def test_toml_file_partial_over_base(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text("# a comment\nnoise_n = 1\npos_error_mm = [1, 0, 0]\n", encoding="utf-8")
    s = Scenario.from_file(path, base=Scenario(seed=5))
    assert (s.noise_n, s.pos_error_mm, s.seed) == (1.0, (1.0, 0.0, 0.0), 5)
    assert s.clearance_mm == Scenario().clearance_mm


def test_json_file(tmp_path: Path) -> None:
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"friction": 0.6, "fixture_rpy_deg": [0, 0, 30]}),
                    encoding="utf-8")
    s = Scenario.from_file(path)
    assert (s.friction, s.fixture_rpy_deg) == (0.6, (0.0, 0.0, 30.0))


def test_file_bad_value_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("seed = 3\n\nclearance_mm = -0.5\n", encoding="utf-8")
    with pytest.raises(ParameterError) as info:
        Scenario.from_file(path)
    assert info.value.key == "clearance_mm"
    assert f"{path}:3" in str(info.value)


def test_file_unknown_key_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("noise_n = 0.1\nfrction = 0.2\n", encoding="utf-8")
    with pytest.raises(ParameterError) as info:
        Scenario.from_file(path)
    assert info.value.key == "frction"
    assert f"{path}:2" in str(info.value) and "did you mean friction?" in str(info.value)


def test_file_cross_field_error_names_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("control_hz = 300\nphysics_hz = 1000\n", encoding="utf-8")
    with pytest.raises(ParameterError) as info:
        Scenario.from_file(path)
    assert info.value.key == "physics_hz" and f"{path}:2" in str(info.value)


def test_file_wrong_type(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text('friction = "high"\n', encoding="utf-8")
    with pytest.raises(ParameterError, match="expected a number"):
        Scenario.from_file(path)
    path.write_text("friction = true\n", encoding="utf-8")
    with pytest.raises(ParameterError, match="boolean"):
        Scenario.from_file(path)


def test_file_syntax_error_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("seed = 1\nnoise_n = = 2\n", encoding="utf-8")
    with pytest.raises(InputError) as info:
        Scenario.from_file(path)
    assert str(info.value).startswith(f"{path}:2:")
    jpath = tmp_path / "broken.json"
    jpath.write_text('{"seed": 1,\n "noise_n": }\n', encoding="utf-8")
    with pytest.raises(InputError) as info:
        Scenario.from_file(jpath)
    assert str(info.value).startswith(f"{jpath}:2:")


def test_missing_file_names_it(tmp_path: Path) -> None:
    path = tmp_path / "nope.toml"
    with pytest.raises(InputError, match="nope.toml"):
        Scenario.from_file(path)


def test_file_must_hold_a_table(tmp_path: Path) -> None:
    path = tmp_path / "list.json"
    path.write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(InputError, match="key/value"):
        Scenario.from_file(path)


def test_docs_list_every_parameter() -> None:
    text = (REPO / "docs" / "scenarios.md").read_text(encoding="utf-8")
    for key in PARAMETERS:
        assert f"`{key}`" in text, key


def test_docs_example_file_is_valid(tmp_path: Path) -> None:
    text = (REPO / "docs" / "scenarios.md").read_text(encoding="utf-8")
    start = text.index("```toml\n") + len("```toml\n")
    example = text[start:text.index("```", start)]
    path = tmp_path / "example.toml"
    path.write_text(example, encoding="utf-8")
    s = Scenario.from_file(path)
    assert s != Scenario()


def test_prolog_defaults_are_generated_from_the_one_table() -> None:
    """prolog/scenario_params.pl is prolog_table()'s text (regenerate: make prolog-params),
    and every default is written once, in PARAMETERS: the Scenario's fields take theirs."""
    from crs_py.scenario import PARAMETERS, PROLOG_TABLE, Scenario, prolog_table
    from tests.helpers import REPO

    assert (REPO / "prolog" / PROLOG_TABLE).read_text(encoding="utf-8") == prolog_table(), \
        "prolog/scenario_params.pl is stale: run make prolog-params"
    defaults = Scenario()
    for key, spec in PARAMETERS.items():
        assert getattr(defaults, key) == spec.default, key


def test_docs_table_is_the_code_table() -> None:
    """Each row of docs/scenarios.md's table gives the default and valid range of
    PARAMETERS, and every command's ``--set`` help names every key."""
    from crs_py.scenario import set_help

    text = (REPO / "docs" / "scenarios.md").read_text(encoding="utf-8")
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and cells[0].startswith("`") and cells[0].strip("`") in PARAMETERS:
            rows[cells[0].strip("`")] = cells
    assert set(rows) == set(PARAMETERS)
    for key, spec in PARAMETERS.items():
        default = spec.default
        shown = ", ".join(repr(v) for v in default) if isinstance(default, tuple) else str(default)
        assert rows[key][1] == shown, key
        assert rows[key][3].replace("`", "") == spec.valid, key
        assert key in set_help()
