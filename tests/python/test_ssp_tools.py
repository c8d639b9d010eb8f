"""drilling.ssp in the tools users run it in: libcosim (libcosimpy), ecos (ecospy) and fmpy.

Three parameter values changed in the SSP (in three units) are read back from each unit in
each tool: the values are bound at each component (what libcosim and ecos read; a set at the
system level they ignore, silently), and each unit reports the changed value. The SSP also
carries the scenario's communication step where libcosim and OMSimulator look for one, and
every FMU declares it as its DefaultExperiment."""

import pathlib
import tomllib
import xml.etree.ElementTree as ET
import zipfile

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.ssp.simulation import get_value, set_value
from fmpy.ssp.ssd import find_components, read_ssd

from drillsim_run import ROOT, UNITS, require

# The SSP 1.0 namespaces and those of the step annotations drilling.ssp carries (OMSimulator's,
# OSP's), registered so that a rewritten SystemStructure.ssd keeps its prefixes: OMSimulator and
# libcosim find the annotations by their prefixed names, not their namespaces.
NS = {
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)
SCENARIO = tomllib.loads((ROOT / "scenarios" / "septimus-horizontal.toml").read_text())
STEP, STOP = SCENARIO["simulation"]["step"], SCENARIO["simulation"]["stop_time"]

# (unit, parameter, changed value): parameters that leave the set runnable (a filter time,
# the string's rotary viscosity, the rock's damping), each 1.25 times the scenario's value.
CHANGES = [
    ("topdrive", "hook_load_filter_time", 0.25),
    ("drillstring", "rotational_viscosity", 0.0375),
    ("bitrock", "rock_damping", 1.875e5),
]


@pytest.fixture(scope="module")
def ssp(fmu_dir):
    require(fmu_dir, *UNITS)
    path = pathlib.Path(fmu_dir) / "drilling.ssp"
    if not path.exists():
        pytest.fail(f"{path} missing: drillsim build must write it next to the FMUs")
    return path


def ssd_root(ssp):
    with zipfile.ZipFile(ssp) as z:
        return ET.fromstring(z.read("SystemStructure.ssd"))


def component_parameters(root, component):
    """The ssv:Parameter elements bound at the component `component`."""
    (element,) = [c for c in root.iter(f"{{{NS['ssd']}}}Component") if c.get("name") == component]
    return element.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet/ssv:Parameters/ssv:Parameter", NS)


@pytest.fixture(scope="module")
def edited(ssp, tmp_path_factory):
    """A copy of drilling.ssp with the CHANGES written into the components' parameter sets."""
    root = ssd_root(ssp)
    for unit, name, value in CHANGES:
        (parameter,) = [p for p in component_parameters(root, unit) if p.get("name") == name]
        real = parameter.find("ssv:Real", NS)
        assert float(real.get("value")) == pytest.approx(value / 1.25, rel=1e-12), f"{unit}.{name} is bound at the scenario's value"
        real.set("value", repr(value))
    out = tmp_path_factory.mktemp("edited") / "drilling.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.namelist():
            data = ET.tostring(root, encoding="UTF-8", xml_declaration=True) if item == "SystemStructure.ssd" else src.read(item)
            dst.writestr(item, data)
    return out


def test_parameter_values_are_bound_at_each_component_and_only_there(ssp):
    root = ssd_root(ssp)
    system = root.find("ssd:System", NS)
    assert system.find("ssd:ParameterBindings", NS) is None, "no system-level set: no value applied twice"
    with zipfile.ZipFile(ssp) as z:
        for unit in UNITS:
            names = {p.get("name") for p in component_parameters(root, unit)}
            with z.open(f"resources/{unit}.fmu") as f:
                md = read_model_description(f)
            declared = {v.name for v in md.modelVariables if v.causality == "parameter"}
            assert names == declared, f"{unit}: every parameter, under the unit's own names"


def test_libcosim_applies_the_changed_values_and_takes_the_step_from_the_ssp(edited):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    execution = CosimExecution.from_ssp_file(str(edited))  # no step given: the SSP's
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    assert execution.step(1), "one step (initialization and a communication step)"
    status = execution.status()
    assert status.current_time * 1e-9 == pytest.approx(STEP, rel=1e-9), "libcosim stepped at the SSP's base step"
    for unit, name, value in CHANGES:
        index = execution.slave_index_from_instance_name(unit)
        (vr,) = [v.reference for v in execution.slave_variables(index) if v.name.decode() == name]
        (got,) = observer.last_real_values(index, [vr])
        assert got == pytest.approx(value, rel=1e-12), f"libcosim: {unit}.{name} = {got}, the SSP says {value}"


def test_ecos_applies_the_changed_values(edited):
    from ecospy.EcosSimulation import EcosSimulation

    set_name = SCENARIO["meta"]["name"]
    with EcosSimulation(step_size=STEP, ssp_path=str(edited)) as sim:
        # ecos applies a set when told its name (all components' sets of that name).
        sim.init(parameter_set=set_name)
        for unit, name, value in CHANGES:
            got = sim.get_real(f"{unit}::{name}")
            assert got == pytest.approx(value, rel=1e-12), f"ecos: {unit}.{name} = {got}, the SSP says {value}"
        sim.terminate()


def test_fmpy_applies_the_changed_values(edited, tmp_path):
    """fmpy's SSP reader gives each component its ParameterBindings; the values are set the
    way fmpy's SSP runtime sets a parameter (fmpy.ssp.simulation.set_value) before
    initialization, and read back from the instantiated FMU."""
    ssd = read_ssd(str(edited))  # validates SystemStructure.ssd against the SSP 1.0 XSD
    unzipped = tmp_path / "ssp"
    with zipfile.ZipFile(edited) as z:
        z.extractall(unzipped)
    components = {c.name: c for c in find_components(ssd.system)}
    for unit, name, value in CHANGES:
        c = components[unit]
        (binding,) = c.parameterBindings
        (values,) = binding.parameterValues
        md = read_model_description(str(unzipped / c.source))
        c.variables = {v.name: v for v in md.modelVariables}
        c.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(unzipped / c.source), unzipdir=str(tmp_path / unit)), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=unit)
        c.fmu.instantiate()
        c.fmu.setupExperiment(startTime=0.0)
        for p in values.parameters:
            set_value(c, p.name, p.value)
        c.fmu.enterInitializationMode()
        c.fmu.exitInitializationMode()
        got = get_value(c, name)
        c.fmu.terminate()
        c.fmu.freeInstance()
        assert got == pytest.approx(value, rel=1e-12), f"fmpy: {unit}.{name} = {got}, the SSP says {value}"


def test_every_fmu_declares_the_scenarios_step_and_stop_time(ssp):
    with zipfile.ZipFile(ssp) as z:
        for unit in UNITS:
            with z.open(f"resources/{unit}.fmu") as f:
                experiment = read_model_description(f).defaultExperiment
            assert float(experiment.stepSize) == STEP, unit
            assert float(experiment.stopTime) == STOP, unit
            assert float(experiment.startTime) == 0.0, unit


def test_the_ssd_carries_the_step_for_omsimulator_and_libcosim(ssp):
    root = ssd_root(ssp)
    (master,) = root.findall("ssd:System/ssd:Annotations/ssc:Annotation[@type='org.openmodelica']/oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
    assert master.get("description") == "oms-ma" and float(master.get("stepSize")) == STEP
    (algorithm,) = root.findall("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    assert float(algorithm.get("baseStepSize")) == STEP
    experiment = root.find("ssd:DefaultExperiment", NS)
    assert float(experiment.get("startTime")) == 0.0 and float(experiment.get("stopTime")) == STOP
