"""Bad input over the real C ABI of every packaged FMU, each case in its own process: the
FMU must return an error (and log why), never crash."""

import json
import sys

import pytest

from conftest import PLANTS, fmu_path, run

ERROR = 3


def drive(name, case):
    r = run([sys.executable, "abi_driver.py", fmu_path(name), case], cwd=__file__.rsplit("/", 1)[0])
    assert r.returncode == 0, f"the driver process died (rc {r.returncode}):\n{r.stdout}\n{r.stderr}"
    return json.loads(r.stdout.splitlines()[-1])


def logged(report, *fragments):
    texts = [m.get("text", "") for m in report["log"] if m["status"] == ERROR]
    for frag in fragments:
        assert any(frag in t for t in texts), f"no error message with '{frag}' in {texts}"
    assert all(m["format"] == "%s" for m in report["log"]), "the text is never the format"


@pytest.fixture(params=PLANTS)
def name(request):
    return request.param


@pytest.mark.parametrize("case,message", [
    ("wrong_guid", "GUID mismatch"),
    ("empty_guid", "GUID mismatch"),
    ("null_instance_name", "instanceName is NULL"),
    ("model_exchange_type", "Co-Simulation (1) only"),
    ("missing_resources", "cannot read the arm configuration"),
])
def test_instantiate_refuses_with_a_message(name, case, message):
    report = drive(name, case)
    assert report["component_null"]
    logged(report, message)


@pytest.mark.parametrize("case", ["null_callbacks", "null_logger"])
def test_instantiate_without_callbacks_returns_null(name, case):
    assert drive(name, case)["component_null"]


def test_no_resources_falls_back_to_the_built_in_arm(name):
    assert not drive(name, "null_resources_uses_builtin")["component_null"]


def test_out_of_order_calls(name):
    r = drive(name, "out_of_order")
    s = r["statuses"]
    for k in ["doStep_before_init", "exit_before_enter", "terminate_before_init", "setup_in_init",
              "enter_twice", "terminate_twice", "doStep_after_terminate"]:
        assert s[k] == ERROR, k
    assert s["terminate"] == 0 and s["reset"] == 0 and s["enter_after_reset"] == 0
    logged(r, "fmi2DoStep: not allowed in state Instantiated", "fmi2Terminate: not allowed in state Terminated")


def test_unknown_value_reference(name):
    r = drive(name, "unknown_vr")
    assert r["statuses"] == {"get_unknown": ERROR, "get_null_vr": ERROR}
    assert r["untouched"], "nothing is written when one reference is bad"
    logged(r, "unknown value reference 999999", "vr[] is NULL")


def test_bad_step_sizes(name):
    r = drive(name, "bad_step_sizes")
    assert all(v == ERROR for v in r["statuses"].values()), r["statuses"]
    logged(r, "must be finite and > 0, got 0", "got -0.001", "got NaN", "does not match", "allowed per fmi2DoStep")


def test_a_refused_step_leaves_the_instance_usable(name):
    assert drive(name, "good_step_after_bad_one")["statuses"]["step"] == 0


def test_non_finite_torques_are_refused(name):
    r = drive(name, "nan_torque")
    assert r["statuses"]["nan"] == ERROR and r["statuses"]["inf"] == ERROR
    assert r["torque_kept"] == 0.0 and r["statuses"]["step_after"] == 0
    logged(r, "to NaN: not finite", "to inf: not finite")


def test_invalid_parameters(name):
    r = drive(name, "invalid_parameter")
    s = r["statuses"]
    assert s["set_negative_length"] == ERROR, "below min"
    assert s["set_zero_length"] == 0 and s["exit_init"] == ERROR
    assert s["step_after_error"] == ERROR, "error state until reset"
    assert s["reset"] == 0 and s["exit_init_after_reset"] == 0 and s["step_after_reset"] == 0
    logged(r, "outside [0, inf]", "link[2].length must be finite and > 0")


def test_fixed_parameters_and_outputs_are_not_settable_while_stepping(name):
    s = drive(name, "fixed_parameter_after_init")["statuses"]
    assert s == {"set_length": ERROR, "set_output": ERROR, "set_tunable": 0}


def test_hostile_instance_name_is_only_data(name):
    assert not drive(name, "percent_in_instance_name")["component_null"]


def test_unknown_log_category(name):
    r = drive(name, "unknown_log_category")
    assert r["statuses"] == {"unknown": ERROR, "known": 0}
    logged(r, "unknown log category 'logNoSuchThing'")


def test_fmu_state_round_trips_bit_identically(name):
    r = drive(name, "state_round_trip")
    assert r["statuses"]["set"] == 0 and r["statuses"]["serialize"] == 0 and r["statuses"]["deserialize"] == 0
    assert r["statuses"]["corrupt"] == ERROR and r["statuses"]["truncated"] == ERROR
    assert r["moved"] and r["identical_after_set"] and r["identical_after_deserialize"]
    assert r["version"] == "2.0"
