//! Compile-fail cases of `#[lagrangian]` (trybuild): each `.rs` beside the `.stderr` it must
//! produce. Read the `.stderr` files: each error points at the user's own token.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/syntax/*.rs");
    t.compile_fail("tests/ui/keys/*.rs");
    t.compile_fail("tests/ui/names/*.rs");
    t.compile_fail("tests/ui/shape/*.rs");
    t.compile_fail("tests/ui/energy/*.rs");
    t.compile_fail("tests/ui/bodies/*.rs");
    t.compile_fail("tests/ui/constraints/*.rs");
    t.pass("tests/ui/pass/*.rs");
}
