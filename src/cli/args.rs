//! Argument parsers shared by the subcommands (a leaf: subcommands import
//! it, it imports none of them).

use texl::render::ParameterValue;

/// `WIDTHxHEIGHT`, e.g. `512x384`.
pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (width, height) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT"))?;
    let parse = |side: &str| {
        side.trim()
            .parse::<u32>()
            .map_err(|error| format!("`{side}` in `{text}`: {error}"))
    };
    Ok((parse(width)?, parse(height)?))
}

/// `--set name=value`: a number, `true`/`false`, `x,y,z`, or text (the
/// texture compiler checks the value against the parameter's type).
pub fn parse_parameter(text: &str) -> Result<(String, ParameterValue), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set `{text}`: expected name=value"))?;
    let value = value.trim();
    let parsed = if let Ok(float) = value.parse::<f32>() {
        ParameterValue::Float(float)
    } else if let Ok(flag) = value.parse::<bool>() {
        ParameterValue::Bool(flag)
    } else if let Ok(vector) = value
        .split(',')
        .map(|part| part.trim().parse::<f32>())
        .collect::<Result<Vec<f32>, _>>()
    {
        ParameterValue::Vector(vector)
    } else {
        ParameterValue::Text(value.to_string())
    };
    Ok((name.trim().to_string(), parsed))
}
