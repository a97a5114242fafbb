//! Memory budgets: a run whose results would not fit in memory is refused before it starts,
//! with the estimate and the option to change, instead of ending in an allocation abort.

use crate::Failure;

/// The memory this machine can give now (MemAvailable of /proc/meminfo), if it says.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kilobytes: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kilobytes.saturating_mul(1024))
}

/// The share of the available memory one run may plan to use.
const SHARE: f64 = 0.5;

/// Refuses a run estimated to need `bytes` (for `count` items of `what`) when that is more
/// than half of the memory available, naming `option`, the knob that sets the count. Where
/// the machine does not say what it has, 8 GiB is assumed.
pub fn check(bytes: f64, count: f64, what: &str, option: &str) -> Result<(), Failure> {
    let available = available_memory().unwrap_or(8 << 30) as f64;
    if bytes <= SHARE * available {
        return Ok(());
    }
    Err(Failure::input(format!(
        "{option}: {count:.3e} {what} would need about {} of memory, more than half of the \
         {} available; {} {option}",
        size(bytes),
        size(available),
        // A spacing gives fewer items when it is larger; a count, when it is smaller.
        if option == "--every" {
            "raise"
        } else {
            "lower"
        }
    ))
    .at(option))
}

/// A size in bytes for people: `3.1 GB`.
pub fn size(bytes: f64) -> String {
    if bytes >= 1e18 {
        return format!("{bytes:.1e} B");
    }
    let units = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < units.len() {
        value /= 1000.0;
        unit += 1;
    }
    format!("{value:.1} {}", units[unit])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_for_people() {
        assert_eq!(size(999.0), "999.0 B");
        assert_eq!(size(3.1e9), "3.1 GB");
        assert_eq!(size(2e17), "200.0 PB");
        assert_eq!(size(1.68e308), "1.7e308 B");
    }

    #[test]
    fn an_impossible_budget_is_refused_with_the_option() {
        let failure = check(1e20, 1e17, "points", "--max-points").unwrap_err();
        assert_eq!(failure.code, 2);
        assert_eq!(failure.option.as_deref(), Some("--max-points"));
        assert!(
            failure.message.contains("lower --max-points"),
            "{}",
            failure.message
        );
        assert!(check(1e3, 1.0, "points", "--max-points").is_ok());
    }
}
