//! A `.fmu` loaded the way any FMI 2.0 importer loads it: unzip into a temporary directory, read
//! `modelDescription.xml` (fmi-schema), dlopen `binaries/linux64/<modelIdentifier>.so` (fmi-sys's
//! generated `Fmi2Binding`, a libloading wrapper) and call `fmi2Instantiate` with the GUID and
//! the `resources/` location. Nothing of the unit's Rust code is linked.

use std::ffi::{c_void, CString};
use std::io::Read;
use std::path::{Path, PathBuf};

use fmi_schema::fmi2::{Causality, Fmi2ModelDescription, ScalarVariableElement};
use fmi_sys::fmi2 as sys;

use super::slave::{Kind, Slave, VarInfo};

/// Functions the master calls; checked at load time so a missing symbol is an error, not a
/// panic inside the binding.
const REQUIRED: [&str; 10] = [
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2GetReal",
    "fmi2SetReal",
    "fmi2DoStep",
    "fmi2GetVersion",
];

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

/// An unzipped FMU directory, removed when dropped.
struct Unzipped(PathBuf);

impl Drop for Unzipped {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn unzip(fmu: &Path) -> Result<Unzipped, String> {
    let file =
        std::fs::File::open(fmu).map_err(|e| format!("cannot open {}: {e}", fmu.display()))?;
    let mut archive = zip::ZipArchive::new(file)
        .map_err(|e| format!("{} is not a zip archive: {e}", fmu.display()))?;
    let stem = fmu.file_stem().and_then(|s| s.to_str()).unwrap_or("fmu");
    let dir = std::env::temp_dir().join(format!(
        "drillsim-{}-{stem}-{}",
        std::process::id(),
        unique()
    ));
    let unzipped = Unzipped(dir.clone());
    archive
        .extract(&dir)
        .map_err(|e| format!("cannot unzip {} into {}: {e}", fmu.display(), dir.display()))?;
    Ok(unzipped)
}

fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// The `unit` of every `<ScalarVariable name=..><Real unit=../>` (fmi-schema 0.8 does not keep it).
pub fn real_units(xml: &str) -> Result<std::collections::HashMap<String, String>, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut units = std::collections::HashMap::new();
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
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(units)
}

/// Description plus the variables with their Real units, read from the archive.
pub fn read_description_with_units(
    fmu: &Path,
) -> Result<(Fmi2ModelDescription, Vec<VarInfo>), String> {
    let file =
        std::fs::File::open(fmu).map_err(|e| format!("cannot open {}: {e}", fmu.display()))?;
    let mut archive = zip::ZipArchive::new(file)
        .map_err(|e| format!("{} is not a zip archive: {e}", fmu.display()))?;
    let mut entry = archive
        .by_name("modelDescription.xml")
        .map_err(|e| format!("{}: no modelDescription.xml: {e}", fmu.display()))?;
    let mut xml = String::new();
    entry
        .read_to_string(&mut xml)
        .map_err(|e| format!("{}: cannot read modelDescription.xml: {e}", fmu.display()))?;
    let md = parse_description(&xml).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let units = real_units(&xml).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut vars = variables(&md);
    for v in &mut vars {
        if let Some(u) = units.get(&v.name) {
            v.unit = u.clone();
        }
    }
    Ok((md, vars))
}

pub fn parse_description(xml: &str) -> Result<Fmi2ModelDescription, String> {
    use std::str::FromStr;
    Fmi2ModelDescription::from_str(xml).map_err(|e| format!("modelDescription.xml: {e}"))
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
                ScalarVariableElement::Boolean(b) => (
                    Kind::Boolean,
                    String::new(),
                    b.start.map(|x| if x { 1.0 } else { 0.0 }),
                ),
                _ => (Kind::Other, String::new(), None),
            };
            let causality = match v.causality {
                Causality::Parameter => "parameter",
                Causality::CalculatedParameter => "calculatedParameter",
                Causality::Input => "input",
                Causality::Output => "output",
                Causality::Local => "local",
                Causality::Independent => "independent",
            };
            VarInfo {
                name: v.name.clone(),
                value_reference: v.value_reference,
                causality: causality.into(),
                kind,
                unit,
                start,
                description: v.description.clone().unwrap_or_default(),
            }
        })
        .collect()
}

/// One instance of a loaded FMU.
pub struct FmuSlave {
    name: String,
    vars: Vec<VarInfo>,
    // Field order matters for drop: the instance is freed (in Drop) before the library closes.
    component: sys::fmi2Component,
    callbacks: Box<sys::fmi2CallbackFunctions>,
    lib: sys::Fmi2Binding,
    _dir: Unzipped,
    initialized: bool,
}

fn check(status: sys::fmi2Status, what: &str, name: &str) -> Result<(), String> {
    match status {
        sys::fmi2Status_fmi2OK | sys::fmi2Status_fmi2Warning => Ok(()),
        s => {
            let label = match s {
                sys::fmi2Status_fmi2Discard => "fmi2Discard",
                sys::fmi2Status_fmi2Error => "fmi2Error",
                sys::fmi2Status_fmi2Fatal => "fmi2Fatal",
                _ => "unknown status",
            };
            let reason = super::logger::last_error(name)
                .map(|m| format!(": {m}"))
                .unwrap_or_default();
            Err(format!("{name}: {what} returned {label}{reason}"))
        }
    }
}

impl FmuSlave {
    /// Load `fmu` and instantiate it as `instance_name`.
    pub fn load(fmu: &Path, instance_name: &str) -> Result<Self, String> {
        super::logger::install();
        let (md, vars) = read_description_with_units(fmu)?;
        let id = md
            .co_simulation
            .as_ref()
            .map(|c| c.model_identifier.clone())
            .ok_or_else(|| format!("{}: no CoSimulation element", fmu.display()))?;
        let dir = unzip(fmu)?;
        let library = dir
            .0
            .join("binaries")
            .join("linux64")
            .join(format!("{id}.so"));
        // SAFETY: loading a shared library runs its initializers; that is what importing an FMU means.
        let lib = unsafe { sys::Fmi2Binding::new(&library) }
            .map_err(|e| format!("cannot load {}: {e}", library.display()))?;
        for symbol in REQUIRED {
            if !has_symbol(&lib, symbol) {
                return Err(format!(
                    "{}: {} does not export {symbol}",
                    fmu.display(),
                    library.display()
                ));
            }
        }
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(sys::logger::callback_logger_handler),
            allocateMemory: Some(allocate),
            freeMemory: Some(release),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let name = CString::new(instance_name)
            .map_err(|_| format!("instance name {instance_name:?} contains NUL"))?;
        let guid = CString::new(md.guid.clone())
            .map_err(|_| format!("{}: GUID contains NUL", fmu.display()))?;
        let resources = CString::new(format!("file://{}/", dir.0.join("resources").display()))
            .map_err(|_| "resource path contains NUL".to_string())?;
        // SAFETY: every pointer is valid for the call; callbacks outlive the instance (boxed, freed after it).
        let component = unsafe {
            lib.fmi2Instantiate(
                name.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        if component.is_null() {
            let reason = super::logger::last_error(instance_name)
                .map(|m| format!(": {m}"))
                .unwrap_or_default();
            return Err(format!(
                "{}: fmi2Instantiate returned NULL{reason}",
                fmu.display()
            ));
        }
        Ok(FmuSlave {
            name: instance_name.to_string(),
            vars,
            component,
            callbacks,
            lib,
            _dir: dir,
            initialized: false,
        })
    }
}

fn has_symbol(lib: &sys::Fmi2Binding, symbol: &str) -> bool {
    match symbol {
        "fmi2Instantiate" => lib.fmi2Instantiate.is_ok(),
        "fmi2FreeInstance" => lib.fmi2FreeInstance.is_ok(),
        "fmi2SetupExperiment" => lib.fmi2SetupExperiment.is_ok(),
        "fmi2EnterInitializationMode" => lib.fmi2EnterInitializationMode.is_ok(),
        "fmi2ExitInitializationMode" => lib.fmi2ExitInitializationMode.is_ok(),
        "fmi2Terminate" => lib.fmi2Terminate.is_ok(),
        "fmi2GetReal" => lib.fmi2GetReal.is_ok(),
        "fmi2SetReal" => lib.fmi2SetReal.is_ok(),
        "fmi2DoStep" => lib.fmi2DoStep.is_ok(),
        "fmi2GetVersion" => lib.fmi2GetVersion.is_ok(),
        _ => false,
    }
}

impl Slave for FmuSlave {
    fn name(&self) -> &str {
        &self.name
    }
    fn variables(&self) -> &[VarInfo] {
        &self.vars
    }
    fn enter_initialization(&mut self, start: f64, stop: f64) -> Result<(), String> {
        // SAFETY: a live instance of this library.
        check(
            unsafe {
                self.lib
                    .fmi2SetupExperiment(self.component, 0, 0.0, start, 1, stop)
            },
            "fmi2SetupExperiment",
            &self.name,
        )?;
        check(
            unsafe { self.lib.fmi2EnterInitializationMode(self.component) },
            "fmi2EnterInitializationMode",
            &self.name,
        )
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        // SAFETY: a live instance of this library.
        check(
            unsafe { self.lib.fmi2ExitInitializationMode(self.component) },
            "fmi2ExitInitializationMode",
            &self.name,
        )?;
        self.initialized = true;
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        let n = vrs.len().min(values.len());
        // SAFETY: both slices hold at least n elements.
        check(
            unsafe {
                self.lib
                    .fmi2SetReal(self.component, vrs.as_ptr(), n, values.as_ptr())
            },
            "fmi2SetReal",
            &self.name,
        )
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        let n = vrs.len().min(values.len());
        // SAFETY: both slices hold at least n elements.
        check(
            unsafe {
                self.lib
                    .fmi2GetReal(self.component, vrs.as_ptr(), n, values.as_mut_ptr())
            },
            "fmi2GetReal",
            &self.name,
        )
    }
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), String> {
        // SAFETY: a live instance of this library.
        check(
            unsafe { self.lib.fmi2DoStep(self.component, time, step, 1) },
            &format!("fmi2DoStep(t = {time}, h = {step})"),
            &self.name,
        )
    }
}

impl Drop for FmuSlave {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed exactly once; the library is still loaded.
        unsafe {
            if self.initialized {
                self.lib.fmi2Terminate(self.component);
            }
            self.lib.fmi2FreeInstance(self.component);
        }
        let _ = &self.callbacks;
    }
}
