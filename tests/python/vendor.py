"""A unit from elsewhere, for the tests: build the C bit-rock FMU of tests/vendor (acme_bit.fmu)
with gcc. (`drillsim ssp --replace bitrock=acme_bit.fmu` puts it into an SSP.)

`build_vendor_fmu` compiles tests/vendor/bitrock_vendor.c against the FMI 2.0 headers fmpy
ships (fmpy/c-code) and zips it with the hand-written modelDescription.xml. Variants for the
refusal tests: `defines=["REVERSED_SIGN"]` (the force reported positive in tension) and
`rename={"bit_force": "bit_load"}` (a port variable under another name, in the description)."""

import pathlib
import platform
import shutil
import subprocess
import zipfile

import fmpy

VENDOR = pathlib.Path(__file__).resolve().parents[1] / "vendor"
MODEL_IDENTIFIER = "acme_bit"


def host_binary():
    """The FMI 2.0 binaries/ folder and library suffix of this machine (FMI 2.0.4 §2.3)."""
    system, machine = platform.system(), platform.machine().lower()
    if machine not in ("x86_64", "amd64", "arm64", "aarch64"):
        raise RuntimeError(f"FMI 2.0 names no 64-bit binaries/ folder for {system} {machine}")
    if system == "Linux":
        return "linux64", ".so"
    if system == "Darwin":
        return "darwin64", ".dylib"
    raise RuntimeError(f"tests/vendor is built with gcc as a shared library on Linux or macOS, not {system}")


def can_build():
    """Why the vendor FMU cannot be built here, or None if it can."""
    if shutil.which("gcc") is None:
        return "gcc is not on PATH"
    try:
        host_binary()
    except RuntimeError as e:
        return str(e)
    return None


def build_vendor_fmu(out_dir, defines=(), rename=None, name=MODEL_IDENTIFIER):
    """Compile tests/vendor/bitrock_vendor.c and write `out_dir/<name>.fmu`; returns its path.

    `defines` are C macros (-D); `rename` maps variable names of the description to new ones
    (the C code knows its variables by value reference only, so the binary is unchanged)."""
    out_dir = pathlib.Path(out_dir)
    folder, suffix = host_binary()
    build = out_dir / f"{name}-build"
    build.mkdir(parents=True, exist_ok=True)
    library = build / f"{MODEL_IDENTIFIER}{suffix}"
    headers = pathlib.Path(fmpy.__file__).parent / "c-code"
    command = ["gcc", "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", "-shared", "-fPIC", f"-I{headers}"]
    command += [f"-D{d}" for d in defines]
    command += [str(VENDOR / "bitrock_vendor.c"), "-o", str(library), "-lm"]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr}")
    description = (VENDOR / "modelDescription.xml").read_text(encoding="utf-8")
    for old, new in (rename or {}).items():
        quoted = f'name="{old}"'
        if description.count(quoted) != 1:
            raise ValueError(f"{old}: not exactly one variable of that name in tests/vendor/modelDescription.xml")
        description = description.replace(quoted, f'name="{new}"')
    fmu = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("modelDescription.xml", description)
        archive.write(library, f"binaries/{folder}/{MODEL_IDENTIFIER}{suffix}")
    return fmu
