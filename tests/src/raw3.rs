//! A minimal FMI 3.0 host over `libloading` for the FMI 3.0 archives of the project's FMUs
//! (`OUT/fmi3/<id>.fmu`), for tests that make the calls a conforming host would not. The
//! function types are the standard's (`fmi-sys`); messages are collected per instance
//! environment (each instance gets its own log).
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::{Arc, Mutex};

use fmi_sys::fmi3::*;
use libloading::Library;

pub use fmi_sys::fmi3::{fmi3Instance as Instance3, fmi3Status as Status3};
pub const OK: fmi3Status = fmi3Status_fmi3OK;
pub const ERROR: fmi3Status = fmi3Status_fmi3Error;

/// One logged message: status and text.
pub type Log = Arc<Mutex<Vec<(fmi3Status, String)>>>;

unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    if env.is_null() || message.is_null() {
        return;
    }
    let log = &*(env as *const Mutex<Vec<(fmi3Status, String)>>);
    let text = CStr::from_ptr(message).to_string_lossy().into_owned();
    if let Ok(mut l) = log.lock() {
        l.push((status, text));
    }
}

/// An extracted FMI 3.0 archive with its library loaded.
pub struct RawFmu3 {
    pub dir: tempfile::TempDir,
    pub lib: Library,
    pub xml: String,
    pub token: String,
    pub resources: String,
}

/// The FMI 3.0 archive of `model_identifier` in [`crate::fmu_dir`]`/fmi3`.
pub fn fmi3_path(model_identifier: &str) -> std::path::PathBuf {
    crate::fmu_dir()
        .join("fmi3")
        .join(format!("{model_identifier}.fmu"))
}

impl RawFmu3 {
    pub fn packaged(model_identifier: &str) -> Self {
        let path = fmi3_path(model_identifier);
        let dir = tempfile::tempdir().expect("temp dir");
        crate::raw::extract(&path, dir.path()).expect("extract the FMI 3.0 archive");
        let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))
            .expect("modelDescription.xml");
        let token = xml
            .split("instantiationToken=\"")
            .nth(1)
            .and_then(|s| s.split('"').next())
            .expect("instantiationToken")
            .to_string();
        let so = dir
            .path()
            .join(format!("binaries/x86_64-linux/{model_identifier}.so"));
        let lib = unsafe { Library::new(&so) }.expect("load the FMU's shared library");
        let resources = format!("{}/resources/", dir.path().display());
        Self {
            dir,
            lib,
            xml,
            token,
            resources,
        }
    }

    /// The function `name` of the standard's type `T` (a test failure when missing).
    pub fn function<T: Copy>(&self, name: &str) -> T {
        let symbol = format!("{name}\0");
        unsafe {
            *self
                .lib
                .get::<T>(symbol.as_bytes())
                .unwrap_or_else(|_| panic!("missing symbol {name}"))
        }
    }

    /// A Co-Simulation (or Model Exchange) instance with its own log; NULL when refused.
    pub fn instantiate(
        &self,
        model_exchange: bool,
        token: &str,
        resources: &str,
    ) -> (Instance3, Log) {
        let log: Log = Arc::new(Mutex::new(Vec::new()));
        let env = Arc::as_ptr(&log) as *mut c_void;
        let name = CString::new("raw3").unwrap();
        let token = CString::new(token).unwrap();
        let resources = CString::new(resources).unwrap();
        let c = unsafe {
            if model_exchange {
                let f: fmi3InstantiateModelExchangeTYPE =
                    self.function("fmi3InstantiateModelExchange");
                f.unwrap()(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    false,
                    false,
                    env,
                    Some(record),
                )
            } else {
                let f: fmi3InstantiateCoSimulationTYPE =
                    self.function("fmi3InstantiateCoSimulation");
                f.unwrap()(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    false,
                    false,
                    false,
                    false,
                    std::ptr::null(),
                    0,
                    env,
                    Some(record),
                    None,
                )
            }
        };
        (c, log)
    }

    /// A Co-Simulation instance with the archive's token and resources.
    pub fn co_simulation(&self) -> (Instance3, Log) {
        self.instantiate(false, &self.token, &self.resources)
    }

    /// The FMI 3.0 value reference of variable `name`, read from the description.
    pub fn vr(&self, name: &str) -> u32 {
        let head = format!("name=\"{name}\" valueReference=\"");
        self.xml
            .split(&head)
            .nth(1)
            .and_then(|s| s.split('"').next())
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("no variable {name}"))
    }
}

/// Did the log get an error message containing `text`?
pub fn logged(log: &Log, text: &str) -> bool {
    log.lock()
        .map(|l| l.iter().any(|(s, m)| *s >= ERROR && m.contains(text)))
        .unwrap_or(false)
}

/// `p` as a C string pointer for calls that take one.
pub fn c(p: &CStr) -> *const c_char {
    p.as_ptr()
}
