//! A minimal FMI 2.0 Co-Simulation host over `libloading`, for tests that need to make
//! calls a conforming host would not. Log messages are collected per instance name.
#![allow(non_camel_case_types, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use libloading::{Library, Symbol};

pub type Component = *mut c_void;
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;

/// The 34 functions of the FMI 2.0 Co-Simulation API, spelled out here independently of the
/// export layer, for the tests of each FMU's symbol table.
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<unsafe extern "C" fn()>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub component_environment: *mut c_void,
}

extern "C" {
    fn quadload_test_logger();
}

/// One logged message.
#[derive(Clone, Debug)]
pub struct LogLine {
    pub instance: String,
    pub status: Status,
    pub category: String,
    pub message: String,
}

static LOG: Mutex<Vec<LogLine>> = Mutex::new(Vec::new());

#[no_mangle]
unsafe extern "C" fn quadload_test_record_log(
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    let line = LogLine {
        instance: s(instance),
        status,
        category: s(category),
        message: s(message),
    };
    if let Ok(mut log) = LOG.lock() {
        log.push(line);
    }
}

/// Messages logged so far by instances named `instance`.
pub fn log_of(instance: &str) -> Vec<LogLine> {
    LOG.lock()
        .map(|l| {
            l.iter()
                .filter(|m| m.instance == instance)
                .cloned()
                .collect()
        })
        .unwrap_or_default()
}

/// Does the log of `instance` hold an error message containing `text`?
pub fn logged_error(instance: &str, text: &str) -> bool {
    log_of(instance)
        .iter()
        .any(|m| m.status >= ERROR && m.message.contains(text))
}

/// An extracted FMU with its library loaded.
pub struct RawFmu {
    pub dir: tempfile::TempDir,
    pub lib: Library,
    pub xml: String,
    pub guid: String,
    pub callbacks: Box<CallbackFunctions>,
}

pub fn extract(fmu: &Path, into: &Path) -> std::io::Result<()> {
    let file = std::fs::File::open(fmu)?;
    let mut zip = zip::ZipArchive::new(file).map_err(std::io::Error::other)?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(std::io::Error::other)?;
        let Some(rel) = entry.enclosed_name() else {
            continue;
        };
        let path = into.join(rel);
        if entry.is_dir() {
            std::fs::create_dir_all(&path)?;
        } else {
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent)?;
            }
            let mut data = Vec::new();
            entry.read_to_end(&mut data)?;
            std::fs::write(&path, data)?;
        }
    }
    Ok(())
}

macro_rules! sym {
    ($self:expr, $name:literal, $ty:ty) => {{
        let s: Symbol<$ty> = $self
            .lib
            .get(concat!($name, "\0").as_bytes())
            .expect(concat!("missing symbol ", $name));
        s
    }};
}

/// The value reference of variable `name` of `md` (a test failure naming it when it is not
/// there).
pub fn value_reference(md: &quadload_model_description::ModelInfo, name: &str) -> u32 {
    md.variable_by_name(name)
        .unwrap_or_else(|| panic!("no {name}"))
        .value_reference
}

impl RawFmu {
    /// The packaged FMU `model_identifier` of [`crate::fmu_dir`].
    pub fn packaged(model_identifier: &str) -> Self {
        RawFmu::load(&crate::fmu_path(model_identifier))
    }

    /// Its model description, parsed.
    pub fn description(&self) -> quadload_model_description::ModelInfo {
        quadload_model_description::parse(&self.xml).expect("parse modelDescription.xml")
    }

    pub fn load(fmu: &Path) -> Self {
        let dir = tempfile::tempdir().expect("temp dir");
        extract(fmu, dir.path()).expect("extract FMU");
        let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))
            .expect("modelDescription.xml");
        let md = quadload_model_description::parse(&xml).expect("parse modelDescription.xml");
        let so = dir
            .path()
            .join(format!("binaries/linux64/{}.so", md.model_identifier));
        let lib = unsafe { Library::new(&so) }.expect("load the FMU's shared library");
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(quadload_test_logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        });
        Self {
            dir,
            lib,
            guid: md.guid.to_string(),
            xml,
            callbacks,
        }
    }

    pub fn resource_uri(&self) -> String {
        format!("file://{}/resources", self.dir.path().display())
    }

    pub fn extracted(&self) -> PathBuf {
        self.dir.path().to_path_buf()
    }

    pub fn has_symbol(&self, name: &str) -> bool {
        let c = format!("{name}\0");
        unsafe { self.lib.get::<unsafe extern "C" fn()>(c.as_bytes()).is_ok() }
    }

    /// `fmi2Instantiate` with full control of the arguments; NULL becomes `None`.
    pub fn instantiate_with(
        &self,
        name: Option<&str>,
        fmu_type: c_int,
        guid: Option<&str>,
        resources: Option<&str>,
    ) -> Option<Instance<'_>> {
        let name_c = name.map(|s| CString::new(s).unwrap_or_default());
        let guid_c = guid.map(|s| CString::new(s).unwrap_or_default());
        let res_c = resources.map(|s| CString::new(s).unwrap_or_default());
        let ptr = |c: &Option<CString>| c.as_ref().map_or(std::ptr::null(), |c| c.as_ptr());
        unsafe {
            let f = sym!(
                self,
                "fmi2Instantiate",
                unsafe extern "C" fn(
                    *const c_char,
                    c_int,
                    *const c_char,
                    *const c_char,
                    *const CallbackFunctions,
                    c_int,
                    c_int,
                ) -> Component
            );
            let c = f(
                ptr(&name_c),
                fmu_type,
                ptr(&guid_c),
                ptr(&res_c),
                &*self.callbacks,
                0,
                1,
            );
            (!c.is_null()).then_some(Instance { fmu: self, c })
        }
    }

    /// A Co-Simulation instance with the right GUID and resource location.
    pub fn instantiate(&self, name: &str) -> Instance<'_> {
        let uri = self.resource_uri();
        self.instantiate_with(Some(name), 1, Some(&self.guid.clone()), Some(&uri))
            .expect("fmi2Instantiate returned NULL")
    }

    /// Calls `function(NULL, ...)`-style entry points with a NULL component.
    pub fn null_component_status(&self) -> Vec<(&'static str, Status)> {
        let null = std::ptr::null_mut::<c_void>();
        unsafe {
            let mut out = Vec::new();
            let f = sym!(
                self,
                "fmi2EnterInitializationMode",
                unsafe extern "C" fn(Component) -> Status
            );
            out.push(("fmi2EnterInitializationMode", f(null)));
            let f = sym!(
                self,
                "fmi2ExitInitializationMode",
                unsafe extern "C" fn(Component) -> Status
            );
            out.push(("fmi2ExitInitializationMode", f(null)));
            let f = sym!(
                self,
                "fmi2Terminate",
                unsafe extern "C" fn(Component) -> Status
            );
            out.push(("fmi2Terminate", f(null)));
            let f = sym!(self, "fmi2Reset", unsafe extern "C" fn(Component) -> Status);
            out.push(("fmi2Reset", f(null)));
            let f = sym!(
                self,
                "fmi2DoStep",
                unsafe extern "C" fn(Component, f64, f64, c_int) -> Status
            );
            out.push(("fmi2DoStep", f(null, 0.0, 0.01, 1)));
            let vr = [0u32];
            let mut v = [0.0f64];
            let f = sym!(
                self,
                "fmi2GetReal",
                unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status
            );
            out.push(("fmi2GetReal", f(null, vr.as_ptr(), 1, v.as_mut_ptr())));
            let f = sym!(
                self,
                "fmi2SetReal",
                unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status
            );
            out.push(("fmi2SetReal", f(null, vr.as_ptr(), 1, v.as_ptr())));
            let f = sym!(
                self,
                "fmi2SetupExperiment",
                unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status
            );
            out.push(("fmi2SetupExperiment", f(null, 0, 0.0, 0.0, 0, 0.0)));
            let f = sym!(
                self,
                "fmi2GetFMUstate",
                unsafe extern "C" fn(Component, *mut *mut c_void) -> Status
            );
            let mut s = std::ptr::null_mut();
            out.push(("fmi2GetFMUstate", f(null, &mut s)));
            let f = sym!(self, "fmi2FreeInstance", unsafe extern "C" fn(Component));
            f(null);
            out
        }
    }
}

/// One instance; freed on drop.
pub struct Instance<'a> {
    pub fmu: &'a RawFmu,
    pub c: Component,
}

pub type FmuState = *mut c_void;

impl<'a> Instance<'a> {
    /// `c` (any pointer, typically another FMU's instance) called through `fmu`'s functions;
    /// never freed by `fmu`.
    pub fn foreign(fmu: &'a RawFmu, c: Component) -> std::mem::ManuallyDrop<Instance<'a>> {
        std::mem::ManuallyDrop::new(Instance { fmu, c })
    }

    pub fn setup(&self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Status {
        unsafe {
            let f = sym!(
                self.fmu,
                "fmi2SetupExperiment",
                unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status
            );
            f(
                self.c,
                tolerance.is_some() as c_int,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_init(&self) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2EnterInitializationMode",
                unsafe extern "C" fn(Component) -> Status
            )(self.c)
        }
    }
    pub fn exit_init(&self) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2ExitInitializationMode",
                unsafe extern "C" fn(Component) -> Status
            )(self.c)
        }
    }
    pub fn terminate(&self) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2Terminate",
                unsafe extern "C" fn(Component) -> Status
            )(self.c)
        }
    }
    pub fn reset(&self) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2Reset",
                unsafe extern "C" fn(Component) -> Status
            )(self.c)
        }
    }
    pub fn do_step(&self, t: f64, h: f64) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2DoStep",
                unsafe extern "C" fn(Component, f64, f64, c_int) -> Status
            )(self.c, t, h, 1)
        }
    }
    pub fn set_real(&self, vr: &[u32], v: &[f64]) -> Status {
        assert_eq!(vr.len(), v.len());
        unsafe {
            sym!(
                self.fmu,
                "fmi2SetReal",
                unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> Status
            )(self.c, vr.as_ptr(), vr.len(), v.as_ptr())
        }
    }
    pub fn get_real(&self, vr: &[u32]) -> Result<Vec<f64>, Status> {
        let mut v = vec![0.0; vr.len()];
        let s = unsafe {
            sym!(
                self.fmu,
                "fmi2GetReal",
                unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> Status
            )(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr())
        };
        if s == OK {
            Ok(v)
        } else {
            Err(s)
        }
    }
    pub fn set_boolean(&self, vr: &[u32], v: &[bool]) -> Status {
        let b: Vec<c_int> = v.iter().map(|&x| x as c_int).collect();
        unsafe {
            sym!(
                self.fmu,
                "fmi2SetBoolean",
                unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status
            )(self.c, vr.as_ptr(), vr.len(), b.as_ptr())
        }
    }
    pub fn get_boolean(&self, vr: &[u32]) -> Result<Vec<bool>, Status> {
        let mut v = vec![0 as c_int; vr.len()];
        let s = unsafe {
            sym!(
                self.fmu,
                "fmi2GetBoolean",
                unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status
            )(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr())
        };
        if s == OK {
            Ok(v.into_iter().map(|x| x != 0).collect())
        } else {
            Err(s)
        }
    }
    pub fn get_integer(&self, vr: &[u32]) -> Status {
        let mut v = vec![0 as c_int; vr.len()];
        unsafe {
            sym!(
                self.fmu,
                "fmi2GetInteger",
                unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status
            )(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr())
        }
    }
    pub fn set_integer(&self, vr: &[u32], v: &[i32]) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2SetInteger",
                unsafe extern "C" fn(Component, *const u32, usize, *const c_int) -> Status
            )(self.c, vr.as_ptr(), vr.len(), v.as_ptr())
        }
    }
    pub fn get_integers(&self, vr: &[u32]) -> Result<Vec<i32>, Status> {
        let mut v = vec![0 as c_int; vr.len()];
        let s = unsafe {
            sym!(
                self.fmu,
                "fmi2GetInteger",
                unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> Status
            )(self.c, vr.as_ptr(), vr.len(), v.as_mut_ptr())
        };
        if s == OK {
            Ok(v)
        } else {
            Err(s)
        }
    }
    pub fn set_string(&self, vr: &[u32], v: &[&str]) -> Status {
        let cs: Vec<CString> = v
            .iter()
            .map(|s| CString::new(*s).unwrap_or_default())
            .collect();
        let ptrs: Vec<*const c_char> = cs.iter().map(|c| c.as_ptr()).collect();
        unsafe {
            sym!(
                self.fmu,
                "fmi2SetString",
                unsafe extern "C" fn(Component, *const u32, usize, *const *const c_char) -> Status
            )(self.c, vr.as_ptr(), vr.len(), ptrs.as_ptr())
        }
    }
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let cs: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap_or_default())
            .collect();
        let ptrs: Vec<*const c_char> = cs.iter().map(|c| c.as_ptr()).collect();
        unsafe {
            sym!(
                self.fmu,
                "fmi2SetDebugLogging",
                unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> Status
            )(self.c, on as c_int, ptrs.len(), ptrs.as_ptr())
        }
    }
    pub fn get_state(&self, state: &mut FmuState) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2GetFMUstate",
                unsafe extern "C" fn(Component, *mut FmuState) -> Status
            )(self.c, state)
        }
    }
    pub fn set_state(&self, state: FmuState) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2SetFMUstate",
                unsafe extern "C" fn(Component, FmuState) -> Status
            )(self.c, state)
        }
    }
    pub fn free_state(&self, state: &mut FmuState) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2FreeFMUstate",
                unsafe extern "C" fn(Component, *mut FmuState) -> Status
            )(self.c, state)
        }
    }
    pub fn serialize(&self, state: FmuState) -> Result<Vec<u8>, Status> {
        unsafe {
            let mut size = 0usize;
            let s = sym!(
                self.fmu,
                "fmi2SerializedFMUstateSize",
                unsafe extern "C" fn(Component, FmuState, *mut usize) -> Status
            )(self.c, state, &mut size);
            if s != OK {
                return Err(s);
            }
            let mut buf = vec![0u8; size];
            let s = sym!(
                self.fmu,
                "fmi2SerializeFMUstate",
                unsafe extern "C" fn(Component, FmuState, *mut c_char, usize) -> Status
            )(self.c, state, buf.as_mut_ptr() as *mut c_char, size);
            if s == OK {
                Ok(buf)
            } else {
                Err(s)
            }
        }
    }
    pub fn deserialize(&self, bytes: &[u8], state: &mut FmuState) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2DeSerializeFMUstate",
                unsafe extern "C" fn(Component, *const c_char, usize, *mut FmuState) -> Status
            )(self.c, bytes.as_ptr() as *const c_char, bytes.len(), state)
        }
    }
    pub fn directional_derivative(&self) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2GetDirectionalDerivative",
                unsafe extern "C" fn(
                    Component,
                    *const u32,
                    usize,
                    *const u32,
                    usize,
                    *const f64,
                    *mut f64,
                ) -> Status
            )(
                self.c,
                std::ptr::null(),
                0,
                std::ptr::null(),
                0,
                std::ptr::null(),
                std::ptr::null_mut(),
            )
        }
    }
    pub fn last_successful_time(&self) -> Result<f64, Status> {
        let mut t = 0.0;
        let s = unsafe {
            sym!(
                self.fmu,
                "fmi2GetRealStatus",
                unsafe extern "C" fn(Component, c_int, *mut f64) -> Status
            )(self.c, 2, &mut t)
        };
        if s == OK {
            Ok(t)
        } else {
            Err(s)
        }
    }
}

/// The 10 functions FMI 2.0 Model Exchange adds, spelled out independently of the export
/// layer.
pub const FMI2_ME_FUNCTIONS: [&str; 10] = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// `fmi2EventInfo`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: c_int,
    pub terminate_simulation: c_int,
    pub nominals_of_continuous_states_changed: c_int,
    pub values_of_continuous_states_changed: c_int,
    pub next_event_time_defined: c_int,
    pub next_event_time: f64,
}

impl RawFmu {
    /// A Model Exchange instance with the right GUID and resource location.
    pub fn instantiate_me(&self, name: &str) -> Instance<'_> {
        let uri = self.resource_uri();
        self.instantiate_with(Some(name), 0, Some(&self.guid.clone()), Some(&uri))
            .expect("fmi2Instantiate (Model Exchange) returned NULL")
    }
}

type VectorFunction = unsafe extern "C" fn(Component, *mut f64, usize) -> Status;

impl Instance<'_> {
    unsafe fn status_of(&self, name: &str) -> Status {
        let c = format!("{name}\0");
        let f: Symbol<unsafe extern "C" fn(Component) -> Status> =
            self.fmu.lib.get(c.as_bytes()).expect("missing symbol");
        f(self.c)
    }

    pub fn enter_event_mode(&self) -> Status {
        unsafe { self.status_of("fmi2EnterEventMode") }
    }

    pub fn enter_continuous_time_mode(&self) -> Status {
        unsafe { self.status_of("fmi2EnterContinuousTimeMode") }
    }

    pub fn new_discrete_states(&self) -> Result<EventInfo, Status> {
        let mut info = EventInfo::default();
        let s = unsafe {
            sym!(
                self.fmu,
                "fmi2NewDiscreteStates",
                unsafe extern "C" fn(Component, *mut EventInfo) -> Status
            )(self.c, &mut info)
        };
        if s == OK {
            Ok(info)
        } else {
            Err(s)
        }
    }

    /// `fmi2CompletedIntegratorStep`: `(enterEventMode, terminateSimulation)`.
    pub fn completed_integrator_step(&self) -> Result<(bool, bool), Status> {
        let (mut enter, mut terminate) = (0, 0);
        let s = unsafe {
            sym!(
                self.fmu,
                "fmi2CompletedIntegratorStep",
                unsafe extern "C" fn(Component, c_int, *mut c_int, *mut c_int) -> Status
            )(self.c, 1, &mut enter, &mut terminate)
        };
        if s == OK {
            Ok((enter != 0, terminate != 0))
        } else {
            Err(s)
        }
    }

    pub fn set_time(&self, t: f64) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2SetTime",
                unsafe extern "C" fn(Component, f64) -> Status
            )(self.c, t)
        }
    }

    pub fn set_continuous_states(&self, x: &[f64]) -> Status {
        unsafe {
            sym!(
                self.fmu,
                "fmi2SetContinuousStates",
                unsafe extern "C" fn(Component, *const f64, usize) -> Status
            )(self.c, x.as_ptr(), x.len())
        }
    }

    unsafe fn vector(&self, name: &str, n: usize) -> Result<Vec<f64>, Status> {
        let c = format!("{name}\0");
        let f: Symbol<VectorFunction> = self.fmu.lib.get(c.as_bytes()).expect("missing symbol");
        let mut out = vec![0.0; n];
        match f(self.c, out.as_mut_ptr(), n) {
            OK => Ok(out),
            s => Err(s),
        }
    }

    pub fn get_derivatives(&self, n: usize) -> Result<Vec<f64>, Status> {
        unsafe { self.vector("fmi2GetDerivatives", n) }
    }

    pub fn get_event_indicators(&self, n: usize) -> Result<Vec<f64>, Status> {
        unsafe { self.vector("fmi2GetEventIndicators", n) }
    }

    pub fn get_continuous_states(&self, n: usize) -> Result<Vec<f64>, Status> {
        unsafe { self.vector("fmi2GetContinuousStates", n) }
    }

    pub fn get_nominals(&self, n: usize) -> Result<Vec<f64>, Status> {
        unsafe { self.vector("fmi2GetNominalsOfContinuousStates", n) }
    }

    /// `fmi2GetDirectionalDerivative` of `unknowns` with respect to `knowns` along `seed`.
    pub fn directional_derivative_of(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>, Status> {
        let mut out = vec![0.0; unknowns.len()];
        let s = unsafe {
            sym!(
                self.fmu,
                "fmi2GetDirectionalDerivative",
                unsafe extern "C" fn(
                    Component,
                    *const u32,
                    usize,
                    *const u32,
                    usize,
                    *const f64,
                    *mut f64,
                ) -> Status
            )(
                self.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        if s == OK {
            Ok(out)
        } else {
            Err(s)
        }
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe {
            sym!(
                self.fmu,
                "fmi2FreeInstance",
                unsafe extern "C" fn(Component)
            )(self.c)
        }
    }
}
