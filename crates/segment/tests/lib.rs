//! tlo2m-segment's integration tests: one binary (`autotests = false`).
//!
//! The ONNX runtime's tests (`tiny_model`) need the `onnx` feature; without it this binary says
//! so on standard error (`NOT BUILT …`), since the default test command leaves tract out.

#[cfg(feature = "onnx")]
mod tiny_model;

#[cfg(not(feature = "onnx"))]
#[test]
fn the_onnx_runtime_tests_are_built_with_the_onnx_feature() {
    tlo2m_core::skip::not_built(
        "tlo2m-segment's and tlo2m-cli's ONNX runtime tests",
        "cargo test --release --locked -p tlo2m-segment -p tlo2m-cli --features tlo2m-cli/onnx",
    );
}
