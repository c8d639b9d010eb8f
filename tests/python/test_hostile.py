"""The master and the tools as a trust boundary (README "Reliability"): SSPs, FMUs and command
lines from elsewhere never escape their archive, crash or hang drillsim, or run a silently wrong
system. Each finding of issue 22 is a case here, ending in a clear error and nothing left behind:
every drillsim here runs with its own TMPDIR, which must be empty afterwards.

The misbehaving unit is the vendor bit-rock FMU of tests/vendor built with -DHOSTILE
(tests/vendor/hostile.h): ACME_HOSTILE="segv:do_step:N" and the like make it crash, abort, exit
or hang in a chosen call, ACME_MARK makes its library's constructor leave a file."""

import os
import re
import shutil
import signal
import subprocess
import time
import zipfile

import pytest

import vendor
from drillsim_run import ROOT, require

DRILLSIM = ROOT / "target" / "release" / "drillsim"


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    reason = vendor.can_build()
    if reason is not None:
        pytest.skip(f"the vendor FMU cannot be built here: {reason}")
    if not DRILLSIM.exists():
        pytest.skip("needs target/release/drillsim (tests/run builds it)")
    return vendor.build_vendor_fmu(tmp_path_factory.mktemp("hostile"), defines=["HOSTILE", "_POSIX_C_SOURCE=200809L"], name="hostile_bit")


def drillsim(args, tmp_path, env=None, timeout=120):
    """Run drillsim with its own TMPDIR; return (CompletedProcess, seconds, what it left there)."""
    temp = tmp_path / "tmpdir"
    temp.mkdir(exist_ok=True)
    environment = {**os.environ, "TMPDIR": str(temp), **(env or {})}
    started = time.perf_counter()
    done = subprocess.run([str(DRILLSIM), *map(str, args)], capture_output=True, text=True, env=environment, timeout=timeout)
    return done, time.perf_counter() - started, sorted(p.name for p in temp.iterdir())


# ---- a unit that crashes, aborts, exits or hangs -------------------------------------------

CHECKS = [
    ("segv:do_step:3", "fmi2DoStep", r"crashed \(SIGSEGV, signal 11\)"),
    ("abort:instantiate", "fmi2Instantiate", r"crashed \(SIGABRT, signal 6\)"),
    ("exit:instantiate", "fmi2Instantiate", r"exited \(status 0"),
    ("hang:exit_init", "fmi2ExitInitializationMode", r"did not return within 2 s"),
]


@pytest.mark.parametrize("behaviour, call, how", CHECKS, ids=[c[0] for c in CHECKS])
def test_check_fmu_reports_a_crashing_exiting_or_hanging_unit_naming_the_call(hostile, tmp_path, behaviour, call, how):
    done, seconds, left = drillsim(["check-fmu", hostile, "--role", "bitrock", "--unit-timeout", "2"], tmp_path, {"ACME_HOSTILE": behaviour})
    text = done.stdout + done.stderr
    assert done.returncode != 0, text
    problem = [line for line in done.stdout.splitlines() if line.startswith("problem: sign test:")]
    assert problem and call in problem[0] and re.search(how, problem[0]), text
    assert "does not fit" in done.stderr, text
    assert seconds < 30, f"{seconds:.1f} s"
    assert left == [], left


def test_a_well_behaved_hostile_build_passes_check_fmu(hostile, tmp_path):
    """The cases above fail because of the misbehaviour, not because of the build."""
    done, _, left = drillsim(["check-fmu", hostile, "--role", "bitrock"], tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert left == []


@pytest.fixture(scope="module")
def hostile_ssp(hostile, fmu_dir, tmp_path_factory):
    require(fmu_dir, "topdrive", "drillstring", "bha", "bitrock")
    out = tmp_path_factory.mktemp("hostile-ssp") / "drilling.ssp"
    done = subprocess.run([str(DRILLSIM), "ssp", "--fmus", str(fmu_dir), "--replace", f"bitrock={hostile}", "--out", str(out)], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return out


def test_a_unit_crashing_mid_run_ends_the_run_with_its_name_call_and_time(hostile_ssp, tmp_path):
    done, _, left = drillsim(["run", "--ssp", hostile_ssp, "--stop", "1", "--no-plots", "--out", tmp_path / "out"], tmp_path, {"ACME_HOSTILE": "segv:do_step:200"})
    assert done.returncode != 0
    assert re.search(r"bitrock: the unit's process crashed \(SIGSEGV, signal 11\) during fmi2DoStep\(t = 0\.2", done.stderr), done.stderr[-2000:]
    assert left == [], left


def test_a_unit_hanging_mid_run_is_stopped_by_the_watchdog(hostile_ssp, tmp_path):
    done, seconds, left = drillsim(["run", "--ssp", hostile_ssp, "--stop", "1", "--no-plots", "--out", tmp_path / "out", "--unit-timeout", "2"], tmp_path, {"ACME_HOSTILE": "hang:do_step:100"})
    assert done.returncode != 0
    assert "bitrock: fmi2DoStep(t = 0.1" in done.stderr and "did not return within 2 s" in done.stderr, done.stderr[-2000:]
    assert seconds < 60
    assert left == [], left


def test_a_unit_that_prints_on_stdout_runs_unchanged(hostile_ssp, tmp_path):
    """The child's stdout is not the protocol's pipe: what a unit prints reaches the terminal."""
    quiet, _, _ = drillsim(["run", "--ssp", hostile_ssp, "--stop", "0.2", "--no-plots", "--out", tmp_path / "quiet"], tmp_path)
    loud, _, left = drillsim(["run", "--ssp", hostile_ssp, "--stop", "0.2", "--no-plots", "--out", tmp_path / "loud"], tmp_path, {"ACME_HOSTILE": "print:do_step:10"})
    assert quiet.returncode == 0 and loud.returncode == 0, loud.stderr[-2000:]
    assert "do_step says hello on stdout" in loud.stderr
    assert (tmp_path / "quiet" / "results.csv").read_bytes() == (tmp_path / "loud" / "results.csv").read_bytes()
    assert left == []


def test_isolation_changes_no_number(fmu_dir, tmp_path):
    """Our own units run in a child process (--isolate always) give the same bytes as in this
    process: the protocol passes every f64 unchanged."""
    require(fmu_dir, "topdrive", "drillstring", "bha", "bitrock")
    runs = {}
    for mode in ("never", "always"):
        done, _, left = drillsim(["run", "--fmus", fmu_dir, "--stop", "0.3", "--no-plots", "--out", tmp_path / mode, "--isolate", mode], tmp_path)
        assert done.returncode == 0, done.stderr[-2000:]
        assert left == []
        runs[mode] = (tmp_path / mode / "results.csv").read_bytes()
    assert runs["never"] == runs["always"]


def test_sigterm_stops_a_run_cleanly_and_leaves_no_temp_folders(fmu_dir, tmp_path):
    require(fmu_dir, "topdrive", "drillstring", "bha", "bitrock")
    temp = tmp_path / "tmpdir"
    temp.mkdir()
    run = subprocess.Popen([str(DRILLSIM), "run", "--fmus", str(fmu_dir), "--stop", "60", "--no-plots", "--out", str(tmp_path / "out"), "--isolate", "always"], env={**os.environ, "TMPDIR": str(temp)}, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (tmp_path / "out" / "results.csv").exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(0.5)
    assert sorted(p.name for p in temp.iterdir()), "the units' folders exist while the run goes"
    run.send_signal(signal.SIGTERM)
    _, err = run.communicate(timeout=30)
    assert "interrupted (Ctrl-C or SIGTERM)" in err, err[-2000:]
    assert list(temp.iterdir()) == []


# ---- archives that reach outside themselves ------------------------------------------------


def rewrite_zip(source, target, change=None, add=(), links=()):
    """Copy a zip, passing each (name, bytes) through `change` (None drops it), adding entries
    and symbolic links (name, target)."""
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as new:
        for item in old.infolist():
            data = old.read(item.filename)
            kept = (item.filename, data) if change is None else change(item.filename, data)
            if kept is not None:
                new.writestr(kept[0], kept[1])
        for name, data in add:
            new.writestr(name, data)
        for name, points_to in links:
            info = zipfile.ZipInfo(name)
            info.create_system = 3  # unix: the mode bits below are read
            info.external_attr = (0o120777 << 16)  # a symbolic link
            new.writestr(info, points_to)
    return target


def ssd_changed(ssp, target, edit):
    return rewrite_zip(ssp, target, lambda n, d: (n, edit(d.decode()).encode()) if n == "SystemStructure.ssd" else (n, d))


@pytest.fixture(scope="module")
def own_ssp(fmu_dir):
    require(fmu_dir, "topdrive", "drillstring", "bha", "bitrock")
    path = fmu_dir / "drilling.ssp"
    if not path.exists():
        pytest.skip("needs drilling.ssp (drillsim build writes it)")
    return path


def run_ssp(ssp, tmp_path, env=None):
    return drillsim(["run", "--ssp", ssp, "--stop", "0.01", "--no-plots", "--out", tmp_path / "out"], tmp_path, env)


@pytest.mark.parametrize("source", ["../bitrock.fmu", "ABSOLUTE", "URI", "resources/../../bitrock.fmu"])
def test_a_component_source_outside_the_archive_is_refused(own_ssp, fmu_dir, tmp_path, source):
    """ABSOLUTE and URI name a real copy of the unit outside the archive, in this test's folder."""
    outside = tmp_path / "bitrock.fmu"
    shutil.copy(fmu_dir / "bitrock.fmu", outside)
    source = {"ABSOLUTE": str(outside), "URI": outside.as_uri()}.get(source, source)
    bad = ssd_changed(own_ssp, tmp_path / "bad.ssp", lambda x: re.sub(r'source="resources/bitrock\.fmu"', f'source="{source}"', x))
    done, _, left = run_ssp(bad, tmp_path)
    assert done.returncode != 0
    assert "component bitrock: source" in done.stderr and source in done.stderr, done.stderr
    assert left == []


@pytest.mark.parametrize("entry", ["../../escaped.txt", "ABSOLUTE"])
def test_an_entry_outside_the_archive_is_refused_by_name(own_ssp, tmp_path, entry):
    if entry == "ABSOLUTE":
        entry = str(tmp_path / "escaped.txt")
    bad = rewrite_zip(own_ssp, tmp_path / "bad.ssp", add=[(entry, b"x")])
    done, _, left = run_ssp(bad, tmp_path)
    assert done.returncode != 0 and f"entry '{entry}' is refused" in done.stderr, done.stderr
    assert left == []


def test_a_symbolic_link_in_an_archive_is_refused(own_ssp, tmp_path):
    bad = rewrite_zip(own_ssp, tmp_path / "bad.ssp", links=[("resources/extra.fmu", str(tmp_path / "outside.txt"))])
    done, _, left = run_ssp(bad, tmp_path)
    assert done.returncode != 0 and "entry 'resources/extra.fmu' is refused: it is a symbolic link" in done.stderr, done.stderr
    assert left == []


def test_a_model_identifier_that_climbs_out_loads_no_library(hostile, own_ssp, tmp_path):
    """The library named by `modelIdentifier="../../evil"` would be outside binaries/; its
    constructor (which leaves ACME_MARK) must never run, in check-fmu or in a run."""
    folder, suffix = vendor.host_binary()
    with zipfile.ZipFile(hostile) as z:
        library = z.read(f"binaries/{folder}/acme_bit{suffix}")

    def change(name, data):
        if name == "modelDescription.xml":
            return name, data.replace(b'modelIdentifier="acme_bit"', b'modelIdentifier="../../evil"')
        return name, data

    bad_fmu = rewrite_zip(hostile, tmp_path / "evil.fmu", change, add=[(f"evil{suffix}", library)])
    mark = tmp_path / "constructor-ran"
    done, _, left = drillsim(["check-fmu", bad_fmu, "--role", "bitrock"], tmp_path, {"ACME_MARK": str(mark)})
    assert done.returncode != 0 and 'modelIdentifier "../../evil" is not a C identifier' in done.stdout + done.stderr, done.stdout + done.stderr
    bad_ssp = rewrite_zip(own_ssp, tmp_path / "bad.ssp", lambda n, d: (n, bad_fmu.read_bytes()) if n == "resources/bitrock.fmu" else (n, d))
    done, _, left = run_ssp(bad_ssp, tmp_path, {"ACME_MARK": str(mark)})
    assert done.returncode != 0 and "is not a C identifier" in done.stderr, done.stderr
    assert not mark.exists(), "the library outside binaries/ was loaded"
    assert left == []


# ---- an SSD whose structure is wrong -------------------------------------------------------

BIT_CONNECTION = re.compile(r'<ssd:Connection startElement="bha" startConnector="bit_speed" endElement="bitrock" endConnector="bit_speed"\s*/>')


def duplicate_name(x):
    return x.replace('<ssd:Component name="bha"', '<ssd:Component name="bitrock"', 1)


def extra_unconnected_bitrock(x):
    component = re.search(r'<ssd:Component name="bitrock".*?</ssd:Component>', x, re.S).group(0)
    return x.replace(component, component + component.replace('name="bitrock"', 'name="spare_bit"'), 1)


def input_driven_twice(x):
    line = BIT_CONNECTION.search(x).group(0)
    return x.replace(line, line + line.replace('startConnector="bit_speed"', 'startConnector="bit_velocity"'), 1)


def motion_cycle(x):
    line = BIT_CONNECTION.search(x).group(0)
    back = '<ssd:Connection startElement="bitrock" startConnector="bit_speed" endElement="bha" endConnector="top_speed"/>'
    return x.replace(line, line + back, 1)


def no_connections(x):
    return re.sub(r"<ssd:Connections>.*?</ssd:Connections>", "", x, flags=re.S)


SSD_CASES = [
    (duplicate_name, "two components are named bitrock"),
    (extra_unconnected_bitrock, "the component spare_bit is connected to nothing"),
    (input_driven_twice, "the input bitrock.bit_speed is driven by 2 connections (bha.bit_speed, bha.bit_velocity)"),
    (motion_cycle, "motion goes round in a circle"),
    (no_connections, "the system has no connections"),
]


@pytest.mark.parametrize("edit, message", SSD_CASES, ids=[c[0].__name__ for c in SSD_CASES])
def test_an_ssd_with_a_wrong_structure_is_refused_before_anything_loads(own_ssp, tmp_path, edit, message):
    original = zipfile.ZipFile(own_ssp).read("SystemStructure.ssd").decode()
    assert edit(original) != original, "the edit found nothing to change"
    bad = ssd_changed(own_ssp, tmp_path / "bad.ssp", edit)
    done, seconds, left = run_ssp(bad, tmp_path)
    assert done.returncode != 0 and "SystemStructure.ssd is refused" in done.stderr and message in done.stderr, done.stderr
    assert left == []


def test_a_component_that_is_not_fmi_2_is_refused(own_ssp, tmp_path):
    def fmi3(name, data):
        if name != "resources/bitrock.fmu":
            return name, data
        inner = tmp_path / "inner.fmu"
        inner.write_bytes(data)
        changed = rewrite_zip(inner, tmp_path / "inner3.fmu", lambda n, d: (n, d.replace(b'fmiVersion="2.0"', b'fmiVersion="3.0"')) if n == "modelDescription.xml" else (n, d))
        return name, changed.read_bytes()

    bad = rewrite_zip(own_ssp, tmp_path / "bad.ssp", fmi3)
    done, _, left = run_ssp(bad, tmp_path)
    assert done.returncode != 0 and 'component bitrock' in done.stderr and 'fmiVersion is "3.0", must be "2.0"' in done.stderr, done.stderr
    assert left == []


# ---- sizes ---------------------------------------------------------------------------------


def test_an_archive_that_inflates_past_the_bound_is_refused_before_it_fills_the_disk(hostile, tmp_path):
    """16 MB of zeros (16 kB compressed) against DRILLSIM_MAX_UNPACKED_MB=4 (the default is 2048)."""
    bomb = rewrite_zip(hostile, tmp_path / "bomb.fmu", add=[("resources/padding.bin", bytes(16 << 20))])
    assert bomb.stat().st_size < 1 << 20
    done, _, left = drillsim(["check-fmu", bomb, "--role", "bitrock"], tmp_path, {"DRILLSIM_MAX_UNPACKED_MB": "4"})
    text = done.stdout + done.stderr
    assert done.returncode != 0 and "would unpack to 16 MB, more than the 4 MB allowed (DRILLSIM_MAX_UNPACKED_MB)" in text, text
    assert left == []


def test_a_description_past_the_bound_is_refused_before_it_is_read(hostile, tmp_path):
    padded = rewrite_zip(hostile, tmp_path / "padded.fmu", lambda n, d: (n, d.replace(b"<ModelVariables>", b"<!--" + b"x" * (3 << 20) + b"--><ModelVariables>")) if n == "modelDescription.xml" else (n, d))
    done, _, left = drillsim(["check-fmu", padded, "--role", "bitrock"], tmp_path, {"DRILLSIM_MAX_DESCRIPTION_MB": "1"})
    text = done.stdout + done.stderr
    assert done.returncode != 0 and "modelDescription.xml is larger than the 1 MB allowed (DRILLSIM_MAX_DESCRIPTION_MB)" in text, text
    assert left == []


def test_a_write_that_fails_while_unpacking_is_reported_with_its_reason(hostile, tmp_path):
    """A full disk, played by the file-size limit (RLIMIT_FSIZE of 4 kB, SIGXFSZ ignored so the
    write fails instead of killing the process; a real full disk, a 600 kB tmpfs, gave "No
    space left on device (os error 28)" the same way): the system's reason reaches the
    message, and the half-unpacked folder is removed."""
    import resource

    def small_files():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))

    temp = tmp_path / "tmpdir"
    temp.mkdir()
    done = subprocess.run([str(DRILLSIM), "check-fmu", str(hostile), "--role", "bitrock"], capture_output=True, text=True, env={**os.environ, "TMPDIR": str(temp)}, preexec_fn=small_files, timeout=60)
    text = done.stdout + done.stderr
    assert done.returncode != 0 and re.search(r"cannot unpack .*hostile_bit\.fmu \(entry '[^']+'\) into .*: File too large \(os error 27\)", text), text
    assert list(temp.iterdir()) == []


# ---- command-line numbers ------------------------------------------------------------------

CLI_CASES = [
    (["--record", "0"], "--record 0: must be a positive number"),
    (["--record=-1"], "--record -1: must be a positive number"),
    (["--record", "nan"], "--record NaN: must be a positive number"),
    (["--window=-1"], "--window -1: must be a positive number"),
    (["--skip", "nosuch"], "--skip nosuch: no such unit"),
    (["--step", "1e9", "--stop", "0.05"], "longer than the run (0.05 s): not one step would be taken"),
    (["--step", "1e-300"], "steps, more than the 1e9 a run may take"),
    (["--unit-timeout", "0"], "--unit-timeout 0: must be a positive number"),
]


@pytest.mark.parametrize("args, message", CLI_CASES, ids=[" ".join(c[0]) for c in CLI_CASES])
def test_the_command_line_checks_its_numbers(fmu_dir, tmp_path, args, message):
    require(fmu_dir, "topdrive", "drillstring", "bha", "bitrock")
    done, seconds, left = drillsim(["run", "--fmus", fmu_dir, "--no-plots", "--out", tmp_path / "out", *args], tmp_path)
    assert done.returncode != 0 and message in done.stderr, done.stderr
    assert seconds < 10
    assert left == []


def test_an_ssp_stop_time_out_of_reason_is_refused(own_ssp, tmp_path):
    bad = ssd_changed(own_ssp, tmp_path / "bad.ssp", lambda x: re.sub(r'stopTime="[^"]*"', 'stopTime="1e300"', x, count=1))
    done, _, left = drillsim(["run", "--ssp", bad, "--no-plots", "--out", tmp_path / "out"], tmp_path)
    assert done.returncode != 0 and "more than the 1e9 a run may take" in done.stderr, done.stderr
    assert left == []


def test_a_scenario_step_that_would_never_end_fails_the_check(tmp_path):
    scenario = (ROOT / "scenarios" / "septimus-horizontal.toml").read_text()
    scenario = re.sub(r"(?m)^step\s*=.*$", "step = 1e-300", scenario, count=1)
    path = tmp_path / "tiny-step.toml"
    path.write_text(scenario)
    done, _, _ = drillsim(["check", path], tmp_path)
    assert done.returncode != 0 and "simulation:" in done.stderr and "more than the 1e9" in done.stderr, done.stderr
