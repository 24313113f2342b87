"""The generic YAML-to-dataclass loader: every check fails on bad input and passes on good input.

Small schemas defined here keep each check isolated from the vehicle parameters; the shipped files
are covered in ``test_shipped_configs.py``.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Optional

import pytest

from eco_sim.config.loader import (InvalidField, apply_overrides, load, load_yaml, parse,
                                   parse_scalar, reachable_dataclasses, schema_keys)
from eco_sim.errors import ConfigError


@dataclass(frozen=True)
class Tyre:
    radius_m: float = field(metadata={"unit": "m", "min": 0.05, "max": 2.0})
    magic_formula_b: float = field(default=10.0, metadata={"unit": "-", "min": 0.0,
                                                           "min_exclusive": True})


@dataclass(frozen=True)
class Gears:
    ratios: tuple[float, ...] = field(metadata={"unit": "-", "min": 0.0, "min_exclusive": True})
    initial_gear: int = field(default=0, metadata={"min": 0})

    def __post_init__(self):
        if self.initial_gear > len(self.ratios):
            raise InvalidField("initial_gear", self.initial_gear,
                               f"a gear index 0..{len(self.ratios)}")


@dataclass(frozen=True)
class Car:
    tyre: Tyre
    gears: Gears
    name: str = "car"
    model: Literal["transient", "steady"] = "transient"
    top_speed_m_s: Optional[float] = None
    locked: bool = False
    point: tuple[float, float] = (0.0, 0.0)
    map_file: str = field(default="", metadata={"unit": "path"})


@dataclass(frozen=True)
class Run:
    car: Car
    car_overrides: dict[str, Any] = field(default_factory=dict,
                                          metadata={"overrides_of": "car"})
    tags: list[str] = field(default_factory=list)


GOOD_CAR = {"tyre": {"radius_m": 0.2}, "gears": {"ratios": [12, 8, 5.33]}}


def write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


# ------------------------------------------------------------------------------------------------
# types


def test_good_mapping_builds_the_dataclass_with_ints_as_floats():
    car = parse(Car, GOOD_CAR, file="car.yaml")
    assert car.tyre == Tyre(radius_m=0.2)
    assert car.gears.ratios == (12.0, 8.0, 5.33)
    assert all(type(r) is float for r in car.gears.ratios)     # YAML ints become floats
    assert car.model == "transient" and car.top_speed_m_s is None


def test_unknown_key_is_rejected_naming_file_path_value_and_allowed_keys():
    data = {"tyre": {"radius_m": 0.2, "radius": 0.3}, "gears": {"ratios": [1.0]}}
    with pytest.raises(ConfigError, match=r"car\.yaml: field 'tyre\.radius': got 0\.3, expected one "
                                          r"of the keys of Tyre \(radius_m, magic_formula_b\): "
                                          r"'radius' is an unknown key; did you mean 'radius_m'\?"):
        parse(Car, data, file="car.yaml")


def test_missing_required_key_is_rejected():
    with pytest.raises(ConfigError, match=r"car\.yaml: field 'tyre\.radius_m': got nothing \(the key "
                                          r"is missing\), expected a finite number in \[0\.05, 2\] "
                                          r"\[m\] \(required key\)"):
        parse(Car, {"tyre": {}, "gears": {"ratios": [1.0]}}, file="car.yaml")


def test_missing_optional_key_takes_the_default():
    assert parse(Tyre, {"radius_m": 0.3}).magic_formula_b == 10.0


@pytest.mark.parametrize("value, shown", [(True, "True"), ("0.2", "'0.2'"), ([0.2], r"\[0\.2\]"),
                                          (None, "None")])
def test_wrong_type_for_a_float_is_rejected_and_a_bool_is_not_a_number(value, shown):
    with pytest.raises(ConfigError, match=rf"field 'tyre\.radius_m': got {shown}, expected a finite "
                                          r"number"):
        parse(Car, {**GOOD_CAR, "tyre": {"radius_m": value}}, file="car.yaml")


def test_int_field_rejects_floats_and_bools_and_accepts_ints():
    for bad in (1.0, True):
        with pytest.raises(ConfigError, match=r"field 'gears\.initial_gear': got .*expected an integer"):
            parse(Gears, {"ratios": [1.0, 2.0], "initial_gear": bad}, file="g.yaml", path="gears")
    assert parse(Gears, {"ratios": [1.0, 2.0], "initial_gear": 2}).initial_gear == 2


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf"), 10 ** 400])
def test_non_finite_number_is_rejected(value):
    with pytest.raises(ConfigError, match=r"field 'tyre\.radius_m': got .*, expected a finite number"):
        parse(Car, {**GOOD_CAR, "tyre": {"radius_m": value}}, file="car.yaml")


def test_non_finite_element_of_a_tuple_is_rejected_with_its_index():
    with pytest.raises(ConfigError, match=r"field 'gears\.ratios\[1\]': got nan, expected a finite"):
        parse(Car, {**GOOD_CAR, "gears": {"ratios": [1.0, float("nan")]}}, file="car.yaml")


def test_literal_choice():
    assert parse(Car, {**GOOD_CAR, "model": "steady"}).model == "steady"
    with pytest.raises(ConfigError, match=r"field 'model': got 'fast', expected one of 'transient', "
                                          r"'steady'"):
        parse(Car, {**GOOD_CAR, "model": "fast"}, file="car.yaml")


def test_optional_accepts_null_and_a_value():
    assert parse(Car, {**GOOD_CAR, "top_speed_m_s": None}).top_speed_m_s is None
    assert parse(Car, {**GOOD_CAR, "top_speed_m_s": 50}).top_speed_m_s == 50.0
    with pytest.raises(ConfigError, match=r"field 'top_speed_m_s': got 'fast', expected a finite "
                                          r"number or null"):
        parse(Car, {**GOOD_CAR, "top_speed_m_s": "fast"}, file="car.yaml")


def test_bool_and_str_fields_are_strict():
    with pytest.raises(ConfigError, match=r"field 'locked': got 1, expected true or false"):
        parse(Car, {**GOOD_CAR, "locked": 1}, file="car.yaml")
    with pytest.raises(ConfigError, match=r"field 'name': got 5, expected a string"):
        parse(Car, {**GOOD_CAR, "name": 5}, file="car.yaml")
    assert parse(Car, {**GOOD_CAR, "locked": True, "name": "x"}).locked is True


def test_fixed_length_tuple():
    assert parse(Car, {**GOOD_CAR, "point": [1, 2]}).point == (1.0, 2.0)
    with pytest.raises(ConfigError, match=r"field 'point': got \[1, 2, 3\], expected a list of 2 items"):
        parse(Car, {**GOOD_CAR, "point": [1, 2, 3]}, file="car.yaml")
    with pytest.raises(ConfigError, match=r"field 'point': got 'ab', expected a list of 2 items"):
        parse(Car, {**GOOD_CAR, "point": "ab"}, file="car.yaml")


def test_list_field_gives_a_list():
    run = parse(Run, {"car": GOOD_CAR, "tags": ["a", "b"]})
    assert run.tags == ["a", "b"]


def test_nested_value_must_be_a_mapping():
    with pytest.raises(ConfigError, match=r"field 'tyre': got 3, expected a mapping of Tyre keys"):
        parse(Car, {**GOOD_CAR, "tyre": 3}, file="car.yaml")


# ------------------------------------------------------------------------------------------------
# ranges


@pytest.mark.parametrize("value", [0.05, 0.2, 2.0, 2])
def test_inclusive_range_accepts_its_bounds(value):
    assert parse(Tyre, {"radius_m": value}).radius_m == value


@pytest.mark.parametrize("value", [0.0499, 2.0001, -1])
def test_inclusive_range_rejects_outside(value):
    with pytest.raises(ConfigError, match=rf"field 'radius_m': got {value}, expected a number in "
                                          r"\[0\.05, 2\] \[m\]"):
        parse(Tyre, {"radius_m": value}, file="tyre.yaml")


def test_exclusive_minimum_rejects_the_bound_and_accepts_just_above():
    with pytest.raises(ConfigError, match=r"field 'magic_formula_b': got 0, expected a number > 0"):
        parse(Tyre, {"radius_m": 0.2, "magic_formula_b": 0}, file="tyre.yaml")
    assert parse(Tyre, {"radius_m": 0.2, "magic_formula_b": 1e-9}).magic_formula_b == 1e-9


def test_range_applies_to_every_tuple_element():
    with pytest.raises(ConfigError, match=r"field 'gears\.ratios\[2\]': got -1, expected a number > 0"):
        parse(Car, {**GOOD_CAR, "gears": {"ratios": [3, 2, -1]}}, file="car.yaml")


def test_post_init_check_is_reported_with_file_and_field():
    with pytest.raises(ConfigError, match=r"car\.yaml: field 'gears\.initial_gear': got 4, expected "
                                          r"a gear index 0\.\.3"):
        parse(Car, {**GOOD_CAR, "gears": {"ratios": [3, 2, 1], "initial_gear": 4}}, file="car.yaml")


def test_config_error_raised_by_a_dataclass_is_re_aimed_at_the_file():
    @dataclass(frozen=True)
    class Checked:
        a: float = 1.0

        def __post_init__(self):
            if self.a > 5:
                raise ConfigError("Checked", "a", self.a, "at most 5")

    with pytest.raises(ConfigError, match=r"^f\.yaml: field 'sub\.a': got 6\.0, expected at most 5$"):
        parse(Checked, {"a": 6}, file="f.yaml", path="sub")


# ------------------------------------------------------------------------------------------------
# YAML files: lines, syntax, duplicates, YAML 1.2 numbers


def test_errors_from_a_file_name_the_file_and_line(tmp_path):
    f = write(tmp_path / "car.yaml", "tyre:\n  radius_m: 0.2\ngears:\n  ratios: [1, 2]\n"
                                     "  initial_gaer: 1\n")
    with pytest.raises(ConfigError, match=r"car\.yaml:5: field 'gears\.initial_gaer': got 1, "
                                          r"expected one of the keys of Gears"):
        load(Car, f)


def test_yaml_syntax_error_gives_file_and_line(tmp_path):
    f = write(tmp_path / "car.yaml", "tyre:\n  radius_m: 0.2\n gears: [1\n")
    with pytest.raises(ConfigError, match=r"car\.yaml:3: field '\(YAML syntax\)': got 'gears: \[1', "
                                          r"expected valid YAML \(.* at line 3, column \d+\)") as e:
        load(Car, f)
    assert e.value.file.endswith("car.yaml:3")


def test_duplicate_key_is_an_error(tmp_path):
    f = write(tmp_path / "tyre.yaml", "radius_m: 0.2\nradius_m: 0.3\n")
    with pytest.raises(ConfigError, match=r"tyre\.yaml:2: field 'radius_m': got 'radius_m', expected "
                                          r"each key once in a mapping \(already given at line 1\)"):
        load(Tyre, f)


def test_exponent_without_a_dot_is_a_number_as_in_yaml_1_2(tmp_path):
    f = write(tmp_path / "tyre.yaml", "radius_m: 2e-1\nmagic_formula_b: 1E+1\n")
    tyre = load(Tyre, f)
    assert tyre.radius_m == 0.2 and tyre.magic_formula_b == 10.0


def test_yaml_nan_is_rejected_in_a_file(tmp_path):
    f = write(tmp_path / "tyre.yaml", "radius_m: .nan\n")
    with pytest.raises(ConfigError, match=r"tyre\.yaml:1: field 'radius_m': got nan, expected a "
                                          r"finite number"):
        load(Tyre, f)


def test_empty_file_and_top_level_list_are_rejected(tmp_path):
    with pytest.raises(ConfigError, match=r"empty\.yaml: field '\(top level\)': got None, expected a "
                                          r"mapping of Tyre keys"):
        load(Tyre, write(tmp_path / "empty.yaml", ""))
    with pytest.raises(ConfigError, match=r"list\.yaml: field '\(top level\)': got \[1, 2\]"):
        load(Tyre, write(tmp_path / "list.yaml", "[1, 2]\n"))


def test_missing_top_level_file_is_a_config_error(tmp_path):
    with pytest.raises(ConfigError, match=r"nope\.yaml: field '\(file\)': got '.*nope\.yaml', "
                                          r"expected an existing file"):
        load(Tyre, tmp_path / "nope.yaml")


def test_json_syntax_error_gives_line(tmp_path):
    f = write(tmp_path / "m.json", '{"a": 1,\n "b": }\n')
    with pytest.raises(ConfigError, match=r"m\.json:2: field '\(JSON syntax\)'.*expected valid JSON"):
        load_yaml(f)


def test_yaml_tags_that_build_python_objects_are_refused(tmp_path):
    f = write(tmp_path / "evil.yaml", "radius_m: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(ConfigError, match=r"evil\.yaml:1: field '\(YAML syntax\)'.*expected valid YAML"):
        load(Tyre, f)


# ------------------------------------------------------------------------------------------------
# file references


def test_nested_dataclass_may_be_a_relative_file_reference(tmp_path):
    write(tmp_path / "parts" / "tyre.yaml", "radius_m: 0.31\n")
    write(tmp_path / "cars" / "car.yaml",
          "tyre: ../parts/tyre.yaml\ngears:\n  ratios: [3, 2]\n")
    car = load(Car, tmp_path / "cars" / "car.yaml")
    assert car.tyre.radius_m == 0.31


def test_missing_reference_names_the_referencing_file_and_field(tmp_path):
    f = write(tmp_path / "cars" / "car.yaml", "tyre: ../parts/nope.yaml\ngears:\n  ratios: [3, 2]\n")
    with pytest.raises(ConfigError, match=r"cars[/\\]car\.yaml:1: field 'tyre': got "
                                          r"'\.\./parts/nope\.yaml', expected the path of an existing "
                                          r"file holding Tyre, relative to the referencing file's "
                                          r"folder \(.*nope\.yaml does not exist\)"):
        load(Car, f)


def test_error_inside_a_referenced_file_names_that_file(tmp_path):
    write(tmp_path / "tyre.yaml", "radius_m: 0.2\nwidth_m: 0.2\n")
    f = write(tmp_path / "car.yaml", "tyre: tyre.yaml\ngears:\n  ratios: [3, 2]\n")
    with pytest.raises(ConfigError, match=r"tyre\.yaml:2: field 'tyre\.width_m': got 0\.2"):
        load(Car, f)


def test_reference_cycle_is_an_error(tmp_path):
    @dataclass(frozen=True)
    class Node:
        child: Optional["Node"] = None

    globals()["Node"] = Node   # let get_type_hints resolve the forward reference
    try:
        write(tmp_path / "a.yaml", "child: b.yaml\n")
        write(tmp_path / "b.yaml", "child: a.yaml\n")
        with pytest.raises(ConfigError, match=r"field 'child\.child(\.child)*': got '[ab]\.yaml', "
                                              r"expected a file reference without a cycle"):
            load(Node, tmp_path / "a.yaml")
    finally:
        del globals()["Node"]


def test_path_field_is_resolved_relative_to_its_file_and_must_exist(tmp_path):
    write(tmp_path / "data" / "map.json", "{}")
    f = write(tmp_path / "car.yaml", "tyre: {radius_m: 0.2}\ngears: {ratios: [1]}\n"
                                     "map_file: data/map.json\n")
    car = load(Car, f)
    assert Path(car.map_file) == tmp_path / "data" / "map.json"
    write(f, "tyre: {radius_m: 0.2}\ngears: {ratios: [1]}\nmap_file: data/none.json\n")
    with pytest.raises(ConfigError, match=r"car\.yaml:3: field 'map_file': got 'data/none\.json', "
                                          r"expected the path of an existing file"):
        load(Car, f)


def test_extends_takes_a_base_file_and_changes_some_keys(tmp_path):
    write(tmp_path / "base.yaml", "tyre: tyre.yaml\ngears:\n  ratios: [3, 2]\n  initial_gear: 1\n")
    write(tmp_path / "tyre.yaml", "radius_m: 0.3\nmagic_formula_b: 12\n")
    f = write(tmp_path / "sub" / "car.yaml",
              "extends: ../base.yaml\ntyre:\n  radius_m: 0.25\ngears:\n  ratios: [4, 3, 2]\n")
    car = load(Car, f)
    assert car.tyre == Tyre(radius_m=0.25, magic_formula_b=12.0)   # merged into the referenced tyre
    assert car.gears == Gears(ratios=(4.0, 3.0, 2.0), initial_gear=1)


def test_error_in_an_extends_overlay_names_the_overlay_file(tmp_path):
    write(tmp_path / "base.yaml", "tyre: {radius_m: 0.3}\ngears: {ratios: [3, 2]}\n")
    f = write(tmp_path / "car.yaml", "extends: base.yaml\ntyre:\n  radius_m: 9\n")
    with pytest.raises(ConfigError, match=r"car\.yaml:3: field 'tyre\.radius_m': got 9"):
        load(Car, f)
    write(f, "extends: nope.yaml\n")
    with pytest.raises(ConfigError, match=r"car\.yaml:1: field 'extends': got 'nope\.yaml', expected "
                                          r"the path of an existing file holding Car"):
        load(Car, f)


# ------------------------------------------------------------------------------------------------
# overrides


def test_override_sets_a_nested_value_with_yaml_scalar_rules():
    out = apply_overrides(GOOD_CAR, ["tyre.radius_m=0.3", "gears.ratios=[4, 3]", "locked=true",
                                     "name=fast car", "gears.ratios[1]=2.5e0"], Car)
    car = parse(Car, out)
    assert car.tyre.radius_m == 0.3 and car.gears.ratios == (4.0, 2.5)
    assert car.locked is True and car.name == "fast car"
    assert GOOD_CAR["tyre"]["radius_m"] == 0.2        # the input mapping is not changed


def test_override_of_a_key_not_in_the_schema_is_rejected():
    with pytest.raises(ConfigError, match=r"--set tyre\.raduis_m=0\.3: field 'tyre\.raduis_m': got "
                                          r"0\.3, expected one of the keys of Tyre .*did you mean "
                                          r"'radius_m'\?"):
        apply_overrides(GOOD_CAR, ["tyre.raduis_m=0.3"], Car)
    with pytest.raises(ConfigError, match=r"field 'tyre\.radius_m\.x': got 1, expected a path that "
                                          r"ends at 'tyre\.radius_m'"):
        apply_overrides(GOOD_CAR, ["tyre.radius_m.x=1"], Car)
    with pytest.raises(ConfigError, match=r"field 'gears\.ratios\[5\]': got 1, expected an index "
                                          r"below 3"):
        apply_overrides(GOOD_CAR, ["gears.ratios[5]=1"], Car)


def test_override_without_equals_or_value_is_rejected():
    with pytest.raises(ConfigError, match=r"field 'tyre\.radius_m': got 'tyre\.radius_m', expected an "
                                          r"override of the form key\.path=value"):
        apply_overrides(GOOD_CAR, ["tyre.radius_m"], Car)
    with pytest.raises(ConfigError, match=r"field 'tyre\.radius_m': got '', expected a value after"):
        apply_overrides(GOOD_CAR, ["tyre.radius_m="], Car)


def test_overridden_value_is_validated_and_its_error_names_the_override():
    out = apply_overrides(GOOD_CAR, ["tyre.radius_m=fast"], Car)
    with pytest.raises(ConfigError, match=r"^--set tyre\.radius_m=fast: field 'tyre\.radius_m': got "
                                          r"'fast', expected a finite number"):
        parse(Car, out)


def test_override_through_a_file_reference(tmp_path):
    write(tmp_path / "tyre.yaml", "radius_m: 0.31\n")
    f = write(tmp_path / "car.yaml", "tyre: tyre.yaml\ngears:\n  ratios: [3, 2]\n")
    car = load(Car, f, ["tyre.magic_formula_b=8"])
    assert car.tyre == Tyre(radius_m=0.31, magic_formula_b=8.0)
    assert (tmp_path / "tyre.yaml").read_text() == "radius_m: 0.31\n"


def test_declared_overrides_in_the_file_apply_before_command_line_overrides(tmp_path):
    f = write(tmp_path / "run.yaml",
              "car:\n  tyre: {radius_m: 0.2}\n  gears: {ratios: [3, 2]}\n"
              "car_overrides:\n  tyre.radius_m: 0.4\n  name: from file\n")
    run = load(Run, f)
    assert run.car.tyre.radius_m == 0.4 and run.car.name == "from file"
    assert run.car_overrides == {"tyre.radius_m": 0.4, "name": "from file"}
    assert load(Run, f, ["car.tyre.radius_m=0.5"]).car.tyre.radius_m == 0.5


def test_declared_override_of_a_missing_key_names_file_and_line(tmp_path):
    f = write(tmp_path / "run.yaml",
              "car:\n  tyre: {radius_m: 0.2}\n  gears: {ratios: [3, 2]}\n"
              "car_overrides:\n  tyre.width_m: 0.4\n")
    with pytest.raises(ConfigError, match=r"run\.yaml:5 \(car_overrides: 'tyre\.width_m'\): field "
                                          r"'car\.tyre\.width_m': got 0\.4, expected one of the keys"):
        load(Run, f)


def test_parse_scalar_follows_yaml_rules():
    assert parse_scalar("1200") == 1200 and type(parse_scalar("1200")) is int
    assert parse_scalar("1.2e3") == 1200.0 and parse_scalar("1e-3") == 0.001
    assert parse_scalar("true") is True and parse_scalar("null") is None
    assert parse_scalar("[1, 2.5]") == [1, 2.5] and parse_scalar("abc") == "abc"


# ------------------------------------------------------------------------------------------------
# introspection


def test_reachable_dataclasses_and_schema_keys():
    assert reachable_dataclasses(Run) == [Run, Car, Tyre, Gears]
    keys = {k: d for k, d, _ in schema_keys(Car)}
    assert keys["tyre.radius_m"] == "a finite number in [0.05, 2] [m]"
    assert "gears.ratios" in keys and "tyre" not in keys


def test_unsupported_annotation_is_a_programming_error():
    @dataclass(frozen=True)
    class Odd:
        s: set = dataclasses.field(default_factory=set)

    with pytest.raises(TypeError, match="not supported by the config loader"):
        parse(Odd, {"s": [1]})


def test_overrides_as_a_mapping_of_parsed_values():
    out = apply_overrides(GOOD_CAR, {"tyre.radius_m": 0.4, "gears.initial_gear": 2}, Car)
    assert parse(Car, out).gears.initial_gear == 2
    with pytest.raises(ConfigError, match=r"override tyre\.width_m=0\.4: field 'tyre\.width_m': got "
                                          r"0\.4, expected one of the keys of Tyre"):
        apply_overrides(GOOD_CAR, {"tyre.width_m": 0.4}, Car)
