//! Which pointers this FMU has handed to the host and not yet taken back: its live instances
//! and FMU states, each with its Rust type.
//!
//! What must hold: a `fmi2Component` or `fmi2FMUstate` is dereferenced only after
//! [`is_live`] found it registered with exactly the type it is about to be read as. So a
//! freed pointer, a pointer of another FMU (even another quadload FMU in the same process),
//! an instance passed where a state is expected, or any other address is refused without a
//! single byte of it being read. A marker inside the pointee could not promise that: reading
//! it is already an out-of-bounds read when the pointee is smaller or foreign.
//!
//! Each shared library links its own copy of this module, so the LQR and MPC FMUs (and the
//! plant) keep separate registries; within one binary the type tells their pointers apart.

use std::any::TypeId;
use std::collections::HashMap;
use std::sync::{OnceLock, RwLock};

fn live() -> &'static RwLock<HashMap<usize, TypeId>> {
    static LIVE: OnceLock<RwLock<HashMap<usize, TypeId>>> = OnceLock::new();
    LIVE.get_or_init(|| RwLock::new(HashMap::new()))
}

/// Records `p`, just handed to the host, as a live `T`.
pub fn register<T: 'static>(p: *const T) {
    let mut map = live().write().unwrap_or_else(|e| e.into_inner());
    map.insert(p as usize, TypeId::of::<T>());
}

/// Whether `p` is a live `T` of this library.
pub fn is_live<T: 'static>(p: *const T) -> bool {
    let map = live().read().unwrap_or_else(|e| e.into_inner());
    map.get(&(p as usize)) == Some(&TypeId::of::<T>())
}

/// Forgets `p` if it is a live `T`; returns whether it was (only then may it be freed).
pub fn unregister<T: 'static>(p: *const T) -> bool {
    let mut map = live().write().unwrap_or_else(|e| e.into_inner());
    match map.get(&(p as usize)) {
        Some(t) if *t == TypeId::of::<T>() => {
            map.remove(&(p as usize));
            true
        }
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pointer_is_live_only_as_its_own_type_and_until_unregistered() {
        let a = Box::into_raw(Box::new(1u64));
        let b = Box::into_raw(Box::new(2u32));
        register(a);
        assert!(is_live(a));
        assert!(
            !is_live(a as *const u32),
            "the same address as another type"
        );
        assert!(!is_live(b), "never registered");
        assert!(!unregister(a as *const u32));
        assert!(is_live(a), "a refused unregister keeps it");
        assert!(unregister(a));
        assert!(!is_live(a));
        assert!(!unregister(a), "twice");
        unsafe {
            drop(Box::from_raw(a));
            drop(Box::from_raw(b));
        }
    }
}
