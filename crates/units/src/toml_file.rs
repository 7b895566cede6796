//! Reading a TOML file into a schema, with the dotted path and the line of whatever it gets
//! wrong (a value a checked quantity refuses, an unknown key, a missing field).

/// A TOML file that does not parse into its schema: where, which field, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{source_name}{}: {}{message}", line.map_or(String::new(), |l| format!(" line {l}")), field.as_ref().map_or(String::new(), |f| format!("{f}: ")))]
pub struct TomlError {
    /// The file (or other source) name.
    pub source_name: String,
    /// The line of the offending value or key, if the parser knows it.
    pub line: Option<usize>,
    /// The dotted path of the field (`actuators[0].valve.delay_s`), if inside one.
    pub field: Option<String>,
    /// What is wrong (the value's rule, an unknown key, a missing field).
    pub message: String,
}

/// Reads a TOML document into `T`: a value its type refuses is reported with the field's
/// dotted path and its line (`source_name` names the file).
pub fn from_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    source_name: &str,
) -> Result<T, TomlError> {
    let error = |e: toml::de::Error, field: Option<String>| TomlError {
        source_name: source_name.to_string(),
        line: e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1),
        field,
        message: e.message().replace('\n', " "),
    };
    let deserializer = toml::Deserializer::parse(text).map_err(|e| error(e, None))?;
    serde_path_to_error::deserialize(deserializer).map_err(|e| {
        let path = e.path().to_string();
        let field = (path != ".").then_some(path);
        error(e.into_inner(), field)
    })
}

/// An error and its causes on one line, `outer: cause: its cause`, as the binary prints them
/// (for tests and tools that report an error without anyhow).
pub fn one_line(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}
