//! C++ `operator new` / `operator delete` for meshopt's C++ on
//! wasm32-unknown-unknown, where there is no libc++: meshoptimizer's default
//! allocator (`meshopt_Allocator::Storage`, allocator.cpp) stores
//! `::operator new` and `::operator delete`, so the objects reference
//! `_Znwm` (operator new(unsigned long)) and `_ZdlPv` (operator delete(void*)),
//! and rust-lld stops with "undefined symbol: _Znwm". These forward to Rust's
//! global allocator, with a 16-byte header holding the size (operator delete
//! gets no size). Only on wasm32 (mesh/mod.rs); native builds link libstdc++.

use std::alloc::{Layout, alloc, dealloc, handle_alloc_error};

const HEADER: usize = 16; // keeps the 16-byte alignment of max_align_t on wasm32

/// C++ `operator new(size_t)`.
///
/// # Safety
/// Called by C++ code only; the pointer it returns is freed with [`_ZdlPv`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn _Znwm(size: usize) -> *mut u8 {
    let Ok(layout) = Layout::from_size_align(size.saturating_add(HEADER), 16) else {
        std::process::abort()
    };
    unsafe {
        let base = alloc(layout);
        if base.is_null() {
            handle_alloc_error(layout);
        }
        (base as *mut usize).write(size);
        base.add(HEADER)
    }
}

/// C++ `operator delete(void*)`.
///
/// # Safety
/// `ptr` is null or came from [`_Znwm`] and is not used again.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn _ZdlPv(ptr: *mut u8) {
    if ptr.is_null() {
        return;
    }
    unsafe {
        let base = ptr.sub(HEADER);
        let size = (base as *const usize).read();
        dealloc(base, Layout::from_size_align_unchecked(size + HEADER, 16));
    }
}
