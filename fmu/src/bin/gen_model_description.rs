//! Writes the FMU's modelDescription.xml (generated from fmu/src/variables.rs) to the file given
//! as the only argument, or to standard output.
//!
//!     cargo run --release -p animal_gaits_fmu --bin gen_model_description -- modelDescription.xml

use std::process::ExitCode;

fn main() -> ExitCode {
    let xml = animal_gaits_fmu::model_description::xml();
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => {
            print!("{xml}");
            ExitCode::SUCCESS
        }
        [flag] if flag == "-h" || flag == "--help" => {
            println!("usage: gen_model_description [OUTPUT]\nWrites the FMU's modelDescription.xml to OUTPUT (default: standard output).");
            ExitCode::SUCCESS
        }
        [path] => match std::fs::write(path, &xml) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("gen_model_description: cannot write {path}: {e}");
                ExitCode::FAILURE
            }
        },
        _ => {
            eprintln!("usage: gen_model_description [OUTPUT]");
            ExitCode::from(2)
        }
    }
}
