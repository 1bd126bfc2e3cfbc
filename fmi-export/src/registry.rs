//! The objects this FMU has handed to the host (instances and FMU states) behind handles.
//!
//! What must hold:
//! - a `fmi2Component` or `fmi2FMUstate` is a handle, a number this library never gives out
//!   twice; the object lives in the registry, and the host's value is never dereferenced. So a
//!   freed handle (even one whose memory a new object reuses), another FMU's handle (even
//!   another quadload FMU's in the same process), an instance passed as a state, or any other
//!   value is refused without a byte of memory being read;
//! - a call holds its object's own lock, taken with `try_lock`: a second call on the same
//!   object at the same time (from another thread, or from the host's logger callback inside
//!   the first) is refused as busy, never deadlocked; freeing an object while another thread
//!   uses it removes the handle at once and drops the object when that use ends;
//! - a state records the instance that created it: only that instance frees it, and freeing
//!   the instance frees its states (FMI 2.0: `fmi2FreeInstance` frees all the FMU allocated);
//! - when nothing is live the table holds no allocation, so unloading the library leaks
//!   nothing (valgrind, `scripts/valgrind.sh`).
//!
//! Each shared library links its own copy of this module, so the FMUs keep separate tables;
//! within one binary the Rust type tells their objects apart.

use std::any::{Any, TypeId};
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock, RwLock, TryLockError};

/// What the host holds: non-null, 16-aligned like a pointer, never reused.
///
/// (64-bit targets: the tag and the count need the full width.)
pub type Handle = usize;

type Object = Arc<Mutex<Box<dyn Any>>>;

struct Entry {
    object: Object,
    /// The object's type, known without its lock.
    type_id: TypeId,
    /// For a state: the instance that created it.
    owner: Option<Handle>,
}

struct Table(HashMap<Handle, Entry>);

// SAFETY: every object is reached only through its own `Mutex`, one call at a time, as FMI
// 2.0 lets hosts call an instance from any thread (never two at once); the table itself is
// behind the `RwLock`.
unsafe impl Send for Table {}
unsafe impl Sync for Table {}

fn table() -> &'static RwLock<Table> {
    static TABLE: OnceLock<RwLock<Table>> = OnceLock::new();
    TABLE.get_or_init(|| RwLock::new(Table(HashMap::new())))
}

/// A new handle: this library's tag in the top 24 bits, a count in the rest. Each FMU's
/// library keeps its own count, so the tag (from where this library was loaded) keeps the
/// handles of two FMUs in one process apart.
fn next_handle() -> Handle {
    static NEXT: AtomicUsize = AtomicUsize::new(1);
    static ANCHOR: u8 = 0;
    let page = (&ANCHOR as *const u8 as usize as u64) >> 12;
    let tag = (page.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40) | 1;
    let count = (NEXT.fetch_add(1, Ordering::Relaxed) as u64 & ((1 << 36) - 1)) << 4;
    ((tag << 40) | count) as Handle
}

/// Why a handle was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// Not a live object of this type in this library.
    Unknown,
    /// The object is in use by a call that has not returned.
    Busy,
    /// A state freed by an instance that did not create it.
    NotOwner,
}

/// Takes `value` into the table and returns its new handle.
pub fn insert<T: 'static>(value: T, owner: Option<Handle>) -> Handle {
    let handle = next_handle();
    // Not Send: the objects hold the host's callbacks; the table's Send/Sync (above) is the
    // one place that crosses threads, one call per object at a time.
    #[allow(clippy::arc_with_non_send_sync)]
    let object: Object = Arc::new(Mutex::new(Box::new(value)));
    let mut t = table().write().unwrap_or_else(|e| e.into_inner());
    t.0.insert(
        handle,
        Entry {
            object,
            type_id: TypeId::of::<T>(),
            owner,
        },
    );
    handle
}

/// Runs `f` on the `T` behind `handle`, holding that object's lock (and no other).
pub fn with<T: 'static, R>(handle: Handle, f: impl FnOnce(&mut T) -> R) -> Result<R, Refusal> {
    let object = {
        let t = table().read().unwrap_or_else(|e| e.into_inner());
        t.0.get(&handle)
            .filter(|e| e.type_id == TypeId::of::<T>())
            .map(|e| Arc::clone(&e.object))
    }
    .ok_or(Refusal::Unknown)?;
    let mut guard = match object.try_lock() {
        Ok(guard) => guard,
        Err(TryLockError::WouldBlock) => return Err(Refusal::Busy),
        Err(TryLockError::Poisoned(e)) => e.into_inner(),
    };
    let value = guard.downcast_mut::<T>().ok_or(Refusal::Unknown)?;
    Ok(f(value))
}

/// Removes the `T` behind `handle` (a state only if `by` created it, when given); the
/// object is dropped now, or when a call still using it returns.
pub fn remove<T: 'static>(handle: Handle, by: Option<Handle>) -> Result<(), Refusal> {
    let removed = {
        let mut t = table().write().unwrap_or_else(|e| e.into_inner());
        let entry = t.0.get(&handle).ok_or(Refusal::Unknown)?;
        if entry.type_id != TypeId::of::<T>() {
            return Err(Refusal::Unknown);
        }
        if by.is_some() && entry.owner != by {
            return Err(Refusal::NotOwner);
        }
        let removed = t.0.remove(&handle);
        release_if_empty(&mut t);
        removed
    };
    drop(removed);
    Ok(())
}

/// Removes every object `owner` created (an instance's states, when it is freed).
pub fn remove_owned_by(owner: Handle) {
    let removed: Vec<Entry> = {
        let mut t = table().write().unwrap_or_else(|e| e.into_inner());
        let handles: Vec<Handle> =
            t.0.iter()
                .filter(|(_, e)| e.owner == Some(owner))
                .map(|(h, _)| *h)
                .collect();
        let removed = handles.iter().filter_map(|h| t.0.remove(h)).collect();
        release_if_empty(&mut t);
        removed
    };
    drop(removed);
}

fn release_if_empty(t: &mut Table) {
    if t.0.is_empty() {
        t.0 = HashMap::new();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_live<T: 'static>(handle: Handle) -> bool {
        with::<T, _>(handle, |_| ()).is_ok()
    }

    #[test]
    fn a_handle_is_live_only_as_its_own_type_and_never_reused() {
        let a = insert(1u64, None);
        let b = insert(String::from("state"), Some(a));
        assert!(is_live::<u64>(a));
        assert!(!is_live::<u32>(a), "the same handle as another type");
        assert!(!is_live::<u64>(b));
        assert!(!is_live::<u64>(a + 8), "not a handle");
        assert_eq!(remove::<String>(b, Some(a + 16)), Err(Refusal::NotOwner));
        assert_eq!(with::<u64, _>(a, |v| *v += 1), Ok(()));
        assert_eq!(with::<u64, _>(a, |v| *v), Ok(2));
        remove_owned_by(a);
        assert!(!is_live::<String>(b), "freed with its owner");
        assert_eq!(remove::<u64>(a, None), Ok(()));
        assert_eq!(remove::<u64>(a, None), Err(Refusal::Unknown), "twice");
        let c = insert(3u64, None);
        assert_ne!(c, a, "a freed handle is never given out again");
        assert!(!is_live::<u64>(a));
        assert_eq!(remove::<u64>(c, None), Ok(()));
    }

    #[test]
    fn a_call_on_an_object_in_use_is_busy_not_deadlocked() {
        let a = insert(0u8, None);
        let inner = with::<u8, _>(a, |_| with::<u8, _>(a, |_| ()));
        assert_eq!(inner, Ok(Err(Refusal::Busy)));
        // Freed while in use: the handle goes at once, the object when the use ends.
        let freed_while_used = with::<u8, _>(a, |v| {
            let removed = remove::<u8>(a, None);
            *v = 7;
            removed
        });
        assert_eq!(freed_while_used, Ok(Ok(())));
        assert!(!is_live::<u8>(a));
    }
}
