//! End-to-end test crate for Boresight; the tests live in `tests/`.
