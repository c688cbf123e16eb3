#![no_main]
//! A submission's multipart/form-data body, read field by field as the submit
//! handler reads it (axum's `Multipart`, a fixed boundary).
use axum::extract::{FromRequest, Multipart};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let rt = tokio::runtime::Builder::new_current_thread().build().unwrap();
    rt.block_on(async {
        let req = axum::http::Request::builder()
            .method("POST")
            .uri("/v1/localizations")
            .header("content-type", "multipart/form-data; boundary=gailfuzzboundary")
            .body(axum::body::Body::from(data.to_vec()))
            .unwrap();
        let Ok(mut mp) = Multipart::from_request(req, &()).await else { return };
        while let Ok(Some(field)) = mp.next_field().await {
            let _ = field.name().map(str::len);
            let _ = field.content_type().map(str::len);
            if field.bytes().await.is_err() {
                break;
            }
        }
    });
});
