"""Shared fixtures: the FMUs built by the project's own exporter, and a capturing logger."""

import os
import pathlib
import subprocess
from ctypes import byref

import pytest
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy
from fmpy import extract

ROOT = pathlib.Path(__file__).resolve().parents[2]

# Inputs that make each unit do something non-trivial, for the generic contract checks.
# A unit that lands adds its entry here; the contract tests then run for it automatically.
EXERCISE = {
    "bitrock": {"bit_position": 2e-4, "bit_velocity": 5e-3, "bit_speed": 18.9},
    "bitrock_rgd": {"bit_position": 2e-4, "bit_velocity": 5e-3, "bit_speed": 18.9},
    "bitrock_table": {"bit_position": 2e-4, "bit_velocity": 5e-3, "bit_speed": 18.9},
    "topdrive": {"quill_force": -300e3, "quill_torque": 5e3, "speed_setpoint": 5.2},
    "drillstring": {"top_velocity": -0.1, "top_speed": 5.2, "bottom_force": -50e3, "mud_flow_rate": 0.022},
    "bha": {"top_speed": 5.2, "bit_force": 50e3, "bit_torque": 1e3, "mud_flow_rate": 0.022},
}


@pytest.fixture(scope="session")
def fmu_dir():
    """Directory with the .fmu files: DRILLSIM_FMU_DIR if set (tests/run builds once), else
    build them now with `drillsim build`."""
    given = os.environ.get("DRILLSIM_FMU_DIR")
    if given:
        return pathlib.Path(given)
    out = ROOT / "target" / "fmus"
    subprocess.run(["cargo", "run", "--release", "-q", "-p", "drillsim", "--", "build", "--out", str(out)], cwd=ROOT, check=True)
    return out


def available_units(directory):
    return sorted(p.stem for p in pathlib.Path(directory).glob("*.fmu"))


# Every logger handed to an FMU stays alive to the end of the session: fmpy's logger proxy keeps
# the last Python logger in one global slot, and an FMU instantiated later with fmpy's default
# callbacks (the fmpy master) logs through it. Freed with its test, the next warning an FMU
# logged called freed memory and crashed the test process.
_LOGGERS = []


class Log:
    """An fmi2CallbackLogger that keeps every message (status, category, text)."""

    def __init__(self):
        _LOGGERS.append(self)
        self.messages = []

        def logger(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        addLoggerProxy(byref(self.callbacks))  # formats the variadic message for Python

    def text(self):
        return "\n".join(f"[{s}] {c}: {m}" for s, c, m in self.messages)


class Unit:
    """One extracted FMU and a way to open low-level FMU2Slave instances of it."""

    def __init__(self, fmu_path, tmp_root):
        self.path = fmu_path
        self.name = fmu_path.stem
        self.md = read_model_description(str(fmu_path))
        self.dir = extract(str(fmu_path), unzipdir=str(tmp_root / self.name))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}

    def slave(self, instance_name="instance", guid=None):
        log = Log()
        md = self.md
        if guid is not None:
            md = read_model_description(str(self.path))
            md.guid = guid
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.dir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance_name)
        fmu.log = log
        return fmu, log

    def started(self, instance_name="instance", inputs=None, stop_time=None):
        """An instance through initialization, with the exercise inputs set."""
        fmu, log = self.slave(instance_name)
        fmu.instantiate(callbacks=log.callbacks)
        fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        fmu.enterInitializationMode()
        self.set(fmu, inputs if inputs is not None else EXERCISE.get(self.name, {}))
        fmu.exitInitializationMode()
        return fmu, log

    def set(self, fmu, values):
        if values:
            fmu.setReal([self.vr[k] for k in values], list(values.values()))

    def outputs(self):
        return [v for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"]


@pytest.fixture(scope="session")
def units(fmu_dir, tmp_path_factory):
    root = tmp_path_factory.mktemp("extracted")
    return {name: Unit(fmu_dir / f"{name}.fmu", root) for name in available_units(fmu_dir)}


def pytest_generate_tests(metafunc):
    """Parametrize `unit_name` over every FMU the exporter wrote."""
    if "unit_name" in metafunc.fixturenames:
        directory = os.environ.get("DRILLSIM_FMU_DIR", str(ROOT / "target" / "fmus"))
        names = available_units(directory) or ["bitrock"]
        metafunc.parametrize("unit_name", names)
