"""The FMI 2.0 Co-Simulation contract, checked through fmpy for every FMU the exporter writes:
validation, exported symbols, instantiation refusals, the state machine, bad input, FMU state
save/restore and serialization, independent instances, reset and step-size checks."""

import json
import math
import pathlib
import re
import shutil
import subprocess
import threading
import time

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2CoSimulation, fmi2FMUstate, fmi2LastSuccessfulTime, fmi2ModelExchange
from fmpy.validation import validate_fmu

from conftest import EXERCISE

FMI2_CS_FUNCTIONS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
    "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString",
    "fmi2SetReal", "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString",
    "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate", "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2DoStep", "fmi2CancelStep",
    "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}
SYSTEM_LIBRARIES = ("linux-vdso", "libc.so", "libm.so", "libgcc_s.so", "ld-linux", "libpthread.so", "libdl.so", "librt.so")


@pytest.fixture
def unit(units, unit_name):
    return units[unit_name]


def step_size(unit):
    return float(unit.md.defaultExperiment.stepSize)


def run(unit, fmu, t, n, record=None):
    """n steps from t; returns the new time and, if asked, every Real output after each step."""
    h = step_size(unit)
    outputs = [v.valueReference for v in unit.outputs()]
    rows = []
    for _ in range(n):
        fmu.doStep(t, h)
        t += h
        if record:
            rows.append(fmu.getReal(outputs))
    return t, rows


def test_fmpy_validate_finds_no_problem(unit):
    problems = validate_fmu(str(unit.path))
    assert problems == [], problems


def test_exports_exactly_the_fmi2_functions_and_needs_only_system_libraries(unit):
    if shutil.which("nm") is None:
        pytest.skip("nm (binutils) is not installed")
    library = pathlib.Path(unit.dir, "binaries", "linux64", f"{unit.md.coSimulation.modelIdentifier}.so")
    nm = subprocess.run(["nm", "-D", "--defined-only", str(library)], capture_output=True, text=True, check=True).stdout
    exported = {line.split()[-1] for line in nm.splitlines() if line.strip()}
    assert exported == FMI2_CS_FUNCTIONS, f"missing {FMI2_CS_FUNCTIONS - exported}, extra {exported - FMI2_CS_FUNCTIONS}"
    ldd = subprocess.run(["ldd", str(library)], capture_output=True, text=True, check=True).stdout
    for line in ldd.splitlines():
        name = pathlib.Path(line.split()[0]).name
        assert name.startswith(SYSTEM_LIBRARIES), f"{library.name} depends on {name}"


def test_reals_in_the_description_are_short_and_positive_minima_are_physical(unit):
    """Issue 13: minima were written as DBL_MIN in 300 digits; the BHA declared min="0" for the
    hole radius and wall stiffness and then refused 0 at initialization."""
    xml = pathlib.Path(unit.dir, "modelDescription.xml").read_text()
    for value in re.findall(r'(?:min|max|start)="([^"]*)"', xml):
        assert len(value) <= 24, value
    for v in unit.md.modelVariables:
        if v.type == "Real" and v.min is not None:
            assert float(v.min) == 0.0 or float(v.min) >= 1e-7 or float(v.min) < 0.0, (v.name, v.min)
    if unit.name == "bha":
        assert float(unit.var["wellbore_radius"].min) > 0 and float(unit.var["wall_stiffness"].min) > 0


def test_wrong_guid_gives_null_and_a_log_line(unit):
    fmu, log = unit.slave(guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="Failed to instantiate"):
        fmu.instantiate(callbacks=log.callbacks)
    assert any("fmuGUID" in m and "does not match" in m for _, _, m in log.messages), log.text()


def raw_instantiate(unit, name=b"raw", kind=fmi2CoSimulation, resources=None):
    fmu, log = unit.slave()
    location = resources if resources is not None else pathlib.Path(unit.dir, "resources").as_uri().encode()
    component = fmu.fmi2Instantiate(name, kind, unit.md.guid.encode(), location, log.callbacks, 0, 0)
    return fmu, log, component


def test_model_exchange_and_empty_name_are_refused(unit):
    fmu, log, component = raw_instantiate(unit, kind=fmi2ModelExchange)
    assert component is None
    assert any("Co-Simulation" in m for _, _, m in log.messages), log.text()
    for blank in (b"", b"   "):
        fmu, log, component = raw_instantiate(unit, name=blank)
        assert component is None, blank
        assert any("instanceName" in m for _, _, m in log.messages), log.text()


def test_resource_location_forms_are_accepted(unit):
    resources = pathlib.Path(unit.dir, "resources").resolve()
    uri = resources.as_uri()
    for location in [uri, uri + "/", "file:" + str(resources), "file:" + str(resources) + "/"]:
        fmu, log, component = raw_instantiate(unit, resources=location.encode())
        assert component is not None, (location, log.text())
        fmu.fmi2FreeInstance(component)


def test_a_missing_resource_location_is_refused_naming_the_configuration_file(unit):
    """Issue 13: no or an empty fmuResourceLocation fell back to built-in defaults, and the
    refusal that followed spoke only of a GUID mismatch."""
    for location in (None, b""):
        fmu, log = unit.slave()
        component = fmu.fmi2Instantiate(b"raw", fmi2CoSimulation, unit.md.guid.encode(), location, log.callbacks, 0, 0)
        assert component is None, location
        assert any(f"resources/{unit.name}.json" in m and "fmuResourceLocation" in m for _, _, m in log.messages), log.text()


def edited_configuration(text, unit_name):
    """The configuration with one number changed that no variable shows: a section length of
    the drill string (the campaign's case), else the first non-zero number found."""
    config = json.loads(text)
    if unit_name == "drillstring":
        config["sections"][0]["length"] -= 1.0
        return json.dumps(config, indent=2)
    # The first number that scaling changes (a table may start with zeros).
    first = next(m for m in re.finditer(r"\d+\.\d+", text) if float(m.group()) != 0.0)
    return text[: first.start()] + repr(float(first.group()) * (1 + 1e-9)) + text[first.end():]


def test_a_configuration_edited_after_export_is_refused(unit, tmp_path):
    """Issue 13: editing a section length in resources/drillstring.json changed no variable, so
    the GUID still matched and the edited string was used. The GUID now covers the file."""
    resources = tmp_path / "resources"
    shutil.copytree(pathlib.Path(unit.dir, "resources"), resources)
    config = resources / f"{unit.name}.json"
    config.write_text(edited_configuration(config.read_text(), unit.name))
    fmu, log, component = raw_instantiate(unit, resources=resources.as_uri().encode())
    assert component is None
    assert any("edited after export" in m and f"{unit.name}.json" in m for _, _, m in log.messages), log.text()


@pytest.mark.parametrize("which", ["inputs", "experiment"])
def test_input_starts_or_experiment_edited_after_export_are_refused_by_the_guid(unit, tmp_path, which):
    """Issue 22: the GUID covers the configuration file's bytes, and these two files through what
    they set: the description's start values and DefaultExperiment (their layout it does not
    cover; the 4 MiB bound keeps padding small)."""
    resources = tmp_path / "resources"
    shutil.copytree(pathlib.Path(unit.dir, "resources"), resources)
    path = resources / f"{unit.name}.{which}.json"
    values = json.loads(path.read_text())
    name = "stop_time" if which == "experiment" else next(iter(values))
    values[name] += 1.0
    path.write_text(json.dumps(values))
    fmu, log, component = raw_instantiate(unit, resources=resources.as_uri().encode())
    assert component is None
    assert any("fmuGUID" in m and "does not match" in m for _, _, m in log.messages), log.text()


@pytest.mark.parametrize("kind", ["/dev/zero", "fifo"])
def test_a_configuration_that_is_no_regular_file_is_refused_at_once_naming_it(unit, tmp_path, kind):
    """Issue 22: resources/<id>.json linked to /dev/zero made fmi2Instantiate take memory
    without bound (out of memory at 1 GB under a 2 GB limit); a FIFO there blocked it for ever."""
    import os

    resources = tmp_path / "resources"
    shutil.copytree(pathlib.Path(unit.dir, "resources"), resources)
    config = resources / f"{unit.name}.json"
    config.unlink()
    if kind == "fifo":
        os.mkfifo(config)
    else:
        config.symlink_to(kind)
    began = time.monotonic()
    fmu, log, component = raw_instantiate(unit, resources=resources.as_uri().encode())
    assert time.monotonic() - began < 1.0
    assert component is None
    what = "a FIFO (named pipe)" if kind == "fifo" else "a character device"
    assert any(f"resources/{unit.name}.json" in m and f"{what}, not a regular file" in m for _, _, m in log.messages), log.text()


def test_do_step_before_initialization_is_an_error(unit):
    fmu, log = unit.slave()
    fmu.instantiate(callbacks=log.callbacks)
    with pytest.raises(FMICallException) as e:
        fmu.doStep(0.0, step_size(unit))
    assert e.value.status == 3
    assert any("illegal call sequence" in m for _, _, m in log.messages), log.text()
    fmu.freeInstance()


def test_a_tolerance_that_is_not_one_and_initialization_without_setup_are_refused(unit):
    """Issue 13: tolerance 0, negative or NaN was accepted silently, and so was
    fmi2EnterInitializationMode without fmi2SetupExperiment (FMI 2.0 requires it first)."""
    fmu, log = unit.slave()
    fmu.instantiate(callbacks=log.callbacks)
    for tolerance in (0.0, -1e-6, math.nan):
        with pytest.raises(FMICallException) as e:
            fmu.setupExperiment(tolerance=tolerance, startTime=0.0)
        assert e.value.status == 3
        assert "must be positive and finite" in log.messages[-1][2], log.text()
    with pytest.raises(FMICallException):
        fmu.enterInitializationMode()
    assert any("call fmi2SetupExperiment first" in m for _, _, m in log.messages), log.text()
    fmu.setupExperiment(tolerance=1e-6, startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.freeInstance()


def test_nan_input_is_refused_by_name_and_the_instance_survives(unit):
    fmu, log = unit.started()
    t, _ = run(unit, fmu, 0.0, 10)
    name = next(v.name for v in unit.md.modelVariables if v.causality == "input" and v.type == "Real")
    before = fmu.getReal([unit.vr[name]])[0]
    with pytest.raises(FMICallException) as e:
        fmu.setReal([unit.vr[name]], [math.nan])
    assert e.value.status == 3
    assert any(name in m and "not a finite number" in m for _, _, m in log.messages), log.text()
    assert fmu.getReal([unit.vr[name]])[0] == before, "the refused value must not be applied"
    t, rows = run(unit, fmu, t, 10, record=True)
    assert all(math.isfinite(x) for x in rows[-1])
    fmu.terminate()
    fmu.freeInstance()


def test_fmu_state_get_set_and_serialize_reproduce_the_continuation_bitwise(unit):
    fmu, _ = unit.started()
    t, _ = run(unit, fmu, 0.0, 200)
    state = fmu.getFMUstate()
    _, first = run(unit, fmu, t, 100, record=True)
    fmu.setFMUstate(state)
    _, again = run(unit, fmu, t, 100, record=True)
    assert again == first
    serialized = fmu.serializeFMUstate(state)
    fmu.freeFMUstate(state)

    other, _ = unit.started("other", inputs={})
    restored = other.deSerializeFMUstate(serialized)
    other.setFMUstate(restored)
    _, from_bytes = run(unit, other, t, 100, record=True)
    assert from_bytes == first
    assert other.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(t + 100 * step_size(unit), rel=1e-12)
    for f in (fmu, other):
        f.terminate()
        f.freeInstance()


def test_a_state_of_another_instance_or_fmu_is_refused_and_handles_are_never_reused(unit, units):
    """Issue 13: handles were numbered per instance, so fmi2SetFMUstate(B, A's first state)
    returned fmi2OK and restored B's own first state; a freed handle was issued again."""
    # fmpy's native logger proxy is one global: the instance started last gets every message.
    foreign, instances = [], []
    for other_unit in [units[name] for name in units if name != unit.name][:1]:
        other, _ = other_unit.started("other")
        foreign.append(other.getFMUstate())
        instances.append(other)
    a, _ = unit.started("a")
    b, log = unit.started("b")
    state_a, state_b = a.getFMUstate(), b.getFMUstate()
    assert state_a.value != state_b.value
    foreign.append(state_a)
    instances += [a, b]
    for state in foreign:
        with pytest.raises(FMICallException) as e:
            b.setFMUstate(state)
        assert e.value.status == 3
        assert any(f"{state.value:#x}" in m and "does not belong" in m for _, _, m in log.messages), log.text()
    freed = state_b.value
    b.freeFMUstate(state_b)
    assert b.getFMUstate().value not in (freed, state_a.value)
    with pytest.raises(FMICallException):
        b.setFMUstate(fmi2FMUstate(freed))
    for f in instances:
        f.freeInstance()


def test_corrupt_serialized_state_is_refused(unit):
    fmu, log = unit.started()
    with pytest.raises(FMICallException):
        fmu.deSerializeFMUstate(b"not a state at all")
    assert any("not a serialized state" in m for _, _, m in log.messages), log.text()
    state = fmu.getFMUstate()
    serialized = bytes(fmu.serializeFMUstate(state))
    with pytest.raises(FMICallException):
        fmu.deSerializeFMUstate(serialized + b"\x07" * 100)
    assert any(f"100 bytes follow the state's end at byte {len(serialized)}" in m for _, _, m in log.messages), log.text()
    fmu.freeInstance()


def reference_run(unit, name, inputs, n=300):
    fmu, _ = unit.started(name, inputs=inputs)
    _, rows = run(unit, fmu, 0.0, n, record=True)
    fmu.terminate()
    fmu.freeInstance()
    return rows


def test_two_instances_side_by_side_and_in_threads_are_independent(unit):
    a_inputs = EXERCISE.get(unit.name, {})
    b_inputs = {k: 0.5 * v for k, v in a_inputs.items()}
    a_alone = reference_run(unit, "a", a_inputs)
    b_alone = reference_run(unit, "b", b_inputs)
    # Interleaved in one thread.
    a, _ = unit.started("a", inputs=a_inputs)
    b, _ = unit.started("b", inputs=b_inputs)
    outputs = [v.valueReference for v in unit.outputs()]
    h = step_size(unit)
    rows_a, rows_b, t = [], [], 0.0
    for _ in range(300):
        a.doStep(t, h)
        b.doStep(t, h)
        t += h
        rows_a.append(a.getReal(outputs))
        rows_b.append(b.getReal(outputs))
    assert rows_a == a_alone and rows_b == b_alone
    # Concurrently in two threads.
    results = {}

    def worker(name, inputs):
        results[name] = reference_run(unit, name + "-thread", inputs)

    threads = [threading.Thread(target=worker, args=("a", a_inputs)), threading.Thread(target=worker, args=("b", b_inputs))]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert results["a"] == a_alone and results["b"] == b_alone


def test_a_normal_run_is_plausible_every_step(unit):
    """Issue 13: each unit returns fmi2Warning when a variable leaves its plausible range; the
    exercise inputs must not come near one."""
    from fmpy.fmi2 import fmi2True

    fmu, log = unit.started()
    h, t = step_size(unit), 0.0
    statuses = set()
    for _ in range(300):
        statuses.add(fmu.fmi2DoStep(fmu.component, t, h, fmi2True))
        t += h
    assert statuses == {0}, log.text()
    fmu.terminate()
    fmu.freeInstance()


def test_reset_restores_the_start_values(unit):
    fresh = reference_run(unit, "fresh", EXERCISE.get(unit.name, {}), n=50)
    fmu, _ = unit.started()
    run(unit, fmu, 0.0, 120)
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    unit.set(fmu, EXERCISE.get(unit.name, {}))
    fmu.exitInitializationMode()
    _, rows = run(unit, fmu, 0.0, 50, record=True)
    assert rows == fresh


def test_bad_steps_are_refused_and_stop_time_is_honoured(unit):
    h = step_size(unit)
    fmu, log = unit.started(stop_time=10 * h)
    for bad in (0.0, -h):
        with pytest.raises(FMICallException):
            fmu.doStep(0.0, bad)
    assert any("communicationStepSize" in m for _, _, m in log.messages), log.text()
    with pytest.raises(FMICallException):
        fmu.doStep(5 * h, h)
    assert any("expected currentCommunicationPoint" in m for _, _, m in log.messages), log.text()
    # Rounding in the communication point is tolerated.
    t = 0.0
    for _ in range(10):
        fmu.doStep(t * (1 + 1e-15), h)
        t += h
    with pytest.raises(FMICallException):
        fmu.doStep(t, h)
    assert any("stopTime" in m for _, _, m in log.messages), log.text()
    fmu.terminate()
    fmu.freeInstance()


def test_a_huge_step_is_discarded_at_once_naming_the_work_bound(unit):
    """Issue 13: fmi2DoStep(0, 1e9) hung three of the four units; every unit now refuses a step
    of more than 1e7 internal steps before doing any work."""
    fmu, log = unit.started()
    began = time.monotonic()
    with pytest.raises(FMICallException) as e:
        fmu.doStep(0.0, 1e9)
    assert time.monotonic() - began < 1.0
    assert e.value.status == 2  # fmi2Discard
    assert any("communicationStepSize" in m and "internal steps of" in m for _, _, m in log.messages), log.text()
    fmu.freeInstance()


def test_outputs_cannot_be_set_and_log_categories_are_checked(unit):
    fmu, log = unit.started()
    output = unit.outputs()[0]
    with pytest.raises(FMICallException):
        fmu.setReal([output.valueReference], [1.0])
    assert any(output.name in m and "cannot be set" in m for _, _, m in log.messages), log.text()
    with pytest.raises(FMICallException):
        fmu.setDebugLogging(True, ["logNonsense"])
    assert any("logNonsense" in m for _, _, m in log.messages), log.text()
    fmu.setDebugLogging(True, ["logCalls"])
    run(unit, fmu, 0.0, 1)
    assert any(c == "logCalls" and "fmi2DoStep" in m for _, c, m in log.messages), log.text()
    fmu.freeInstance()


def test_logging_on_without_categories_reports_warnings_not_every_call(unit):
    """What many masters do: loggingOn = true and no categories. Calls are not traced (a line
    per call would bury the warnings), errors still reach the importer."""
    fmu, log = unit.slave("quiet")
    fmu.instantiate(loggingOn=True, callbacks=log.callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    unit.set(fmu, EXERCISE.get(unit.name, {}))
    fmu.exitInitializationMode()
    fmu.setDebugLogging(True, [])
    run(unit, fmu, 0.0, 3)
    assert not log.messages, log.text()
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, -1.0)
    assert any(status >= 2 for status, _, _ in log.messages), log.text()
    fmu.freeInstance()


def test_unsupported_calls_say_so(unit):
    fmu, log = unit.started()
    with pytest.raises(FMICallException):
        fmu.getDirectionalDerivative([unit.outputs()[0].valueReference], [0], [1.0])
    with pytest.raises(FMICallException):
        fmu.setRealInputDerivatives([0], [1], [0.0])
    assert any("not supported" in m for _, _, m in log.messages), log.text()
    fmu.freeInstance()
