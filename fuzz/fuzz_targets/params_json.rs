//! Parameter parsing from arbitrary text: valid parameters or an error.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(p) = water_core::WaterParams::from_json(text) {
            p.validate().expect("from_json validates");
            let back = water_core::WaterParams::from_json(&p.to_json()).expect("round trip");
            assert_eq!(back, p);
        }
    }
});
