//! Load a case file, apply `NAME=VALUE` overrides, and print what the model makes of it:
//! the parameters the engine sees, the static equilibrium and the LTI natural
//! frequencies.
//!
//! `cargo run --release -p geardyn-model --example case_summary -- data/paper/fig11.json eps=0.2`

use geardyn_model::{Case, GearSystem};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .unwrap_or_else(|| "data/paper/fig04.json".into());
    let mut case = Case::load(&path)?;
    let sets: Vec<(String, f64)> = args
        .map(|a| {
            let (k, v) = a
                .split_once('=')
                .ok_or(format!("{a:?}: expected NAME=VALUE"))?;
            Ok((k.to_string(), v.parse::<f64>()?))
        })
        .collect::<Result<_, Box<dyn std::error::Error>>>()?;
    case.apply_sets(&sets)?;
    let sys = GearSystem::new(&case.params)?;
    println!(
        "{path}: {} model, {} DOF",
        case.params.model_name(),
        sys.dof()
    );
    println!("parameters: {}", serde_json::to_string(&case.params)?);
    println!("static state: {:?}", sys.static_state());
    println!("LTI natural frequencies: {:?}", sys.natural_frequencies());
    Ok(())
}
