//! Compiles the checked-in C controllers of the paper (`generated/paper-c`, f64, and
//! `generated/paper-c-f32`) for the `controller_step` bench's Rust-against-C timing, with
//! the flags their README gives (`-O2 -ffp-contract=off`, C99).

fn main() {
    for (dir, name) in [
        ("../generated/paper-c", "coreg_controller_paper"),
        ("../generated/paper-c-f32", "coreg_controller_paper_f32"),
    ] {
        let source = format!("{dir}/{name}.c");
        println!("cargo:rerun-if-changed={source}");
        println!("cargo:rerun-if-changed={dir}/{name}.h");
        cc::Build::new()
            .file(&source)
            .include(dir)
            .std("c99")
            .opt_level(2)
            .flag("-ffp-contract=off")
            .compile(name);
    }
}
