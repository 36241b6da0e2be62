"""Every class of problem-file error is an InputError naming the file, key and value."""

from __future__ import annotations

import math

import pytest

from aeroshear.errors import InputError
from aeroshear.problem import load_problem, parse_problem

FILE = "case.toml"


def _set(data: dict, dotted: str, value: object) -> dict:
    *tables, name = dotted.split(".")
    node = data
    for table in tables:
        node = node.setdefault(table, {})
    node[name] = value
    return data


def _delete(data: dict, dotted: str) -> dict:
    *tables, name = dotted.split(".")
    node = data
    for table in tables:
        node = node[table]
    del node[name]
    return data


def expect_error(data: dict, key: str, value: object = None, *fragments: str) -> InputError:
    """parse_problem fails with an InputError that names FILE, ``key`` and ``value``."""
    with pytest.raises(InputError) as info:
        parse_problem(data, source=FILE)
    err = info.value
    message = str(err)
    assert FILE in message
    assert f"'{key}'" in message, message
    assert err.key == key, message
    if value is not None:
        assert repr(value) in message, message
        assert err.value == value or (isinstance(value, float) and math.isnan(value))
    for fragment in fragments:
        assert fragment in message, message
    return err


# -- unknown keys --------------------------------------------------------------------
@pytest.mark.parametrize(
    ("base", "dotted", "suggestion"),
    [
        ("nondim", "wing.sweap", "sweep"),
        ("nondim", "wing.aspectratio", "aspect_ratio"),
        ("beam", "structure.ei", "EI"),
        ("plate", "structure.youngs_modulos", "youngs_modulus"),
        ("beam", "flow.airsped", "airspeed"),
        ("nondim", "aero.lift_slop", "lift_slope"),
        ("nondim", "analysis.rnu", "run"),
        ("nondim", "nmae", "name"),
    ],
)
def test_unknown_key_suggests_nearest(bases, base, dotted, suggestion):
    data = _set(bases[base], dotted, 0.3)
    name = dotted.rpartition(".")[2]
    expect_error(data, dotted, 0.3, f"unknown key '{dotted}'", f"did you mean '{suggestion}'?")
    assert name


def test_unknown_key_message_matches_the_contract(nondim):
    err = expect_error(_set(nondim, "wing.sweap", 0.3), "wing.sweap", 0.3)
    assert "unknown key 'wing.sweap'; did you mean 'sweep'?" in str(err)


def test_unknown_table_suggests_nearest(nondim):
    nondim["strucure"] = {"poisson": 0.3}
    expect_error(nondim, "strucure", {"poisson": 0.3}, "unknown table 'strucure'",
                 "did you mean 'structure'?")


def test_unknown_subtable(nondim):
    nondim["wing"]["extra"] = {"a": 1}
    expect_error(nondim, "wing.extra", {"a": 1}, "unknown table 'wing.extra'")


def test_unknown_key_without_close_match(nondim):
    err = expect_error(_set(nondim, "flow.zzzzzz", 1), "flow.zzzzzz", 1, "unknown key")
    assert "did you mean" not in str(err)


def test_table_must_be_a_table(nondim):
    nondim["flow"] = 3
    expect_error(nondim, "flow", 3, "expected a table [flow]")


def test_top_level_must_be_a_mapping():
    with pytest.raises(InputError, match="table of keys"):
        parse_problem([1, 2], source=FILE)  # type: ignore[arg-type]


# -- wrong type ---------------------------------------------------------------------
@pytest.mark.parametrize(
    ("base", "dotted", "value", "fragment"),
    [
        ("nondim", "wing.sweep", True, "expected an angle"),
        ("nondim", "wing.aspect_ratio", [10], "expected a dimensionless number"),
        ("beam", "wing.semi_span", {"value": 3}, "expected a length"),
        ("nondim", "aero.compressible", 1, "TOML boolean"),
        ("nondim", "aero.compressible", "true", "TOML boolean"),
        ("nondim", "analysis.nodes", 3.5, "TOML integer"),
        ("nondim", "analysis.nodes", 40.0, "TOML integer"),
        ("nondim", "analysis.roots", True, "TOML integer"),
        ("nondim", "analysis.output_points", "51", "TOML integer"),
        ("nondim", "analysis.backend", 1, "expected a string"),
        ("nondim", "analysis.run", "divergence", "expected a list"),
        ("nondim", "analysis.run", ["divergence", 3], "expected analysis names"),
        ("nondim", "structure.model", ["plate"], "expected a string"),
        ("nondim", "name", 42, "expected a string"),
        ("nondim", "description", ["x"], "expected a string"),
        ("nondim", "aero.lift_slope", False, "lift slope"),
    ],
)
def test_wrong_type(bases, base, dotted, value, fragment):
    expect_error(_set(bases[base], dotted, value), dotted, value, fragment)


# -- wrong dimension ----------------------------------------------------------------
@pytest.mark.parametrize(
    ("base", "dotted", "value", "fragment"),
    [
        ("beam", "wing.semi_span", "20 kg", "expected a length"),
        ("beam", "wing.chord", "6 ft^2", "expected a length"),
        ("beam", "wing.sweep", "20 m", "expected an angle"),
        ("beam", "structure.EI", "1e6 Pa", "force*length^2"),
        ("beam", "structure.GA", "1e6 N*m", "expected a force"),
        ("beam", "structure.EGamma", "1e6 N*m^2", "force*length^4"),
        ("plate", "structure.youngs_modulus", "70 GN", "expected a pressure"),
        ("beam", "flow.airspeed", "550 ft", "expected a speed"),
        ("plate", "flow.density", "1.2 kg", "expected a density"),
        ("beam", "flow.altitude", "10 s", "expected a length"),
        ("beam", "flow.temperature", "300 Pa", "expected a temperature"),
        ("nondim", "aero.lift_slope", "6 1/s", "expected a lift slope"),
        ("nondim", "flow.mach", "0.8 m/s", "expected a dimensionless number"),
        ("nondim", "wing.elastic_offset", "0.1 deg", "expected a dimensionless number"),
    ],
)
def test_wrong_dimension(bases, base, dotted, value, fragment):
    expect_error(_set(bases[base], dotted, value), dotted, value, fragment)


# -- out of range -------------------------------------------------------------------
@pytest.mark.parametrize(
    ("base", "dotted", "value"),
    [
        ("nondim", "wing.aspect_ratio", 0),
        ("nondim", "wing.aspect_ratio", -3.0),
        ("nondim", "wing.thickness_ratio", 0.31),
        ("nondim", "wing.thickness_ratio", 0.0),
        ("nondim", "wing.sweep", "80 deg"),
        ("nondim", "wing.sweep", "-85 deg"),
        ("nondim", "wing.elastic_offset", 1.0),
        ("nondim", "wing.elastic_offset", -1.5),
        ("beam", "wing.elastic_axis", 1.2),
        ("beam", "wing.aerodynamic_center", -0.1),
        ("beam", "wing.semi_span", "-20 ft"),
        ("beam", "wing.chord", 0.0),
        ("nondim", "structure.poisson", 0.5),
        ("nondim", "structure.poisson", -1.0),
        ("nondim", "structure.E_over_G", -1.0),
        ("nondim", "structure.E_over_G", 1e5),
        ("plate", "structure.youngs_modulus", "-1 GPa"),
        ("beam", "structure.EI", 0.0),
        ("beam", "structure.GJ", -5.0),
        ("beam", "structure.GA", 0),
        ("beam", "structure.EGamma", "0 lbf*ft^4"),
        ("nondim", "aero.lift_slope", 0.0),
        ("nondim", "aero.lift_slope", "-0.1 1/deg"),
        ("nondim", "aero.cm_ac", 1.0),
        ("nondim", "flow.mach", -0.1),
        ("nondim", "flow.mach", 10.0),
        ("beam", "flow.airspeed", "-5 knot"),
        ("plate", "flow.density", 0.0),
        ("beam", "flow.altitude", "50 km"),
        ("beam", "flow.altitude", "-1000 m"),
        ("beam", "flow.temperature", "-300 degC"),
        ("beam", "flow.temperature", 0.0),
        ("beam", "flow.angle_of_attack", "30 deg"),
        ("nondim", "flow.Qn", -1.0),
        ("nondim", "analysis.roots", 0),
        ("nondim", "analysis.roots", 21),
        ("nondim", "analysis.nodes", 7),
        ("nondim", "analysis.nodes", 49),
        ("nondim", "analysis.output_points", 1),
        ("nondim", "analysis.output_points", 2002),
        ("nondim", "analysis.Qn_max", 0.0),
    ],
)
def test_out_of_range(bases, base, dotted, value):
    err = expect_error(_set(bases[base], dotted, value), dotted, value, "out of range")
    assert err.allowed


def test_out_of_range_shows_si_value(nondim):
    expect_error(_set(nondim, "wing.sweep", "85 deg"), "wing.sweep", "85 deg", "1.48353 rad",
                 "80 deg")


@pytest.mark.parametrize(
    ("dotted", "value", "fragment"),
    [
        ("analysis.run", [], "must not be empty"),
        ("analysis.run", ["divergence", "divergence"], "listed twice"),
        ("analysis.run", ["statc"], "did you mean 'static'?"),
        ("analysis.backend", "exakt", "did you mean 'exact'?"),
        ("structure.model", "plat", "did you mean 'plate'?"),
        ("name", "  ", "must not be empty"),
    ],
)
def test_bad_choices(nondim, dotted, value, fragment):
    expect_error(_set(nondim, dotted, value), dotted, value, fragment)


# -- NaN and infinity ---------------------------------------------------------------
@pytest.mark.parametrize("value", [float("nan"), float("inf"), float("-inf"), "nan ft", "inf m",
                                   "1e400 ft", 10**400])
@pytest.mark.parametrize("dotted", ["wing.semi_span", "structure.EI", "flow.airspeed"])
def test_non_finite(beam, dotted, value):
    err = expect_error(_set(beam, dotted, value), dotted, None, "finite")
    assert err.value is value or err.value == value
    assert repr(value)[:20] in str(err)


@pytest.mark.parametrize("dotted", ["wing.aspect_ratio", "wing.sweep", "flow.Qn",
                                    "analysis.Qn_max", "structure.poisson"])
def test_non_finite_nondim(nondim, dotted):
    expect_error(_set(nondim, dotted, float("inf")), dotted, float("inf"), "finite")


# -- bare angles --------------------------------------------------------------------
@pytest.mark.parametrize("dotted", ["wing.sweep", "flow.angle_of_attack"])
def test_bare_angle_in_degrees_is_refused_with_a_hint(nondim, dotted):
    expect_error(_set(nondim, dotted, 20), dotted, 20, 'write the unit: "20 deg"')


# -- forms and models ---------------------------------------------------------------
@pytest.mark.parametrize("dim_key", ["wing.semi_span", "wing.chord"])
def test_mixed_wing_forms(nondim, dim_key):
    err = expect_error(_set(nondim, dim_key, "20 ft"), "wing.aspect_ratio", 10.0, dim_key)
    assert "wing.aspect_ratio" in str(err)


@pytest.mark.parametrize("dotted, value", [("flow.airspeed", "100 m/s"), ("flow.density", 1.2),
                                           ("flow.altitude", "10000 ft")])
def test_nondimensional_wing_refuses_dimensional_flow(nondim, dotted, value):
    expect_error(_set(nondim, dotted, value), dotted, value, "nondimensional wing", "flow.Qn")


@pytest.mark.parametrize("dotted, value", [("structure.youngs_modulus", "70 GPa"),
                                           ("structure.shear_modulus", "1 GPa"),
                                           ("structure.EI", 1e6)])
def test_nondimensional_wing_refuses_dimensional_structure(nondim, dotted, value):
    expect_error(_set(nondim, dotted, value), dotted, value, "nondimensional wing")


def test_nondimensional_wing_is_a_plate(nondim):
    expect_error(_set(nondim, "structure.model", "beam"), "structure.model", "beam",
                 "dimensional wing")


@pytest.mark.parametrize("dotted, value", [("structure.poisson", 0.3),
                                           ("structure.E_over_G", 1.0),
                                           ("structure.youngs_modulus", "70 GPa"),
                                           ("structure.thickness_ratio", 0.1),
                                           ("wing.thickness_ratio", 0.1)])
def test_plate_keys_under_beam(beam, dotted, value):
    expect_error(_set(beam, dotted, value), dotted, value, "structure.model = 'plate'")


@pytest.mark.parametrize("dotted, value", [("structure.EI", 1e6), ("structure.GA", 1e6),
                                           ("structure.EGamma", 1.0)])
def test_beam_keys_under_plate(plate, dotted, value):
    expect_error(_set(plate, dotted, value), dotted, value, "structure.model = 'beam'")


@pytest.mark.parametrize(
    ("base", "first", "second", "value"),
    [
        ("beam", "wing.elastic_axis", "wing.elastic_offset", 0.1),
        ("plate", "wing.thickness_ratio", "structure.thickness_ratio", 0.1),
        ("plate", "structure.E_over_G", "structure.shear_modulus", "1 GPa"),
        ("beam", "flow.altitude", "flow.density", 1.2),
    ],
)
def test_mutually_exclusive_keys(bases, base, first, second, value):
    data = _set(bases[base], second, value)
    with pytest.raises(InputError) as info:
        parse_problem(data, source=FILE)
    err = info.value
    message = str(err)
    assert "not both" in message and FILE in message
    assert f"'{first}'" in message and f"'{second}'" in message
    assert err.key in (first, second)
    assert repr(err.value) in message


# -- missing required keys ----------------------------------------------------------
@pytest.mark.parametrize(
    ("base", "dotted", "reported"),
    [
        ("nondim", "wing.aspect_ratio", "wing.aspect_ratio"),
        ("nondim", "wing.sweep", "wing.sweep"),
        ("nondim", "wing.elastic_offset", "wing.elastic_offset"),
        ("nondim", "wing.thickness_ratio", "structure.thickness_ratio"),
        ("beam", "wing.chord", "wing.chord"),
        ("beam", "wing.semi_span", "wing.semi_span"),
        ("beam", "wing.aerodynamic_center", "wing.aerodynamic_center"),
        ("beam", "wing.elastic_axis", "wing.elastic_axis"),
        ("beam", "structure.EI", "structure.EI"),
        ("beam", "structure.GJ", "structure.GJ"),
        ("plate", "structure.youngs_modulus", "structure.youngs_modulus"),
        ("plate", "structure.E_over_G", "structure.E_over_G"),
    ],
)
def test_missing_required_key(bases, base, dotted, reported):
    data = _delete(bases[base], dotted)
    expect_error(data, reported, None, "missing required key")


def test_missing_wing_table():
    expect_error({"name": "x"}, "wing", None, "missing required table [wing]")


def test_missing_both_wing_sizes(beam):
    _delete(beam, "wing.semi_span")
    _delete(beam, "wing.chord")
    err = expect_error(beam, "wing.aspect_ratio", None, "missing required key")
    assert "wing.semi_span" in str(err)


# -- flow consistency ---------------------------------------------------------------
def test_inconsistent_mach_and_airspeed(beam):
    beam["flow"] = {"mach": 0.5, "airspeed": "550 knot", "altitude": 0}
    err = expect_error(beam, "flow.airspeed", "550 knot", "flow.mach", "0.5 %")
    assert "disagree" in str(err)


def test_consistent_mach_and_airspeed_within_half_percent(beam):
    beam["flow"] = {"mach": 0.5, "airspeed": 0.5 * 340.294 * 1.004, "altitude": 0}
    flow = parse_problem(beam).flow
    assert flow.mach == 0.5


def test_derived_mach_must_be_below_ten(beam):
    beam["flow"] = {"airspeed": "4000 m/s", "altitude": 0}
    expect_error(beam, "flow.airspeed", "4000 m/s", "Mach")


def test_compressible_needs_mach(nondim):
    del nondim["flow"]["mach"]
    nondim["aero"] = {"compressible": True}
    expect_error(nondim, "flow.mach", None, "compressible")


def test_static_needs_qn_for_nondimensional_wing(nondim):
    del nondim["flow"]["Qn"]
    expect_error(nondim, "flow.Qn", None, "static")


def test_static_needs_airspeed_for_dimensional_wing(beam):
    del beam["flow"]["airspeed"]
    err = expect_error(beam, "flow.airspeed", None, "static")
    assert "flow.Qn" in str(err)


def test_static_needs_density_for_dimensional_wing(plate):
    plate["analysis"]["run"] = ["static"]
    del plate["flow"]["density"]
    expect_error(plate, "flow.density", None, "static")


def test_static_with_qn_needs_no_airspeed(beam):
    beam["flow"] = {"Qn": 1.0}
    assert parse_problem(beam).flow.Qn == 1.0


def test_shear_modulus_ratio_bound(plate):
    del plate["structure"]["E_over_G"]
    plate["structure"]["shear_modulus"] = "1 Pa"
    expect_error(plate, "structure.shear_modulus", "1 Pa", "E/G'")


def test_elastic_offset_from_positions_must_be_below_one(beam):
    beam["wing"]["elastic_axis"] = 1.0
    beam["wing"]["aerodynamic_center"] = 0.0
    expect_error(beam, "wing.elastic_axis", 1.0, "between -1 and 1")


# -- files --------------------------------------------------------------------------
def test_malformed_toml(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[wing]\naspect_ratio = 10\nsweep = "20 deg\n', encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_problem(path)
    message = str(info.value)
    assert str(path) in message
    assert "invalid TOML" in message and "line 3" in message and "column" in message


def test_duplicate_key_toml(tmp_path):
    path = tmp_path / "dup.toml"
    path.write_text("[wing]\nsweep = 0\nsweep = 1\n", encoding="utf-8")
    with pytest.raises(InputError, match="line 3"):
        load_problem(path)


def test_not_utf8(tmp_path):
    path = tmp_path / "latin.toml"
    path.write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(InputError, match="TOML"):
        load_problem(path)


def test_missing_file(tmp_path):
    path = tmp_path / "nope.toml"
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert str(path) in str(info.value) and "not found" in str(info.value)


def test_directory_instead_of_file(tmp_path):
    with pytest.raises(InputError, match="directory"):
        load_problem(tmp_path)


def test_error_in_file_names_the_file(tmp_path):
    path = tmp_path / "wing.toml"
    path.write_text("[wing]\naspect_ratio = 10\nsweap = 0.1\n", encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_problem(str(path))
    assert info.value.file == str(path)
    assert info.value.key == "wing.sweap"
    assert str(path) in str(info.value)


def test_load_problem_roundtrip(tmp_path):
    path = tmp_path / "my-wing.toml"
    path.write_text(
        "[wing]\naspect_ratio = 12\nthickness_ratio = 0.02\nsweep = \"30 deg\"\n"
        "elastic_offset = 0.05\n[structure]\nE_over_G = 10.0\n", encoding="utf-8")
    problem = load_problem(path)
    assert problem.name == "my-wing"
    assert problem.source == str(path)
    assert problem.wing.semi_span == 6.0 and problem.wing.chord == 1.0
    assert problem.wing.dimensional is False
    assert problem.wing.section.youngs_modulus == 1.0
    assert problem.wing.section.E_over_G == 10.0
    assert problem.wing.section.poisson == 0.25
    assert problem.wing.sweep == pytest.approx(math.radians(30))
