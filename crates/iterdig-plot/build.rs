//! Enables the headless-Chromium report test (`cfg(iterdig_chromium)`) when
//! the `ITERDIG_CHROMIUM` environment variable is set at build time.
fn main() {
    println!("cargo::rustc-check-cfg=cfg(iterdig_chromium)");
    println!("cargo::rerun-if-env-changed=ITERDIG_CHROMIUM");
    if std::env::var_os("ITERDIG_CHROMIUM").is_some_and(|v| !v.is_empty()) {
        println!("cargo::rustc-cfg=iterdig_chromium");
    }
}
