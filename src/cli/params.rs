//! Parameter values from `--set NAME=VALUE` and `--params FILE`.

use super::Failure;
use super::args::Point;

/// The `(name, value)` overrides, file first, then `--set` in order.
pub fn overrides(p: &Point) -> Result<Vec<(String, f64)>, Failure> {
    let mut out = Vec::new();
    if let Some(path) = &p.params {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Failure::Usage(format!("cannot read parameter file {}: {e}", path.display())))?;
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| Failure::Usage(format!("{}: {}", path.display(), e.message())))?;
        for (key, value) in table {
            let x = match value {
                toml::Value::Float(x) => x,
                toml::Value::Integer(i) => i as f64,
                other => {
                    return Err(Failure::Usage(format!(
                        "{}: `{key}` must be a number, found {}",
                        path.display(),
                        other.type_str()
                    )));
                }
            };
            out.push((key, x));
        }
    }
    for s in &p.set {
        let Some((name, value)) = s.split_once('=') else {
            return Err(Failure::Usage(format!("`--set {s}`: expected NAME=VALUE")));
        };
        let x: f64 = value
            .trim()
            .parse()
            .map_err(|_| Failure::Usage(format!("`--set {s}`: `{value}` is not a number")))?;
        if !x.is_finite() {
            return Err(Failure::Usage(format!("`--set {s}`: the value must be finite")));
        }
        out.push((name.trim().to_owned(), x));
    }
    Ok(out)
}
