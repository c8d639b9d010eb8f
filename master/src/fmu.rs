//! A `.fmu` loaded the way any FMI 2.0 importer loads it: unzip into a temporary directory, read
//! `modelDescription.xml` (fmi-schema), load this host's binary (`binaries/linux64/<id>.so`,
//! `win64/<id>.dll` or `darwin64/<id>.dylib`) with libloading, resolve the FMI functions the
//! master calls and call `fmi2Instantiate` with the GUID and the `resources/` location. Nothing of
//! the unit's Rust code is linked; the C types are `fmi2::ffi`'s.

use std::ffi::{c_void, CStr, CString};
use std::path::Path;

// The status constants by path (`ffi::fmi2OK`): a bare lower-case constant in a pattern reads
// like a binding.
use fmi2::ffi::{
    self, fmi2Boolean, fmi2CallbackFunctions, fmi2CoSimulation, fmi2Component, fmi2Real,
    fmi2Status, fmi2String, fmi2Type, fmi2ValueReference,
};
use fmi_schema::fmi2::{Causality, Fmi2ModelDescription, ScalarVariableElement};

use super::archive::{self, Unpacked};
use super::slave::{Kind, Slave, VarInfo};
use crate::error::{Error, Status};

/// The FMI 2.0 platform this master runs on: the `binaries/` folder and the shared library's
/// extension the standard gives it (FMI 2.0.4 §2.3).
pub fn host_platform() -> Result<(&'static str, &'static str), Error> {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        Ok(("linux64", "so"))
    } else if cfg!(all(target_os = "windows", target_arch = "x86_64")) {
        Ok(("win64", "dll"))
    } else if cfg!(all(target_os = "macos", target_pointer_width = "64")) {
        Ok(("darwin64", "dylib"))
    } else {
        Err(Error::fmu(format!(
            "FMI 2.0 names no binaries/ folder for this host ({} {}): only linux64, win64, darwin64",
            std::env::consts::OS,
            std::env::consts::ARCH
        )))
    }
}

// The signatures of fmi2FunctionTypes.h, for the functions the master calls.
type GetVersion = unsafe extern "C" fn() -> fmi2String;
type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type FreeInstance = unsafe extern "C" fn(fmi2Component);
type SetupExperiment = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> fmi2Status;
type ComponentCall = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type SetReal = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
) -> fmi2Status;
type GetReal = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *mut fmi2Real,
) -> fmi2Status;
type SetInteger = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const ffi::fmi2Integer,
) -> fmi2Status;
type SetBoolean = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Boolean,
) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;

/// The FMI functions the master calls, resolved once at load time, so a missing symbol is an
/// error naming it rather than a failure in the middle of a run. The pointers are valid only
/// while the library they came from is loaded ([`FmuSlave`] keeps it).
struct Fmi2Functions {
    instantiate: Instantiate,
    free_instance: FreeInstance,
    setup_experiment: SetupExperiment,
    enter_initialization_mode: ComponentCall,
    exit_initialization_mode: ComponentCall,
    terminate: ComponentCall,
    get_real: GetReal,
    set_real: SetReal,
    set_integer: SetInteger,
    set_boolean: SetBoolean,
    do_step: DoStep,
}

impl Fmi2Functions {
    /// # Safety
    /// `library` is an FMI 2.0 binary: each `fmi2*` symbol has the standard's signature.
    unsafe fn resolve(library: &libloading::Library, path: &Path) -> Result<Self, String> {
        /// # Safety
        /// `T` is the symbol's true type.
        unsafe fn symbol<T: Copy>(
            library: &libloading::Library,
            path: &Path,
            name: &str,
        ) -> Result<T, String> {
            // SAFETY: by the caller; the copied pointer outlives the `Symbol` borrow, and the
            // caller keeps the library loaded as long as it is used.
            unsafe { library.get::<T>(name.as_bytes()) }
                .map(|symbol| *symbol)
                .map_err(|_| format!("{} does not export {name}", path.display()))
        }
        // SAFETY: by the caller.
        unsafe {
            let get_version: GetVersion = symbol(library, path, "fmi2GetVersion")?;
            // The version handshake importers make: the other signatures hold for "2.0" only.
            let version = get_version();
            let version = if version.is_null() {
                "NULL".to_string()
            } else {
                CStr::from_ptr(version).to_string_lossy().into_owned()
            };
            if version != "2.0" {
                return Err(format!(
                    "{}: fmi2GetVersion returned {version:?}, not \"2.0\"",
                    path.display()
                ));
            }
            Ok(Fmi2Functions {
                instantiate: symbol(library, path, "fmi2Instantiate")?,
                free_instance: symbol(library, path, "fmi2FreeInstance")?,
                setup_experiment: symbol(library, path, "fmi2SetupExperiment")?,
                enter_initialization_mode: symbol(library, path, "fmi2EnterInitializationMode")?,
                exit_initialization_mode: symbol(library, path, "fmi2ExitInitializationMode")?,
                terminate: symbol(library, path, "fmi2Terminate")?,
                get_real: symbol(library, path, "fmi2GetReal")?,
                set_real: symbol(library, path, "fmi2SetReal")?,
                set_integer: symbol(library, path, "fmi2SetInteger")?,
                set_boolean: symbol(library, path, "fmi2SetBoolean")?,
                do_step: symbol(library, path, "fmi2DoStep")?,
            })
        }
    }
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(ptr: *mut c_void);
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: libc calloc, as the FMI standard's examples pass.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn release(ptr: *mut c_void) {
    // SAFETY: pointers handed out by `allocate`.
    unsafe { free(ptr) }
}

/// The `binaries/<folder>` directories an FMU has, for the error when this host's is missing.
fn platforms_in(binaries: &Path) -> String {
    let mut folders: Vec<String> = std::fs::read_dir(binaries)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    folders.sort();
    if folders.is_empty() {
        "no binaries at all".into()
    } else {
        format!("binaries for {}", folders.join(", "))
    }
}

/// The `unit` of every `<ScalarVariable name=..><Real unit=../>` (fmi-schema 0.8 does not keep it).
pub fn real_units(xml: &str) -> Result<std::collections::HashMap<String, String>, Error> {
    Ok(scan(xml).map_err(Error::fmu)?.0)
}

/// What fmi-schema 0.8 does not keep, read with quick-xml: the `unit` of every `<Real>` and the
/// `start` of every `<Enumeration>` of the variables, by variable name.
type Scanned = (
    std::collections::HashMap<String, String>,
    std::collections::HashMap<String, i32>,
);

fn scan(xml: &str) -> Result<Scanned, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut units = std::collections::HashMap::new();
    let mut starts = std::collections::HashMap::new();
    let mut current: Option<String> = None;
    loop {
        match reader
            .read_event()
            .map_err(|e| format!("modelDescription.xml: {e}"))?
        {
            Event::Start(e) | Event::Empty(e) => {
                let attr = |key: &[u8]| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == key)
                        .and_then(|a| a.unescape_value().ok())
                        .map(|v| v.into_owned())
                };
                match e.name().as_ref() {
                    b"ScalarVariable" => current = attr(b"name"),
                    b"Real" => {
                        if let (Some(name), Some(unit)) = (current.as_ref(), attr(b"unit")) {
                            units.insert(name.clone(), unit);
                        }
                    }
                    // Inside TypeDefinitions an Enumeration has no start (and `current` is
                    // still None there: ModelVariables come after).
                    b"Enumeration" => {
                        if let (Some(name), Some(start)) = (current.as_ref(), attr(b"start")) {
                            let start = start.trim().parse::<i32>().map_err(|_| {
                                format!(
                                    "modelDescription.xml: {name}: Enumeration start=\"{start}\" is not an integer"
                                )
                            })?;
                            starts.insert(name.clone(), start);
                        }
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok((units, starts))
}

/// Description plus the variables with their Real units, read from the archive (bounded:
/// [`archive::read_text`]).
pub fn read_description_with_units(
    fmu: &Path,
) -> Result<(Fmi2ModelDescription, Vec<VarInfo>), Error> {
    let xml = archive::read_text(fmu, "modelDescription.xml")?;
    description_with_units(&xml).map_err(|e| e.in_file(fmu))
}

/// [`read_description_with_units`] of the text itself.
pub fn description_with_units(xml: &str) -> Result<(Fmi2ModelDescription, Vec<VarInfo>), Error> {
    let md = parse_description(xml)?;
    let (units, enumeration_starts) = scan(xml).map_err(Error::fmu)?;
    let mut vars = variables(&md);
    for v in &mut vars {
        if let Some(u) = units.get(&v.name) {
            v.unit = u.clone();
        }
        if let Some(start) = enumeration_starts.get(&v.name) {
            v.start = Some(f64::from(*start));
        }
    }
    Ok((md, vars))
}

/// An FMI 2.0 Co-Simulation description: the version is checked before the schema is applied
/// (a 1.0 or 3.0 description does not parse as 2.0, and the version is the clearer message).
pub fn parse_description(xml: &str) -> Result<Fmi2ModelDescription, Error> {
    use std::str::FromStr;
    match fmi_version(xml)? {
        Some(v) if v == "2.0" => {}
        Some(v) => {
            return Err(Error::fmu(format!(
                "modelDescription.xml: fmiVersion is \"{v}\", must be \"2.0\" (FMI 2.0)"
            )))
        }
        None => {
            return Err(Error::fmu(
                "modelDescription.xml has no fmiVersion: not an FMI description",
            ))
        }
    }
    Fmi2ModelDescription::from_str(xml)
        .map_err(|e| Error::fmu(format!("modelDescription.xml: {e}")))
}

/// The `fmiVersion` attribute of the root element.
pub fn fmi_version(xml: &str) -> Result<Option<String>, Error> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    loop {
        match reader
            .read_event()
            .map_err(|e| Error::fmu(format!("modelDescription.xml: {e}")))?
        {
            Event::Start(e) | Event::Empty(e) => {
                return Ok(e
                    .attributes()
                    .flatten()
                    .find(|a| a.key.as_ref() == b"fmiVersion")
                    .and_then(|a| a.unescape_value().ok())
                    .map(|v| v.into_owned()));
            }
            Event::Eof => return Ok(None),
            _ => {}
        }
    }
}

/// The variables of a description in the master's terms.
pub fn variables(md: &Fmi2ModelDescription) -> Vec<VarInfo> {
    md.model_variables
        .variables
        .iter()
        .map(|v| {
            let (kind, unit, start) = match &v.elem {
                ScalarVariableElement::Real(r) => (Kind::Real, String::new(), r.start),
                ScalarVariableElement::Integer(i) => {
                    (Kind::Integer, String::new(), i.start.map(f64::from))
                }
                // FMI 2.0 sets and reads an enumeration as an Integer, by item value; its
                // start (which fmi-schema 0.8 drops) is read by [`description_with_units`].
                ScalarVariableElement::Enumeration => (Kind::Integer, String::new(), None),
                ScalarVariableElement::Boolean(b) => (
                    Kind::Boolean,
                    String::new(),
                    b.start.map(|x| if x { 1.0 } else { 0.0 }),
                ),
                _ => (Kind::Other, String::new(), None),
            };
            let causality = causality_name(&v.causality);
            VarInfo {
                name: v.name.clone(),
                value_reference: v.value_reference,
                causality: causality.into(),
                variability: format!("{:?}", v.variability.unwrap_or_default()).to_lowercase(),
                kind,
                unit,
                start,
                description: v.description.clone().unwrap_or_default(),
            }
        })
        .collect()
}

/// An FMU unpacked and checked, ready to be instantiated (here, or in a unit host process:
/// [`super::isolated`]).
pub struct Unit {
    pub dir: Unpacked,
    pub description: Fmi2ModelDescription,
    pub vars: Vec<VarInfo>,
    /// This host's library, relative to `dir`: `binaries/<platform>/<modelIdentifier>.<ext>`.
    pub binary: String,
}

/// Unpack `fmu` ([`archive::unpack`]: nothing in it reaches outside it), read its description
/// (FMI 2.0 Co-Simulation) and find this host's library by its `modelIdentifier`.
pub fn open(fmu: &Path) -> Result<Unit, Error> {
    let shown = fmu.display();
    // The description first, from the archive: a wrong one is refused before anything unpacks.
    let xml = archive::read_text(fmu, "modelDescription.xml")?;
    let (description, vars) = description_with_units(&xml).map_err(|e| e.in_file(fmu))?;
    let id = description
        .co_simulation
        .as_ref()
        .map(|c| c.model_identifier.clone())
        .ok_or_else(|| {
            Error::fmu(format!(
                "{shown}: no CoSimulation element (FMI 2.0 Co-Simulation only)"
            ))
            .about(fmu)
        })?;
    let id = archive::library_name(&id).map_err(|e| e.in_file(fmu))?;
    let (folder, extension) = host_platform().map_err(|e| e.in_file(fmu))?;
    let binary = format!("binaries/{folder}/{id}.{extension}");
    let dir = archive::unpack(fmu)?;
    if !dir.0.join(&binary).is_file() {
        return Err(Error::fmu(format!(
            "{shown}: no {binary}, so no binary for this platform ({folder}); it has {}",
            platforms_in(&dir.0.join("binaries"))
        ))
        .about(fmu));
    }
    Ok(Unit {
        dir,
        description,
        vars,
        binary,
    })
}

/// One instance of a loaded FMU.
pub struct FmuSlave {
    name: String,
    vars: Vec<VarInfo>,
    component: fmi2Component,
    functions: Fmi2Functions,
    // Drop order matters: the instance is freed (in Drop) while the library is loaded and the
    // callbacks are alive; then the callbacks go, then the library closes, then the directory.
    _callbacks: Box<fmi2CallbackFunctions>,
    _library: libloading::Library,
    /// The unpacked FMU, when this instance owns it (a unit host's belongs to its parent).
    _dir: Option<Unpacked>,
    /// fmi2Terminate is due at the end: initialized and no fmi2Error/fmi2Fatal since (after
    /// either the standard allows only fmi2Reset and fmi2FreeInstance, after fmi2Fatal nothing).
    initialized: bool,
    fatal: bool,
}

/// The call `call` (at the step `(time, h)` for fmi2DoStep) of the instance `name` failed
/// unless it returned fmi2OK or fmi2Warning; the error says why in the unit's logged words.
fn check(
    status: fmi2Status,
    call: &str,
    step: Option<(f64, f64)>,
    name: &str,
) -> Result<(), Error> {
    let Some(failed) = Status::of(status) else {
        return Ok(());
    };
    let reason = super::logger::last_error(name);
    let what = match step {
        Some((time, h)) => format!("{call}(t = {time}, h = {h})"),
        None => call.to_string(),
    };
    let said = reason
        .as_ref()
        .map(|m| format!(": {m}"))
        .unwrap_or_default();
    Err(Error::Unit {
        unit: name.to_string(),
        call: call.to_string(),
        time: step.map(|(time, _)| time),
        status: Some(failed),
        reason,
        message: format!("{name}: {what} returned {failed}{said}"),
    })
}

impl FmuSlave {
    /// Load `fmu` and instantiate it as `instance_name`, in this process.
    pub fn load(fmu: &Path, instance_name: &str) -> Result<Self, Error> {
        let unit = open(fmu)?;
        let guid = unit.description.guid.clone();
        let dir = unit.dir.0.clone();
        Self::instantiate(
            &dir,
            &unit.binary,
            &guid,
            unit.vars,
            instance_name,
            Some(unit.dir),
        )
        .map_err(|e| e.in_file(fmu))
    }

    /// Load the library `binary` of the FMU unpacked in `dir` and instantiate it.
    pub fn instantiate(
        dir: &Path,
        binary: &str,
        guid: &str,
        vars: Vec<VarInfo>,
        instance_name: &str,
        owned: Option<Unpacked>,
    ) -> Result<Self, Error> {
        let library_path = dir.join(binary);
        // SAFETY: loading a shared library runs its initializers; that is what importing an FMU
        // means. The functions are resolved with the FMI 2.0 signatures (an FMI binary's).
        let (library, functions) = unsafe {
            let library = libloading::Library::new(&library_path)
                .map_err(|e| Error::fmu(format!("cannot load {binary}: {e}")))?;
            let functions =
                Fmi2Functions::resolve(&library, Path::new(binary)).map_err(Error::fmu)?;
            (library, functions)
        };
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(super::logger::drillsim_fmi2_logger),
            allocateMemory: Some(allocate),
            freeMemory: Some(release),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let name = CString::new(instance_name)
            .map_err(|_| Error::options(format!("instance name {instance_name:?} contains NUL")))?;
        let guid = CString::new(guid).map_err(|_| Error::fmu("the GUID contains NUL"))?;
        let resources = fmi2::resources::file_uri(&dir.join("resources")).map_err(Error::fmu)?;
        let resources =
            CString::new(resources).map_err(|_| Error::fmu("resource path contains NUL"))?;
        // SAFETY: every pointer is valid for the call; the callbacks outlive the instance (boxed,
        // dropped after it).
        let component = unsafe {
            (functions.instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        if component.is_null() {
            let reason = super::logger::last_error(instance_name);
            let said = reason
                .as_ref()
                .map(|m| format!(": {m}"))
                .unwrap_or_default();
            return Err(Error::Unit {
                unit: instance_name.to_string(),
                call: "fmi2Instantiate".into(),
                time: None,
                status: None,
                reason,
                message: format!("fmi2Instantiate returned NULL{said}"),
            });
        }
        Ok(FmuSlave {
            name: instance_name.to_string(),
            vars,
            component,
            functions,
            _callbacks: callbacks,
            _library: library,
            _dir: owned,
            initialized: false,
            fatal: false,
        })
    }
}

impl Slave for FmuSlave {
    fn name(&self) -> &str {
        &self.name
    }
    fn variables(&self) -> &[VarInfo] {
        &self.vars
    }
    fn enter_initialization(&mut self, start: f64, stop: f64) -> Result<(), Error> {
        // SAFETY: a live instance of the loaded library.
        check(
            unsafe { (self.functions.setup_experiment)(self.component, 0, 0.0, start, 1, stop) },
            "fmi2SetupExperiment",
            None,
            &self.name,
        )?;
        check(
            unsafe { (self.functions.enter_initialization_mode)(self.component) },
            "fmi2EnterInitializationMode",
            None,
            &self.name,
        )
    }
    fn exit_initialization(&mut self) -> Result<(), Error> {
        // SAFETY: a live instance of the loaded library.
        check(
            unsafe { (self.functions.exit_initialization_mode)(self.component) },
            "fmi2ExitInitializationMode",
            None,
            &self.name,
        )?;
        self.initialized = true;
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), Error> {
        let n = vrs.len().min(values.len());
        // SAFETY: both slices hold at least n elements.
        check(
            unsafe { (self.functions.set_real)(self.component, vrs.as_ptr(), n, values.as_ptr()) },
            "fmi2SetReal",
            None,
            &self.name,
        )
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), Error> {
        let n = vrs.len().min(values.len());
        // SAFETY: both slices hold at least n elements.
        check(
            unsafe {
                (self.functions.set_integer)(self.component, vrs.as_ptr(), n, values.as_ptr())
            },
            "fmi2SetInteger",
            None,
            &self.name,
        )
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), Error> {
        let values: Vec<fmi2Boolean> = values.iter().map(|&b| fmi2Boolean::from(b)).collect();
        let n = vrs.len().min(values.len());
        // SAFETY: both slices hold at least n elements.
        check(
            unsafe {
                (self.functions.set_boolean)(self.component, vrs.as_ptr(), n, values.as_ptr())
            },
            "fmi2SetBoolean",
            None,
            &self.name,
        )
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), Error> {
        let n = vrs.len().min(values.len());
        // SAFETY: both slices hold at least n elements.
        check(
            unsafe {
                (self.functions.get_real)(self.component, vrs.as_ptr(), n, values.as_mut_ptr())
            },
            "fmi2GetReal",
            None,
            &self.name,
        )
    }
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), Error> {
        // SAFETY: a live instance of the loaded library.
        let status = unsafe { (self.functions.do_step)(self.component, time, step, 1) };
        if status == ffi::fmi2Error || status == ffi::fmi2Fatal {
            self.initialized = false;
            self.fatal = status == ffi::fmi2Fatal;
        }
        check(status, "fmi2DoStep", Some((time, step)), &self.name)
    }
}

impl Drop for FmuSlave {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed exactly once; the library is still loaded.
        if self.fatal {
            return;
        }
        unsafe {
            if self.initialized {
                (self.functions.terminate)(self.component);
            }
            (self.functions.free_instance)(self.component);
        }
    }
}

/// A causality as modelDescription.xml spells it.
pub fn causality_name(causality: &Causality) -> &'static str {
    match causality {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_host_is_linux64_on_x86_64_linux() {
        if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
            assert_eq!(host_platform().ok(), Some(("linux64", "so")));
        }
    }

    /// A zip with a modelDescription.xml of `id` and the given entries.
    fn fake_fmu(path: &Path, id: &str, entries: &[(&str, &[u8])]) {
        use std::io::Write;
        let xml = format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{{0}}">
  <CoSimulation modelIdentifier="{id}"/>
  <ModelVariables/>
  <ModelStructure/>
</fmiModelDescription>"#
        );
        let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
        let options = zip::write::SimpleFileOptions::default();
        zip.start_file("modelDescription.xml", options).unwrap();
        zip.write_all(xml.as_bytes()).unwrap();
        for (name, bytes) in entries {
            zip.start_file(*name, options).unwrap();
            zip.write_all(bytes).unwrap();
        }
        zip.finish().unwrap();
    }

    fn load_error(fmu: &Path) -> String {
        match FmuSlave::load(fmu, "test") {
            Ok(_) => panic!("{} loaded", fmu.display()),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn an_fmu_without_this_platforms_binary_is_refused_naming_the_folder() {
        let (folder, extension) = host_platform().unwrap();
        let other = if folder == "win64" {
            "linux64/x.so"
        } else {
            "win64/x.dll"
        };
        let fmu =
            std::env::temp_dir().join(format!("drillsim-test-{}-noplat.fmu", std::process::id()));
        fake_fmu(&fmu, "x", &[(&format!("binaries/{other}"), b"")]);
        let message = load_error(&fmu);
        std::fs::remove_file(&fmu).ok();
        let other_folder = other.split('/').next().unwrap();
        assert!(
            message.contains(&format!("no binaries/{folder}/x.{extension}"))
                && message.contains(&format!("({folder})"))
                && message.contains(&format!("it has binaries for {other_folder}")),
            "{message}"
        );
    }

    #[test]
    fn a_library_missing_an_fmi_function_is_refused_naming_the_symbol_and_the_file() {
        // A shared library with fmi2GetVersion only, compiled here with the C compiler the
        // logger shim needs anyway; skipped where there is no gcc.
        let (folder, extension) = host_platform().unwrap();
        let work = std::env::temp_dir().join(format!("drillsim-test-{}-nosym", std::process::id()));
        std::fs::create_dir_all(&work).unwrap();
        let source = work.join("x.c");
        std::fs::write(
            &source,
            "const char *fmi2GetVersion(void) { return \"2.0\"; }\n",
        )
        .unwrap();
        let library = work.join(format!("x.{extension}"));
        let compiled = std::process::Command::new("gcc")
            .args(["-shared", "-fPIC", "-o"])
            .arg(&library)
            .arg(&source)
            .status()
            .is_ok_and(|s| s.success());
        if !compiled {
            eprintln!("skipped: gcc cannot build a shared library here");
            std::fs::remove_dir_all(&work).ok();
            return;
        }
        let fmu = work.join("x.fmu");
        let bytes = std::fs::read(&library).unwrap();
        fake_fmu(
            &fmu,
            "x",
            &[(&format!("binaries/{folder}/x.{extension}"), &bytes)],
        );
        let message = load_error(&fmu);
        std::fs::remove_dir_all(&work).ok();
        assert!(
            message.starts_with(&fmu.display().to_string())
                && message.contains(&format!(
                    "binaries/{folder}/x.{extension} does not export fmi2Instantiate"
                )),
            "{message}"
        );
    }
}
