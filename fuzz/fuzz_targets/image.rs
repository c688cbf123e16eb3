#![no_main]
//! Photo intake: the service's submit-time check (`service::photo::probe`), the
//! header probe, and the decoder with EXIF (orientation, focal prior), under small
//! limits so that each run stays fast.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = gail::service::photo::probe(data);
    let _ = gail::io::image::probe_dimensions(data);
    let options = gail::io::image::PhotoOptions {
        max_working_side: Some(256),
        max_side: 2048,
        max_pixels: 1 << 20,
        apply_orientation: true,
        max_decode_bytes: 64 << 20,
    };
    let _ = gail::io::image::decode_photo(data, &options);
});
