#![no_main]
//! location.json, then `\0`, then queries/queries.json.
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let (location, queries) = common::split2(data);
    let dir = common::write(&["location.json", "queries/queries.json"], &[Some(location), queries]);
    let _ = gail::io::location::read_location_file(dir);
    let _ = gail::io::location::read_queries(dir);
});
