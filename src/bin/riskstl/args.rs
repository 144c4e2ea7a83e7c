//! Small shared argument helpers.
use crate::CliError;

/// Parsed arguments: positionals and `--flag [value]` options.
pub struct Args {
    /// Positional arguments in order.
    pub positional: Vec<String>,
    /// `(name, value)`; flags without a value have `None`.
    pub options: Vec<(String, Option<String>)>,
}

impl Args {
    /// Split `argv`; `flags` lists the options that take no value.
    pub fn parse(argv: &[String], flags: &[&str]) -> Result<Args, CliError> {
        let mut positional = Vec::new();
        let mut options = Vec::new();
        let mut it = argv.iter();
        while let Some(a) = it.next() {
            if let Some(name) = a.strip_prefix("--") {
                if flags.contains(&name) {
                    options.push((name.to_string(), None));
                } else {
                    let v = it
                        .next()
                        .ok_or_else(|| CliError::user(format!("option --{name} needs a value")))?;
                    options.push((name.to_string(), Some(v.clone())));
                }
            } else {
                positional.push(a.clone());
            }
        }
        Ok(Args {
            positional,
            options,
        })
    }

    /// The value of `--name`, if given.
    pub fn get(&self, name: &str) -> Option<&str> {
        self.options
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .and_then(|(_, v)| v.as_deref())
    }

    /// Whether the flag `--name` was given.
    pub fn flag(&self, name: &str) -> bool {
        self.options.iter().any(|(n, _)| n == name)
    }

    /// `--name` parsed as a number.
    pub fn get_f64(&self, name: &str) -> Result<Option<f64>, CliError> {
        match self.get(name) {
            None => Ok(None),
            Some(v) => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| CliError::user(format!("--{name}: '{v}' is not a finite number"))),
        }
    }

    /// Reject options not in `known`.
    pub fn only(&self, known: &[&str]) -> Result<(), CliError> {
        for (n, _) in &self.options {
            if !known.contains(&n.as_str()) {
                return Err(CliError::user(format!("unknown option --{n}")));
            }
        }
        Ok(())
    }
}

/// A FORMULA argument: the text itself, or `@path` to read a file.
pub fn formula_text(arg: &str) -> Result<String, CliError> {
    match arg.strip_prefix('@') {
        Some(path) => std::fs::read_to_string(path)
            .map_err(|e| CliError::user(format!("cannot read {path}: {e}"))),
        None => Ok(arg.to_string()),
    }
}

/// Print a serialisable value as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(v: &T) -> Result<(), CliError> {
    let s = serde_json::to_string_pretty(v).map_err(|e| CliError::user(e.to_string()))?;
    write_stdout(&s)
}

/// Write `text` and a newline on stdout; a closed pipe (`riskstl ... | head`) is not an
/// error.
pub fn write_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::user(format!("cannot write to stdout: {e}")))
        }
        _ => Ok(()),
    }
}
