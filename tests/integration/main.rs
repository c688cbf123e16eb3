//! The one integration test binary. Each area adds a module here.

mod service;
