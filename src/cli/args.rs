//! Argument parsers shared by the subcommands (a leaf: subcommands import
//! it, it imports none of them).

use std::collections::BTreeMap;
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

/// `--set name=value`: an integer, a number, `true`/`false`, `x,y,z`, or
/// text (the texture checks the value against the parameter's type).
/// Numbers are read exactly: an integer as an integer, a float as an f64.
pub fn parse_parameter(text: &str) -> Result<(String, ParameterValue), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set `{text}`: expected name=value"))?;
    let value = value.trim();
    let parsed = if let Ok(integer) = value.parse::<i64>() {
        ParameterValue::Int(integer)
    } else if let Ok(float) = value.parse::<f64>() {
        ParameterValue::Float(float)
    } else if let Ok(flag) = value.parse::<bool>() {
        ParameterValue::Bool(flag)
    } else if let Ok(vector) = value
        .split(',')
        .map(|part| part.trim().parse::<f64>())
        .collect::<Result<Vec<f64>, _>>()
    {
        ParameterValue::Vector(vector)
    } else {
        ParameterValue::Text(value.to_string())
    };
    Ok((name.trim().to_string(), parsed))
}

/// Every `--set` of a command, in order (a later one for the same name
/// wins).
pub fn parse_parameters(texts: &[String]) -> Result<BTreeMap<String, ParameterValue>, String> {
    let mut parameters = BTreeMap::new();
    for text in texts {
        let (name, value) = parse_parameter(text)?;
        parameters.insert(name, value);
    }
    Ok(parameters)
}
