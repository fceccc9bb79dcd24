"""bisac.eval against `bisac eval` on the same inputs: the same dict, exactly
(json.loads of the command line's shortest round-trip numbers gives the same
doubles, so == is the right comparison, with no tolerance)."""

import pathlib

import numpy as np
import pytest

import bisac
from conftest import cli_error, cli_eval

U, Q1, Q2 = (100, 100), (140, 100), (120, 200)


def test_default_geometry_is_the_command_lines():
    got = bisac.eval(U, Q1, Q2)
    assert got == cli_eval("--u", "100,100", "--q1", "140,100", "--q2", "120,200")
    assert list(got) == list(cli_eval("--u", "100,100", "--q1", "140,100", "--q2", "120,200"))
    assert got["crb_m2"] > 0


def test_overrides_are_the_command_lines():
    got = bisac.eval(np.array([130.5, 80.25]), [150.0, 95.0], (90.0, 260.0), eps=2.5e-7,
                     gamma_c_db=25, pt_dbm=35.5)
    want = cli_eval("--u", "130.5,80.25", "--q1", "150.0,95.0", "--q2", "90.0,260.0",
                    "--eps", "2.5e-07", "--gamma-c-db", "25", "--pt-dbm", "35.5")
    assert got == want
    assert bisac.eval(U, Q1, Q2, gamma_c_db="off") == cli_eval(
        "--u", "100,100", "--q1", "140,100", "--q2", "120,200", "--gamma-c-db", "off")


def test_scenario_dict_equals_the_same_scenario_file(scenario_file):
    fields = {"num_tx_antennas": 8, "los_angle": "letter", "altitude1_m": 70.0,
              "uav2_fixed1_m": [180, 370]}
    path = scenario_file('num_tx_antennas = 8\nlos_angle = "letter"\naltitude1_m = 70.0\n'
                         "uav2_fixed1_m = [180, 370]\n")
    want = cli_eval("--u", "100,100", "--q1", "140,100", "--q2", "120,200", "--scenario", path)
    assert bisac.eval(U, Q1, Q2, scenario=fields) == want
    assert bisac.eval(U, Q1, Q2, scenario=path) == want
    assert bisac.eval(U, Q1, Q2, scenario=pathlib.Path(path)) == want
    assert want != cli_eval("--u", "100,100", "--q1", "140,100", "--q2", "120,200")


@pytest.mark.parametrize("kwargs, args", [
    ({"u": (1e8, 0)}, ["--u", "100000000.0,0"]),
    ({"u": (1, 2, 3)}, ["--u", "1,2,3"]),
    ({"q2": "x,1"}, ["--q2", "x,1"]),
    ({"eps": -1}, ["--eps", "-1"]),
    ({"gamma_c_db": "loud"}, ["--gamma-c-db", "loud"]),
    ({"pt_dbm": float("inf")}, ["--pt-dbm", "inf"]),
    ({"scenario": "/nonexistent/scenario.toml"}, ["--scenario", "/nonexistent/scenario.toml"]),
])
def test_bad_argument_raises_the_command_lines_message(kwargs, args):
    call = {"u": U, "q1": Q1, "q2": Q2, **kwargs}
    cli_args = {"--u": "100,100", "--q1": "140,100", "--q2": "120,200"}
    cli_args.update(dict(zip(args[::2], args[1::2])))
    want = cli_error("eval", *[t for kv in cli_args.items() for t in kv])
    with pytest.raises(ValueError) as e:
        bisac.eval(call.pop("u"), call.pop("q1"), call.pop("q2"), **call)
    # The same message, naming the Python argument instead of the option.
    assert str(e.value) == want.replace(args[0], next(iter(kwargs)))
    assert "--" not in str(e.value)


@pytest.mark.parametrize("fields, toml", [
    ({"num_slots": 2.5}, "num_slots = 2.5"),
    ({"los_angle": "sideways"}, 'los_angle = "sideways"'),
    ({"no_such_field": 1}, "no_such_field = 1"),
    ({"target_start_m": [1, 2, 3]}, "target_start_m = [1, 2, 3]"),
    ({"slot_s": -1.0}, "slot_s = -1.0"),
])
def test_bad_scenario_field_raises_the_files_message(scenario_file, fields, toml):
    # The file's message is "--scenario: FILE[:LINE]: <what>"; the dict's
    # "scenario: <what>", with the same <what> (the same field parser).
    path = scenario_file(toml + "\n")
    message = cli_error("eval", "--u", "100,100", "--q1", "140,100", "--q2", "120,200",
                        "--scenario", path)
    assert message.startswith(f"--scenario: {path}")
    what = message.split(": ", 2)[2]
    with pytest.raises(ValueError) as e:
        bisac.eval(U, Q1, Q2, scenario=fields)
    assert str(e.value) == "scenario: " + what


def test_scenario_of_another_type_is_a_type_error():
    with pytest.raises(TypeError, match="dict of scenario fields or a path"):
        bisac.eval(U, Q1, Q2, scenario=42)


def test_objective_and_mpp_are_the_command_lines():
    mpp = np.array([[4.0, 0.5], [0.5, 9.0]])
    want = cli_eval("--u", "100,100", "--q1", "140,100", "--q2", "120,200", "--objective", "pcrb",
                    "--mpp", "4.0,0.5,9.0")
    assert bisac.eval(U, Q1, Q2, objective="pcrb", mpp=mpp) == want
    assert bisac.eval(U, Q1, Q2, objective="pcrb", mpp=(4.0, 0.5, 9.0)) == want
    assert want["objective_value_m2"] == want["pcrb_m2"] < want["crb_m2"]
    with pytest.raises(ValueError) as e:
        bisac.eval(U, Q1, Q2, objective="pcrb")
    assert str(e.value) == "objective = 'pcrb': needs mpp XX,XY,YY (the position block of M[n|n-1])"


def test_namespace_holds_only_the_api():
    public = sorted(n for n in dir(bisac) if not n.startswith("_"))
    assert public == sorted(bisac.__all__)
    assert set(bisac.__all__) == {"eval", "episode", "run", "build_info", "RunSummary",
                                  "register_planner", "schemes", "SlotContext", "report",
                                  "tracker_names", "tracker_update"}


def test_docstrings_list_every_builtin_scheme():
    # This process registers nothing: the built-in ones.
    assert list(bisac.schemes()) == ["static", "semi_dynamic_f1", "semi_dynamic_f2", "maneuverable",
                                     "non_robust", "geometric", "lookahead",
                                     "lookahead_semi_dynamic_f1", "lookahead_semi_dynamic_f2"]
    for name in bisac.schemes():
        for doc in (bisac.__doc__, bisac.episode.__doc__, bisac.run.__doc__, bisac.schemes.__doc__):
            assert name in doc, name
