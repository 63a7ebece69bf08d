//! `cargo test --workspace --release` (the README's test command) runs the
//! quick ladder, so CI runs the validation crate. In a debug build it skips
//! itself: the cases take many minutes unoptimised.

#[test]
fn quick_ladder_passes() {
    if cfg!(debug_assertions) {
        eprintln!("skipped in debug builds: run `cargo test --workspace --release`");
        return;
    }
    let cases = validation::cases::all();
    let selected: Vec<&validation::Case> = cases.iter().collect();
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../validation-report");
    let passed = validation::run_cases(
        &selected,
        true,
        &out,
        validation::Workers::for_cases(selected.iter().filter(|c| !c.full_only).count()),
    )
    .expect("report written");
    assert!(
        passed,
        "a validation case missed its tolerance; see validation-report/report.csv"
    );
}
