//! `slosh-templates modes N`: prints the spec of a vehicle carrying N pendulum slosh modes.
//!
//! `cargo run -q -p slosh-templates -- modes 4 > crates/slosh-model/models/slosh_vehicle_4modes.toml`
//!
//! This crate does not depend on the models, so a broken spec in `models/` never stops it.

const USAGE: &str =
    "usage: slosh-templates modes N   (a vehicle with N pendulum slosh modes, N from 1 to 64)";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match output(&args) {
        Ok(text) => print!("{text}"),
        Err(message) => {
            eprintln!("error: {message}\n{USAGE}");
            std::process::exit(2);
        }
    }
}

/// What the arguments print, or the error they get.
fn output(args: &[String]) -> Result<String, String> {
    match args {
        [help] if help == "--help" || help == "-h" => Ok(format!("{USAGE}\n")),
        [kind, n] if kind == "modes" => match n.parse::<usize>() {
            Ok(n) if (1..=64).contains(&n) => Ok(slosh_templates::slosh_modes(n)),
            _ => Err(format!("the number of modes must be 1 to 64, not `{n}`")),
        },
        _ => Err("expected `modes N`".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn help_is_the_usage_not_an_error() {
        for flag in ["--help", "-h"] {
            assert!(
                output(&args(&[flag]))
                    .unwrap()
                    .starts_with("usage: slosh-templates")
            );
        }
        assert!(
            output(&args(&["modes", "0"]))
                .unwrap_err()
                .contains("1 to 64")
        );
        assert!(output(&args(&[])).is_err());
        assert!(
            output(&args(&["modes", "2"]))
                .unwrap()
                .contains("[coordinates]")
        );
    }
}
