"""Conversion of [wing], [structure] and derivation of the flight condition."""

from __future__ import annotations

import math

import pytest

from aeroshear.model import Beam, Plate
from aeroshear.physics.atmosphere import isa, speed_of_sound
from aeroshear.problem import parse_problem

FT = 0.3048


def test_nondimensional_wing_mapping(nondim):
    problem = parse_problem(nondim, source="dir/some-wing.toml")
    wing = problem.wing
    assert wing.dimensional is False
    assert wing.semi_span == 5.0 and wing.chord == 1.0
    assert wing.aspect_ratio == 10.0
    assert wing.sweep == pytest.approx(-math.radians(20))
    assert wing.elastic_offset == 0.1
    assert wing.section == Plate(youngs_modulus=1.0, E_over_G=50.0, poisson=0.25,
                                 thickness_ratio=0.02)
    assert problem.name == "nondim"
    assert problem.source == "dir/some-wing.toml"
    assert problem.flow.Qn == 2.0 and problem.flow.mach == 0.5
    assert problem.flow.airspeed is None and problem.flow.density is None
    assert problem.analysis.run == ("divergence", "static")


def test_default_name_is_the_file_stem(nondim):
    del nondim["name"]
    assert parse_problem(nondim, source="/x/y/wing-12.toml").name == "wing-12"
    assert parse_problem(nondim).name == "problem"


def test_nondimensional_structure_may_be_omitted(nondim):
    del nondim["structure"]
    section = parse_problem(nondim).wing.section
    assert section == Plate(youngs_modulus=1.0, E_over_G=0.0, poisson=0.25,
                            thickness_ratio=0.02)


def test_thickness_ratio_in_structure(nondim):
    nondim["structure"]["thickness_ratio"] = nondim["wing"].pop("thickness_ratio")
    assert parse_problem(nondim).wing.section.thickness_ratio == 0.02


def test_beam_mapping(beam):
    beam["structure"].update(GA="1e8 lbf", GA_torsion=2.0e6, EGamma="1e5 N*m^4")
    wing = parse_problem(beam).wing
    assert wing.dimensional is True
    assert wing.semi_span == pytest.approx(20 * FT) and wing.chord == pytest.approx(6 * FT)
    assert wing.elastic_offset == pytest.approx(0.08)
    assert isinstance(wing.section, Beam)
    assert wing.section.GA == pytest.approx(1e8 * 4.4482216152605)
    assert wing.section.GA_torsion == 2.0e6
    assert wing.section.EGamma == 1.0e5


def test_beam_optional_stiffnesses_default_to_none(beam):
    section = parse_problem(beam).wing.section
    assert section.GA is None and section.GA_torsion is None and section.EGamma is None


def test_plate_with_shear_modulus(plate):
    del plate["structure"]["E_over_G"]
    plate["structure"]["shear_modulus"] = "1.4 GPa"
    section = parse_problem(plate).wing.section
    assert section.youngs_modulus == pytest.approx(70e9)
    assert section.E_over_G == pytest.approx(50.0)
    assert section.poisson == 0.25


def test_altitude_gives_isa_density_and_temperature(beam):
    flow = parse_problem(beam).flow
    atm = isa(10000 * FT)
    assert flow.altitude == pytest.approx(3048.0)
    assert flow.density == pytest.approx(atm.density)
    assert flow.temperature == pytest.approx(atm.temperature)
    assert flow.speed_of_sound == pytest.approx(atm.speed_of_sound)
    assert flow.airspeed == pytest.approx(300 * 1852 / 3600)
    assert flow.mach == pytest.approx(flow.airspeed / atm.speed_of_sound)


def test_temperature_overrides_isa_for_speed_of_sound_only(beam):
    beam["flow"]["temperature"] = "30 degC"
    flow = parse_problem(beam).flow
    assert flow.temperature == pytest.approx(303.15)
    assert flow.density == pytest.approx(isa(3048.0).density)
    assert flow.speed_of_sound == pytest.approx(math.sqrt(1.4 * 287.05287 * 303.15))


def test_airspeed_from_mach(beam):
    beam["flow"] = {"mach": 0.6, "altitude": "11 km"}
    flow = parse_problem(beam).flow
    assert flow.airspeed == pytest.approx(0.6 * speed_of_sound(216.65))


def test_mach_and_airspeed_without_speed_of_sound_are_kept(beam):
    beam["flow"] = {"mach": 0.6, "airspeed": 10.0, "density": 1.0}
    flow = parse_problem(beam).flow
    assert (flow.mach, flow.airspeed, flow.speed_of_sound) == (0.6, 10.0, None)


def test_nondimensional_temperature_gives_speed_of_sound(nondim):
    nondim["flow"]["temperature"] = 250.0
    flow = parse_problem(nondim).flow
    assert flow.speed_of_sound == pytest.approx(speed_of_sound(250.0))
    assert flow.airspeed is None


def test_defaults(nondim):
    problem = parse_problem({"wing": nondim["wing"]})
    assert problem.aero.lift_slope == "paper"
    assert problem.aero.compressible is False and problem.aero.cm_ac == 0.0
    assert problem.flow.angle_of_attack == 0.0
    assert problem.analysis.run == ("divergence",)
    assert problem.description == ""


def test_integers_and_floats_accepted_for_quantities(nondim):
    nondim["wing"]["aspect_ratio"] = 10
    nondim["analysis"]["Qn_max"] = 100
    problem = parse_problem(nondim)
    assert isinstance(problem.wing.semi_span, float)
    assert isinstance(problem.analysis.Qn_max, float)
