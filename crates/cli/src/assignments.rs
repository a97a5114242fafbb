//! `name=value` lists as given to `--set` and `--state`.

/// Parses `a=1,b=2` (several occurrences of the option are concatenated) into pairs, checking
/// that each value is a finite number. `option` names the flag in messages.
pub fn parse(option: &str, items: &[String]) -> Result<Vec<(String, f64)>, String> {
    let mut pairs = Vec::new();
    for item in items {
        for entry in item.split(',').map(str::trim).filter(|e| !e.is_empty()) {
            let Some((name, value)) = entry.split_once('=') else {
                return Err(format!(
                    "malformed {option} entry `{entry}`: expected name=value, e.g. {option} eps=0.3"
                ));
            };
            let (name, value) = (name.trim(), value.trim());
            if name.is_empty() {
                return Err(format!(
                    "malformed {option} entry `{entry}`: the name is missing"
                ));
            }
            let number: f64 = value
                .parse()
                .map_err(|_| format!("{option} {name}={value}: `{value}` is not a number"))?;
            if !number.is_finite() {
                return Err(format!(
                    "{option} {name}={value}: the value must be a finite number"
                ));
            }
            if pairs.iter().any(|(n, _): &(String, f64)| n == name) {
                return Err(format!("{option} gives `{name}` twice"));
            }
            pairs.push((name.to_string(), number));
        }
    }
    Ok(pairs)
}

#[cfg(test)]
mod tests {
    use super::parse;

    #[test]
    fn reads_pairs_across_occurrences() {
        let pairs = parse("--set", &["eps=0.3, beta=1.5".into(), "kbar=-2e1".into()]).unwrap();
        assert_eq!(
            pairs,
            vec![
                ("eps".into(), 0.3),
                ("beta".into(), 1.5),
                ("kbar".into(), -20.0)
            ]
        );
    }

    #[test]
    fn rejects_malformed_entries() {
        let err = |s: &str| parse("--state", &[s.to_string()]).unwrap_err();
        assert!(err("theta0.1").contains("expected name=value"));
        assert!(err("=0.1").contains("name is missing"));
        assert!(err("theta=abc").contains("`abc` is not a number"));
        assert!(err("theta=nan").contains("finite"));
        assert!(err("theta=inf").contains("finite"));
        assert!(err("theta=1,theta=2").contains("twice"));
    }
}
