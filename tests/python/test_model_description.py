"""Every packaged FMU: `fmpy validate` clean, and its modelDescription.xml read back with an
independent parser (ElementTree) and checked against the FMI 2.0 rules and our naming."""

import math
import re
import xml.etree.ElementTree as ET
import zipfile

from conftest import ALL, FMPY, PLANTS, ROOT, run

# FMI 2.0 section 2.2.9: name = identifier path, or der(name [, order]) for derivatives.
_PATH = r"[A-Za-z_]\w*(\[\d+(,\d+)*\])?(\.[A-Za-z_]\w*(\[\d+(,\d+)*\])?)*"
# Continuous states of each FMU under Model Exchange: the arms' [q; q'] (joints and modes),
# Eq. 43's nominal deflections and their rates in InversionFeedforward, none in static laws.
STATES = {"DeLucaSicilianoArm": 2 * (2 + 4), "KhorramiZhengArm": 2 * (2 + 2), "InversionFeedforward": 2 * 4,
          "JointTrajectory": 0, "JointPD": 0, "InnerLoop": 0, "TipVelocityFeedback": 0, "InversionFeedback": 0}
STRUCTURED = re.compile(rf"^({_PATH}|der\({_PATH}(,\d+)?\))$")


def test_fmpy_validate_reports_no_problems(any_fmu):
    r = run(FMPY + ["validate", any_fmu])
    assert r.returncode == 0, r.stdout + r.stderr
    assert "No problems found" in r.stdout


def test_archive_layout(any_fmu):
    with zipfile.ZipFile(any_fmu) as z:
        names = set(z.namelist())
        root = ET.fromstring(z.read("modelDescription.xml"))
    ident = root.find("CoSimulation").get("modelIdentifier")
    config = "resources/arm.json" if ident in PLANTS else "resources/controller.json"
    for required in ["modelDescription.xml", f"binaries/linux64/{ident}.so", config,
                     "documentation/index.html"]:
        assert required in names


def test_packaged_xml_is_the_committed_one(any_fmu):
    with zipfile.ZipFile(any_fmu) as z:
        packaged = z.read("modelDescription.xml").decode()
    name = any_fmu.stem
    committed = (ROOT / "modelDescription" / f"{name}.xml").read_text()
    assert packaged == committed, "run `flexarm xml` and commit the result"


def read(name):
    return ET.parse(ROOT / "modelDescription" / f"{name}.xml").getroot()


def test_fmi2_rules_hold_in_every_description():
    guids = set()
    for name in ALL:
        root = read(name)
        assert root.get("fmiVersion") == "2.0"
        assert root.get("variableNamingConvention") == "structured"
        guids.add(root.get("guid"))
        cs = root.find("CoSimulation")
        assert cs.get("modelIdentifier") == name
        for flag in ["canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate",
                     "canSerializeFMUstate", "canNotUseMemoryManagementFunctions"]:
            assert cs.get(flag) == "true", flag
        assert cs.get("canBeInstantiatedOnlyOncePerProcess") == "false"
        units = {u.get("name") for u in root.iter("Unit")}
        variables = root.find("ModelVariables").findall("ScalarVariable")
        vrs = [int(v.get("valueReference")) for v in variables]
        assert len(set(vrs)) == len(vrs), "value references unique"
        names = [v.get("name") for v in variables]
        assert len(set(names)) == len(names), "names unique"
        # Angles and their rates are shown in degrees (DisplayUnit); values stay SI.
        for unit in root.iter("Unit"):
            if unit.get("name") in ("rad", "rad/s", "rad/s2"):
                du = unit.find("DisplayUnit")
                assert du is not None and du.get("name") == unit.get("name").replace("rad", "deg")
                assert abs(float(du.get("factor")) - 180 / math.pi) < 1e-12
        for v in variables:
            if v[0].get("unit") in ("rad", "rad/s", "rad/s2"):
                assert v[0].get("displayUnit") == v[0].get("unit").replace("rad", "deg"), v.get("name")
        for v in variables:
            assert STRUCTURED.match(v.get("name")), v.get("name")
            typ = v[0]
            if typ.get("unit"):
                assert typ.get("unit") in units, f"{v.get('name')}: unit {typ.get('unit')} undefined"
            initial = v.get("initial")
            if initial in ("exact", "approx") or v.get("causality") in ("input", "parameter"):
                assert typ.get("start") is not None, v.get("name")
            if initial == "calculated":
                assert typ.get("start") is None, v.get("name")
        # ModelStructure: outputs listed exactly, in order; no direct feedthrough in a plant.
        outputs = [i + 1 for i, v in enumerate(variables) if v.get("causality") == "output"]
        listed = [int(u.get("index")) for u in root.find("ModelStructure/Outputs")]
        assert listed == outputs
        inputs = {i + 1 for i, v in enumerate(variables) if v.get("causality") == "input"}
        states = {int(v[0].get("derivative")) for v in variables if v[0].get("derivative")}
        for u in root.find("ModelStructure/Outputs"):
            deps = u.get("dependencies")
            assert deps is not None, "dependencies are declared exactly, never left open"
            listed = [int(d) for d in deps.split()]
            assert set(listed) <= inputs | states, "outputs depend on inputs and states only"
            assert listed == sorted(listed), "dependencies in index order"
            kinds = (u.get("dependenciesKind") or "").split()
            assert len(kinds) == len(listed) and set(kinds) <= {"dependent", "constant"}
            out = variables[int(u.get("index")) - 1].get("name")
            if int(u.get("index")) in states:
                assert int(u.get("index")) in listed, f"{out} is a state: it depends on itself"
            if name in PLANTS:
                # Only the accelerometer reads the torque directly (docs/model-notes.md).
                torques = {i + 1 for i, v in enumerate(variables) if v.get("name").endswith(".torque")}
                if out.startswith("tip.acceleration."):
                    assert torques <= set(listed), out
                else:
                    assert not torques & set(listed), f"{out} does not depend on the torque"
        # Model Exchange: every derivative names a continuous state with a start value, is
        # listed under Derivatives in order, and is an initial unknown.
        me = root.find("ModelExchange")
        assert me is not None and me.get("modelIdentifier") == cs.get("modelIdentifier")
        assert me.get("completedIntegratorStepNotNeeded") == "true"
        ders = [i + 1 for i, v in enumerate(variables) if v[0].get("derivative") is not None]
        section = root.find("ModelStructure/Derivatives")
        assert [int(u.get("index")) for u in (section if section is not None else [])] == ders
        for i in ders:
            state = variables[int(variables[i - 1][0].get("derivative")) - 1]
            assert (state.get("variability"), state.get("initial")) == ("continuous", "exact"), state.get("name")
            assert variables[i - 1].get("name") == f"der({state.get('name')})"
        assert len(ders) == STATES[name], (name, len(ders))
        unknowns = [i + 1 for i, v in enumerate(variables)
                    if v.get("causality") == "calculatedParameter" or i + 1 in ders
                    or (v.get("causality") == "output" and v.get("initial") in ("approx", "calculated"))]
        assert [int(u.get("index")) for u in root.find("ModelStructure/InitialUnknowns")] == unknowns
    assert len(guids) == len(ALL), "two FMUs never share a GUID"


def test_the_documented_variable_names_exist():
    expected = {
        "DeLucaSicilianoArm": (2, {1: 2, 2: 2}),
        "KhorramiZhengArm": (2, {2: 2}),
    }
    for name, (joints, modes) in expected.items():
        root = read(name)
        by_name = {v.get("name"): v for v in root.iter("ScalarVariable")}
        for i in range(1, joints + 1):
            assert by_name[f"joint[{i}].torque"].get("causality") == "input"
            for out in ["angle", "rate"]:
                v = by_name[f"joint[{i}].{out}"]
                assert (v.get("causality"), v.get("initial")) == ("output", "exact")
            for out in ["tip.x", "tip.y"]:
                assert by_name[f"link[{i}].{out}"].get("causality") == "output"
            for p in ["length", "massPerLength"]:
                assert by_name[f"link[{i}].{p}"].get("variability") == "fixed"
            assert by_name[f"hub[{i}].mass"].get("causality") == "parameter"
            assert by_name[f"hub[{i}].inertia"].get("causality") == "parameter"
        for link, count in modes.items():
            assert by_name[f"link[{link}].EI"].get("causality") == "parameter"
            assert by_name[f"link[{link}].dampingFactor"].get("causality") == "parameter"
            assert by_name[f"link[{link}].tip.deflection"].get("causality") == "output"
            assert by_name[f"link[{link}].tip.deflectionRate"].get("causality") == "output"
            for j in range(1, count + 1):
                for s in ["q", "rate"]:
                    assert by_name[f"link[{link}].mode[{j}].{s}"].get("initial") == "exact"
                f = by_name[f"link[{link}].mode[{j}].frequency"]
                assert f.get("causality") == "calculatedParameter"
                assert f[0].get("unit") == "Hz"
        for n in ["tip.acceleration.tangential", "tip.acceleration.normal",
                  "energy.kinetic", "energy.potential"]:
            assert by_name[n].get("causality") == "output"
        for n in ["payload.mass", "payload.inertia"]:
            assert by_name[n].get("variability") == "fixed"
        for n in ["solver.maxStep", "solver.tolerance", "solver.method"]:
            assert by_name[n].get("variability") == "tunable"
