//! Crash detection beyond panics, and the input a dying process was running.
//!
//! - [`GuardedAllocator`]: the system allocator, except that one allocation larger than
//!   [`ALLOCATION_LIMIT`] is refused: the process prints what was asked, saves the current
//!   input and aborts. A parser that sizes a buffer from a number in its input (a capacity
//!   of 10^9 rows) is found at once instead of swapping the machine;
//! - a watchdog thread ([`set_time_limit`]): an input still running after the limit is
//!   reported, saved and the process exits with [`EXIT_TIMEOUT`];
//! - a `SIGABRT` handler: whatever aborts the process while an input runs (a stack overflow,
//!   which Rust reports and then aborts, a refused allocation, a panic while panicking)
//!   saves that input first.
//!
//! What must hold: the paths that run while the process dies (the allocator's refusal, the
//! signal handler) allocate nothing and take no lock: they only read atomics set by
//! [`begin`] and write with `open`/`write`, which are async-signal-safe. The input handed to
//! [`begin`] stays alive and unchanged until [`end`].

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Once, OnceLock};
use std::time::{Duration, Instant};

/// The largest single allocation allowed (256 MiB); no parser of this project needs more
/// for any file it can be given, so a larger request is a crash.
pub const ALLOCATION_LIMIT: usize = 256 << 20;

/// Exit status of a process whose watchdog found an input running past the time limit.
pub const EXIT_TIMEOUT: i32 = 124;

/// The global allocator of every binary linking this crate (see the module documentation).
pub struct GuardedAllocator;

// SAFETY: every call is forwarded to `System` unchanged; a refused size never returns.
unsafe impl GlobalAlloc for GuardedAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        check_size(layout.size());
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        check_size(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        check_size(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[inline]
fn check_size(size: usize) {
    if size > ALLOCATION_LIMIT {
        refuse_allocation(size);
    }
}

#[cold]
fn refuse_allocation(size: usize) -> ! {
    let mut line = Line::new();
    line.push(b"quadload-fuzz: ");
    line.push_target();
    line.push(b"one allocation of ");
    line.push_number(size as u64);
    line.push(b" bytes refused (limit ");
    line.push_number(ALLOCATION_LIMIT as u64);
    line.push(b" bytes)\n");
    line.write_to_stderr();
    KIND.store(KIND_ALLOCATION, Ordering::SeqCst);
    save_current_input(KIND_ALLOCATION);
    // The handler sees the input as saved and only aborts.
    ACTIVE.store(false, Ordering::SeqCst);
    std::process::abort()
}

// What the dying paths read: the running input, its target and where crashes go.
static ACTIVE: AtomicBool = AtomicBool::new(false);
static INPUT_PTR: AtomicPtr<u8> = AtomicPtr::new(std::ptr::null_mut());
static INPUT_LEN: AtomicUsize = AtomicUsize::new(0);
static TARGET_PTR: AtomicPtr<u8> = AtomicPtr::new(std::ptr::null_mut());
static TARGET_LEN: AtomicUsize = AtomicUsize::new(0);
/// The crash folder as NUL-free bytes (leaked: set once per target run).
static DIR_PTR: AtomicPtr<u8> = AtomicPtr::new(std::ptr::null_mut());
static DIR_LEN: AtomicUsize = AtomicUsize::new(0);
/// When the running input started, in nanoseconds since [`epoch`].
static STARTED_NS: AtomicU64 = AtomicU64::new(0);
static LIMIT_NS: AtomicU64 = AtomicU64::new(10_000_000_000);
static KIND: AtomicUsize = AtomicUsize::new(KIND_ABORT);

const KIND_ABORT: usize = 0;
const KIND_ALLOCATION: usize = 1;
const KIND_TIMEOUT: usize = 2;
/// File name prefix of each kind of death (a panic is `crash-`, named by the engine).
const KIND_PREFIX: [&[u8]; 3] = [b"abort-", b"oom-", b"timeout-"];

/// File name prefixes of the inputs saved for each way of failing.
pub const PREFIXES: [&str; 4] = ["crash-", "abort-", "oom-", "timeout-"];

fn epoch() -> Instant {
    static EPOCH: OnceLock<Instant> = OnceLock::new();
    *EPOCH.get_or_init(Instant::now)
}

fn now_ns() -> u64 {
    // Never 0, which means "no input running".
    epoch().elapsed().as_nanos() as u64 + 1
}

/// Where inputs that kill the process go, and which target runs them; installs the
/// `SIGABRT` handler and the watchdog on first use.
pub fn set_target(target: &'static str, crash_dir: &Path) {
    install();
    let dir = crash_dir.as_os_str().as_encoded_bytes().to_vec();
    let dir: &'static mut [u8] = Box::leak(dir.into_boxed_slice());
    DIR_LEN.store(dir.len(), Ordering::SeqCst);
    DIR_PTR.store(dir.as_mut_ptr(), Ordering::SeqCst);
    TARGET_LEN.store(target.len(), Ordering::SeqCst);
    TARGET_PTR.store(target.as_ptr().cast_mut(), Ordering::SeqCst);
}

/// The time one input may run before the watchdog ends the process.
pub fn set_time_limit(limit: Duration) {
    LIMIT_NS.store(limit.as_nanos().max(1) as u64, Ordering::SeqCst);
}

/// The time limit in force.
pub fn time_limit() -> Duration {
    Duration::from_nanos(LIMIT_NS.load(Ordering::SeqCst))
}

/// `input` starts running; it must stay alive and unchanged until [`end`].
pub fn begin(input: &[u8]) {
    INPUT_LEN.store(input.len(), Ordering::SeqCst);
    INPUT_PTR.store(input.as_ptr().cast_mut(), Ordering::SeqCst);
    STARTED_NS.store(now_ns(), Ordering::SeqCst);
    ACTIVE.store(true, Ordering::SeqCst);
}

/// The input of [`begin`] is done.
pub fn end() {
    ACTIVE.store(false, Ordering::SeqCst);
    STARTED_NS.store(0, Ordering::SeqCst);
}

fn install() {
    static INSTALLED: Once = Once::new();
    INSTALLED.call_once(|| {
        let _ = epoch();
        // SAFETY: the handler only reads atomics and calls async-signal-safe functions.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_abort as *const () as libc::sighandler_t;
            action.sa_flags = libc::SA_ONSTACK;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(libc::SIGABRT, &action, std::ptr::null_mut());
        }
        std::thread::Builder::new()
            .name("quadload-fuzz-watchdog".into())
            .spawn(watchdog)
            .expect("the watchdog thread starts");
    });
}

extern "C" fn on_abort(_signal: libc::c_int) {
    if ACTIVE.swap(false, Ordering::SeqCst) {
        let mut line = Line::new();
        line.push(b"quadload-fuzz: ");
        line.push_target();
        line.push(
            b"the process aborts while an input runs (a stack overflow, a refused allocation \
              or a panic while panicking)\n",
        );
        line.write_to_stderr();
        save_current_input(KIND.load(Ordering::SeqCst));
    }
    // Returning lets abort() go on with the default action.
}

fn watchdog() {
    loop {
        std::thread::sleep(Duration::from_millis(50));
        let started = STARTED_NS.load(Ordering::SeqCst);
        if started == 0 || !ACTIVE.load(Ordering::SeqCst) {
            continue;
        }
        let limit = LIMIT_NS.load(Ordering::SeqCst);
        let elapsed = now_ns().saturating_sub(started);
        if elapsed > limit {
            let mut line = Line::new();
            line.push(b"quadload-fuzz: ");
            line.push_target();
            line.push(b"one input has run for more than ");
            line.push_number(limit / 1_000_000);
            line.push(b" ms (the time limit)\n");
            line.write_to_stderr();
            KIND.store(KIND_TIMEOUT, Ordering::SeqCst);
            save_current_input(KIND_TIMEOUT);
            std::process::exit(EXIT_TIMEOUT);
        }
    }
}

/// Writes the running input to `DIR/<prefix><hash>` and names the file on stderr; nothing
/// when no input runs. Allocates nothing.
fn save_current_input(kind: usize) {
    let ptr = INPUT_PTR.load(Ordering::SeqCst);
    let len = INPUT_LEN.load(Ordering::SeqCst);
    let dir_ptr = DIR_PTR.load(Ordering::SeqCst);
    let dir_len = DIR_LEN.load(Ordering::SeqCst);
    if ptr.is_null() || dir_ptr.is_null() || STARTED_NS.load(Ordering::SeqCst) == 0 {
        return;
    }
    // SAFETY: `begin` keeps the input alive while it runs; the folder is leaked.
    let (input, dir) = unsafe {
        (
            std::slice::from_raw_parts(ptr, len),
            std::slice::from_raw_parts(dir_ptr, dir_len),
        )
    };
    let mut path = Line::new();
    path.push(dir);
    path.push(b"/");
    path.push(KIND_PREFIX[kind.min(KIND_PREFIX.len() - 1)]);
    path.push_hex(crate::fnv1a64(input));
    let mut line = Line::new();
    if path.push_nul() && write_file(path.as_bytes_with_nul(), input) {
        line.push(b"quadload-fuzz: the input is saved as ");
        line.push(path.text());
    } else {
        line.push(b"quadload-fuzz: the input could not be saved to ");
        line.push(path.text());
    }
    line.push(b"\n");
    line.write_to_stderr();
}

fn write_file(path_with_nul: &[u8], bytes: &[u8]) -> bool {
    // SAFETY: the path is NUL-terminated; open/write/close are async-signal-safe.
    unsafe {
        let fd = libc::open(
            path_with_nul.as_ptr().cast(),
            libc::O_WRONLY | libc::O_CREAT | libc::O_TRUNC | libc::O_CLOEXEC,
            0o644,
        );
        if fd < 0 {
            return false;
        }
        let mut written = 0;
        while written < bytes.len() {
            let n = libc::write(fd, bytes[written..].as_ptr().cast(), bytes.len() - written);
            if n <= 0 {
                libc::close(fd);
                return false;
            }
            written += n as usize;
        }
        libc::close(fd) == 0
    }
}

/// A fixed buffer for the messages and paths of the dying paths (no allocation; small, since
/// the abort handler may run on the thread's small alternate signal stack).
struct Line {
    bytes: [u8; 512],
    len: usize,
}

impl Line {
    fn new() -> Self {
        Self {
            bytes: [0; 512],
            len: 0,
        }
    }

    fn push(&mut self, text: &[u8]) {
        // One byte stays free for the NUL of a path.
        let room = self.bytes.len() - 1 - self.len;
        let n = text.len().min(room);
        self.bytes[self.len..self.len + n].copy_from_slice(&text[..n]);
        self.len += n;
    }

    fn push_target(&mut self) {
        let ptr = TARGET_PTR.load(Ordering::SeqCst);
        if !ptr.is_null() {
            // SAFETY: the target name is a &'static str.
            let name =
                unsafe { std::slice::from_raw_parts(ptr, TARGET_LEN.load(Ordering::SeqCst)) };
            self.push(b"target ");
            self.push(name);
            self.push(b": ");
        }
    }

    fn push_number(&mut self, mut value: u64) {
        let mut digits = [0u8; 20];
        let mut i = digits.len();
        loop {
            i -= 1;
            digits[i] = b'0' + (value % 10) as u8;
            value /= 10;
            if value == 0 {
                break;
            }
        }
        self.push(&digits[i..]);
    }

    fn push_hex(&mut self, value: u64) {
        let mut digits = [0u8; 16];
        for (i, digit) in digits.iter_mut().enumerate() {
            let nibble = (value >> (60 - 4 * i)) & 0xf;
            *digit = b"0123456789abcdef"[nibble as usize];
        }
        self.push(&digits);
    }

    /// Terminates the text with a NUL; false if the text did not fit whole.
    fn push_nul(&mut self) -> bool {
        if self.len + 1 >= self.bytes.len() {
            return false;
        }
        self.bytes[self.len] = 0;
        true
    }

    fn text(&self) -> &[u8] {
        &self.bytes[..self.len]
    }

    fn as_bytes_with_nul(&self) -> &[u8] {
        &self.bytes[..=self.len]
    }

    fn write_to_stderr(&self) {
        // SAFETY: write(2) on the process's stderr.
        unsafe {
            libc::write(2, self.bytes.as_ptr().cast(), self.len);
        }
    }
}

/// A signal stack for the thread that runs the inputs, in force while it lives: the one
/// Rust gives a thread is a few pages, too small for its stack-overflow report followed by
/// the abort handler's `open` and `write`.
pub struct SignalStack {
    memory: Vec<u8>,
}

/// Bytes of [`SignalStack`].
const SIGNAL_STACK_SIZE: usize = 256 << 10;

impl SignalStack {
    /// Installs a signal stack for the calling thread.
    pub fn install() -> Self {
        let mut memory = vec![0u8; SIGNAL_STACK_SIZE];
        let stack = libc::stack_t {
            ss_sp: memory.as_mut_ptr().cast(),
            ss_flags: 0,
            ss_size: memory.len(),
        };
        // SAFETY: the memory outlives the installation (removed in drop).
        unsafe {
            libc::sigaltstack(&stack, std::ptr::null_mut());
        }
        Self { memory }
    }
}

impl Drop for SignalStack {
    fn drop(&mut self) {
        let disable = libc::stack_t {
            ss_sp: std::ptr::null_mut(),
            ss_flags: libc::SS_DISABLE,
            ss_size: 0,
        };
        // SAFETY: disables this thread's signal stack before its memory goes.
        unsafe {
            libc::sigaltstack(&disable, std::ptr::null_mut());
        }
        let _ = self.memory.len();
    }
}

/// The file name of an input saved after a panic: `crash-<FNV-1a 64 in hex>`.
pub fn crash_file_name(input: &[u8]) -> String {
    format!("crash-{:016x}", crate::fnv1a64(input))
}
