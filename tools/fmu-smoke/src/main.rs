//! `fmu-smoke`: a minimal FMI 2.0 Co-Simulation importer for the platform smoke test.
//!
//! It unzips an `.fmu`, loads the binary for the platform it was built for (`linux64/<id>.so`
//! or `win64/<id>.dll`), instantiates it with a real logger and allocator, runs initialization
//! with fixed inputs and a number of `fmi2DoStep`s, and prints every Real output with full
//! precision. Built for Linux and for `x86_64-pc-windows-gnu` (run under Wine), the two runs must
//! print the same numbers: that is the check that the win64 DLL works and computes what the
//! linux64 .so computes.
//!
//! ```text
//! fmu-smoke FILE.fmu [--steps N] [--every K] [--restore-at M] [--set NAME=VALUE]...
//! ```
//!
//! `--restore-at M`: after step M, save the FMU state, serialize it, deserialize it into a
//! second instance (initialized the same way), restore it there, free the first instance and
//! go on with the second. The printed outputs must not change; run under valgrind, the restored
//! instance's steps must read no uninitialised memory.
//!
//! Output (stdout): `<step> <name> <value>` for every Real output after initialization (step 0)
//! and after every K-th step, `%.16e`-style (17 significant digits: round-trips an f64).

use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_long, c_uint, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use quick_xml::events::{BytesStart, Event};

const PLATFORM: &str = if cfg!(windows) { "win64" } else { "linux64" };
const EXTENSION: &str = if cfg!(windows) { "dll" } else { "so" };

type Component = *mut c_void;
type Status = c_uint;
const OK: Status = 0;
const CO_SIMULATION: c_uint = 1;

/// `fmi2CallbackLogger`: variadic, so the loader's logger is defined in C (src/logger.c).
type Logger = Option<
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...),
>;

/// `fmi2CallbackFunctions` (fmi2FunctionTypes.h), field for field.
#[repr(C)]
struct CallbackFunctions {
    logger: Logger,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    component_environment: *mut c_void,
}

extern "C" {
    fn smoke_logger(
        environment: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    fn smoke_errors() -> c_long;
    fn smoke_reset_errors();
    fn smoke_last_message() -> *const c_char;
    fn smoke_calloc(count: usize, size: usize) -> *mut c_void;
    fn smoke_free(pointer: *mut c_void);
}

type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_uint,
    *const c_char,
    *const c_char,
    *const CallbackFunctions,
    c_int,
    c_int,
) -> Component;
type SetupExperiment = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status;
type ComponentCall = unsafe extern "C" fn(Component) -> Status;
type SetReal = unsafe extern "C" fn(Component, *const c_uint, usize, *const f64) -> Status;
type GetReal = unsafe extern "C" fn(Component, *const c_uint, usize, *mut f64) -> Status;
type DoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> Status;
type State = *mut c_void;
type GetState = unsafe extern "C" fn(Component, *mut State) -> Status;
type SetState = unsafe extern "C" fn(Component, State) -> Status;
type StateSize = unsafe extern "C" fn(Component, State, *mut usize) -> Status;
type SerializeState = unsafe extern "C" fn(Component, State, *mut c_char, usize) -> Status;
type DeserializeState = unsafe extern "C" fn(Component, *const c_char, usize, *mut State) -> Status;
type FreeInstance = unsafe extern "C" fn(Component);
type GetString = unsafe extern "C" fn() -> *const c_char;

struct Options {
    fmu: PathBuf,
    steps: usize,
    every: usize,
    /// Move to a second instance through a serialized FMU state after this step.
    restore_at: Option<usize>,
    inputs: Vec<(String, f64)>,
}

fn parse_args() -> Result<Options, String> {
    let mut args = std::env::args().skip(1);
    let mut options = Options {
        fmu: PathBuf::new(),
        steps: 300,
        every: 50,
        restore_at: None,
        inputs: Vec::new(),
    };
    let mut fmu = None;
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().ok_or_else(|| format!("{name} needs a value"));
        match arg.as_str() {
            "--steps" => {
                options.steps = value("--steps")?
                    .parse()
                    .map_err(|e| format!("--steps: {e}"))?
            }
            "--every" => {
                options.every = value("--every")?
                    .parse()
                    .map_err(|e| format!("--every: {e}"))?
            }
            "--restore-at" => {
                options.restore_at = Some(
                    value("--restore-at")?
                        .parse()
                        .map_err(|e| format!("--restore-at: {e}"))?,
                )
            }
            "--set" => {
                let pair = value("--set")?;
                let (name, number) = pair
                    .split_once('=')
                    .ok_or_else(|| format!("--set {pair}: expected NAME=VALUE"))?;
                let number = number.parse().map_err(|e| format!("--set {pair}: {e}"))?;
                options.inputs.push((name.to_string(), number));
            }
            _ if arg.starts_with("--") => return Err(format!("unknown option {arg}")),
            _ if fmu.is_none() => fmu = Some(PathBuf::from(arg)),
            _ => return Err(format!("unexpected argument {arg}")),
        }
    }
    options.fmu = fmu.ok_or(
        "usage: fmu-smoke FILE.fmu [--steps N] [--every K] [--restore-at M] [--set NAME=VALUE]...",
    )?;
    options.every = options.every.max(1);
    Ok(options)
}

/// What the loader needs from modelDescription.xml.
#[derive(Default)]
struct Description {
    guid: String,
    model_identifier: String,
    step_size: Option<f64>,
    /// Real variables: name → (value reference, causality).
    reals: Vec<(String, c_uint, String)>,
}

fn attribute(element: &BytesStart, name: &[u8]) -> Result<Option<String>, String> {
    for a in element.attributes() {
        let a = a.map_err(|e| format!("modelDescription.xml: {e}"))?;
        if a.key.as_ref() == name {
            return Ok(Some(
                a.unescape_value()
                    .map_err(|e| format!("modelDescription.xml: {e}"))?
                    .into_owned(),
            ));
        }
    }
    Ok(None)
}

fn read_description(xml: &str) -> Result<Description, String> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut d = Description::default();
    let mut variable: Option<(String, c_uint, String)> = None;
    loop {
        match reader
            .read_event()
            .map_err(|e| format!("modelDescription.xml: {e}"))?
        {
            Event::Start(e) | Event::Empty(e) => match e.name().as_ref() {
                b"fmiModelDescription" => d.guid = attribute(&e, b"guid")?.unwrap_or_default(),
                b"CoSimulation" => {
                    d.model_identifier = attribute(&e, b"modelIdentifier")?.unwrap_or_default()
                }
                b"DefaultExperiment" => {
                    d.step_size = attribute(&e, b"stepSize")?.and_then(|s| s.parse().ok())
                }
                b"ScalarVariable" => {
                    let name = attribute(&e, b"name")?.ok_or("ScalarVariable without name")?;
                    let vr = attribute(&e, b"valueReference")?
                        .ok_or_else(|| format!("{name}: no valueReference"))?;
                    let vr = vr
                        .parse()
                        .map_err(|e| format!("{name}: valueReference {vr}: {e}"))?;
                    let causality = attribute(&e, b"causality")?.unwrap_or_else(|| "local".into());
                    variable = Some((name, vr, causality));
                }
                b"Real" => d.reals.extend(variable.take()),
                _ => {}
            },
            Event::End(e) if e.name().as_ref() == b"ScalarVariable" => variable = None,
            Event::Eof => break,
            _ => {}
        }
    }
    if d.model_identifier.is_empty() {
        return Err("modelDescription.xml: no CoSimulation modelIdentifier".into());
    }
    Ok(d)
}

fn extract(fmu: &Path, into: &Path) -> Result<(), String> {
    let file =
        std::fs::File::open(fmu).map_err(|e| format!("cannot open {}: {e}", fmu.display()))?;
    let mut archive = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
    archive.extract(into).map_err(|e| {
        format!(
            "cannot unzip {} into {}: {e}",
            fmu.display(),
            into.display()
        )
    })
}

fn check(call: &str, status: Status) -> Result<(), String> {
    // SAFETY: reads a counter in src/logger.c.
    let errors = unsafe { smoke_errors() };
    if status != OK {
        return Err(format!("{call} returned status {status}"));
    }
    if errors > 0 {
        return Err(format!(
            "{call} returned OK but {errors} error message(s) were logged"
        ));
    }
    Ok(())
}

fn run(options: &Options, dir: &Path) -> Result<(), String> {
    extract(&options.fmu, dir)?;
    let xml_path = dir.join("modelDescription.xml");
    let xml = std::fs::read_to_string(&xml_path)
        .map_err(|e| format!("cannot read {}: {e}", xml_path.display()))?;
    let md = read_description(&xml)?;
    let library_path = dir
        .join("binaries")
        .join(PLATFORM)
        .join(format!("{}.{EXTENSION}", md.model_identifier));
    if !library_path.exists() {
        return Err(format!(
            "{} has no binaries/{PLATFORM}/{}.{EXTENSION}",
            options.fmu.display(),
            md.model_identifier
        ));
    }
    let by_name: HashMap<&str, (c_uint, &str)> = md
        .reals
        .iter()
        .map(|(n, vr, c)| (n.as_str(), (*vr, c.as_str())))
        .collect();
    let mut set_vrs = Vec::new();
    let mut set_values = Vec::new();
    for (name, value) in &options.inputs {
        match by_name.get(name.as_str()) {
            Some((vr, "input" | "parameter")) => {
                set_vrs.push(*vr);
                set_values.push(*value);
            }
            Some((_, causality)) => {
                return Err(format!("--set {name}: causality {causality} cannot be set"))
            }
            None => return Err(format!("--set {name}: no Real variable of that name")),
        }
    }
    let outputs: Vec<(&str, c_uint)> = md
        .reals
        .iter()
        .filter(|(_, _, c)| c == "output")
        .map(|(n, vr, _)| (n.as_str(), *vr))
        .collect();
    let output_vrs: Vec<c_uint> = outputs.iter().map(|o| o.1).collect();
    let h = md
        .step_size
        .ok_or("modelDescription.xml has no DefaultExperiment stepSize")?;

    // SAFETY: the library is an FMI 2.0 binary; every symbol is looked up with its standard
    // signature, every pointer passed lives until the call returns, and the component is used
    // only between a successful fmi2Instantiate and fmi2FreeInstance.
    unsafe {
        let library = libloading::Library::new(&library_path)
            .map_err(|e| format!("cannot load {}: {e}", library_path.display()))?;
        macro_rules! symbol {
            ($name:literal, $ty:ty) => {
                *library
                    .get::<$ty>(concat!($name, "\0").as_bytes())
                    .map_err(|e| format!("{}: {}: {e}", library_path.display(), $name))?
            };
        }
        let get_version = symbol!("fmi2GetVersion", GetString);
        let get_types_platform = symbol!("fmi2GetTypesPlatform", GetString);
        let instantiate = symbol!("fmi2Instantiate", Instantiate);
        let setup_experiment = symbol!("fmi2SetupExperiment", SetupExperiment);
        let enter_initialization = symbol!("fmi2EnterInitializationMode", ComponentCall);
        let exit_initialization = symbol!("fmi2ExitInitializationMode", ComponentCall);
        let set_real = symbol!("fmi2SetReal", SetReal);
        let get_real = symbol!("fmi2GetReal", GetReal);
        let do_step = symbol!("fmi2DoStep", DoStep);
        let terminate = symbol!("fmi2Terminate", ComponentCall);
        let free_instance = symbol!("fmi2FreeInstance", FreeInstance);
        let get_state = symbol!("fmi2GetFMUstate", GetState);
        let set_state = symbol!("fmi2SetFMUstate", SetState);
        let free_state = symbol!("fmi2FreeFMUstate", GetState);
        let state_size = symbol!("fmi2SerializedFMUstateSize", StateSize);
        let serialize_state = symbol!("fmi2SerializeFMUstate", SerializeState);
        let deserialize_state = symbol!("fmi2DeSerializeFMUstate", DeserializeState);

        let version = CStr::from_ptr(get_version()).to_string_lossy().into_owned();
        let types = CStr::from_ptr(get_types_platform())
            .to_string_lossy()
            .into_owned();
        eprintln!("fmu-smoke: {} (fmi2GetVersion {version}, fmi2GetTypesPlatform {types}), {} steps of {h} s", library_path.display(), options.steps);
        if version != "2.0" || types != "default" {
            return Err(format!("fmi2GetVersion {version:?} / fmi2GetTypesPlatform {types:?}: expected \"2.0\" / \"default\""));
        }

        let callbacks = CallbackFunctions {
            logger: Some(smoke_logger),
            allocate_memory: Some(smoke_calloc),
            free_memory: Some(smoke_free),
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        let name = CString::new("smoke").unwrap();
        let guid = CString::new(md.guid.clone()).map_err(|e| format!("guid: {e}"))?;
        let resources = CString::new(fmi2::resources::file_uri(&dir.join("resources"))?)
            .map_err(|e| format!("resource URI: {e}"))?;
        // The variadic logger across the C ABI: a wrong GUID must come back NULL with the
        // FMU's message formatted through the logger's "%s".
        let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let refused = instantiate(
            name.as_ptr(),
            CO_SIMULATION,
            wrong.as_ptr(),
            resources.as_ptr(),
            &callbacks,
            0,
            0,
        );
        let message = CStr::from_ptr(smoke_last_message())
            .to_string_lossy()
            .into_owned();
        if !refused.is_null() || smoke_errors() == 0 || !message.contains("fmuGUID") {
            return Err(format!(
                "a wrong GUID was not refused through the logger (last message {message:?})"
            ));
        }
        smoke_reset_errors();
        eprintln!("fmu-smoke: logger check passed (a wrong GUID was refused with {message:?})");
        let start = || -> Result<Component, String> {
            let c = instantiate(
                name.as_ptr(),
                CO_SIMULATION,
                guid.as_ptr(),
                resources.as_ptr(),
                &callbacks,
                0,
                0,
            );
            if c.is_null() {
                return Err("fmi2Instantiate returned NULL (see the log above)".into());
            }
            check(
                "fmi2SetupExperiment",
                setup_experiment(c, 0, 0.0, 0.0, 0, 0.0),
            )?;
            check("fmi2EnterInitializationMode", enter_initialization(c))?;
            if !set_vrs.is_empty() {
                check(
                    "fmi2SetReal",
                    set_real(c, set_vrs.as_ptr(), set_vrs.len(), set_values.as_ptr()),
                )?;
            }
            check("fmi2ExitInitializationMode", exit_initialization(c))?;
            Ok(c)
        };
        // The first instance's state, serialized, restored in a second one; the first is freed.
        let move_to_new_instance = |from: Component| -> Result<Component, String> {
            let mut state: State = std::ptr::null_mut();
            check("fmi2GetFMUstate", get_state(from, &mut state))?;
            let mut size = 0usize;
            check(
                "fmi2SerializedFMUstateSize",
                state_size(from, state, &mut size),
            )?;
            let mut bytes = vec![0 as c_char; size];
            check(
                "fmi2SerializeFMUstate",
                serialize_state(from, state, bytes.as_mut_ptr(), size),
            )?;
            check("fmi2FreeFMUstate", free_state(from, &mut state))?;
            free_instance(from);
            let to = start()?;
            let mut restored: State = std::ptr::null_mut();
            check(
                "fmi2DeSerializeFMUstate",
                deserialize_state(to, bytes.as_ptr(), size, &mut restored),
            )?;
            check("fmi2SetFMUstate", set_state(to, restored))?;
            check("fmi2FreeFMUstate", free_state(to, &mut restored))?;
            eprintln!("fmu-smoke: moved to a second instance through a {size}-byte state");
            Ok(to)
        };
        let mut c = start()?;
        let mut values = vec![0.0; output_vrs.len()];
        let print = |c: Component, values: &mut Vec<f64>, step: usize| -> Result<(), String> {
            check(
                "fmi2GetReal",
                get_real(
                    c,
                    output_vrs.as_ptr(),
                    output_vrs.len(),
                    values.as_mut_ptr(),
                ),
            )?;
            for ((name, _), value) in outputs.iter().zip(values.iter()) {
                println!("{step} {name} {value:.16e}");
            }
            Ok(())
        };
        print(c, &mut values, 0)?;
        for n in 0..options.steps {
            if options.restore_at == Some(n) {
                c = move_to_new_instance(c)?;
            }
            // Time is t0 + n·h, never accumulated.
            check("fmi2DoStep", do_step(c, n as f64 * h, h, 1))
                .map_err(|e| format!("step {n}: {e}"))?;
            if (n + 1) % options.every == 0 || n + 1 == options.steps {
                print(c, &mut values, n + 1)?;
            }
        }
        check("fmi2Terminate", terminate(c))?;
        free_instance(c);
        drop(library);
    }
    Ok(())
}

fn main() -> ExitCode {
    let options = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("fmu-smoke: {e}");
            return ExitCode::from(2);
        }
    };
    let stem = options
        .fmu
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("fmu")
        .to_string();
    let dir = std::env::temp_dir().join(format!(
        "fmu-smoke-{stem}-{PLATFORM}-{}",
        std::process::id()
    ));
    let result = run(&options, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-smoke: {}: {e}", options.fmu.display());
            ExitCode::FAILURE
        }
    }
}
