//! Checks of single scene values that serde cannot make: finite, in
//! range, a colour not negative. Each takes the spanned value and its key
//! and returns the value or an error at its position, so a builder states
//! each rule once. The bounds on a scene's work live here, beside the
//! checks that apply them.

use super::error::{ErrorAt, SceneError};
use super::schema::{Point3, Vector3};
use crate::render::geometry::frame::MAX_COORDINATE;
use glam::{DVec3, Vec3};
use std::ops::RangeInclusive;
use toml::Spanned;

/// Shadow samples of a sphere light, per shading point: each is a shadow
/// ray, so the bound keeps a light from multiplying a render's work by
/// more than the largest sample counts any image needs.
pub const LIGHT_SAMPLES: RangeInclusive<u32> = 1..=4096;

/// Steps around the axis of a vase (each is a ring of triangles).
pub const VASE_SEGMENTS: RangeInclusive<u32> = 3..=4096;

/// Subdivisions per side of each of the teapot's 32 Bézier patches: the
/// triangles grow with the square (64 makes 262,144 triangles and loads in
/// well under a second; 256 took 23 s and 514 MB).
pub const TEAPOT_SUBDIVISIONS: RangeInclusive<u32> = 1..=64;

/// The Phong and Blinn–Phong exponent: beyond this the highlight is
/// narrower than any pixel and the power only risks overflow.
pub const SHININESS: RangeInclusive<f32> = 0.0..=10_000.0;

/// A count of `key` within `range`.
pub(super) fn count_in(
    value: &Spanned<u32>,
    key: &str,
    range: &RangeInclusive<u32>,
    error_at: &ErrorAt<'_>,
) -> Result<u32, SceneError> {
    let count = *value.get_ref();
    if range.contains(&count) {
        Ok(count)
    } else {
        Err(error_at(
            Some(value.span()),
            format!(
                "`{key}` = {count} is out of range ({} to {})",
                range.start(),
                range.end()
            ),
        ))
    }
}

/// A finite number of `key` within `range`.
pub(super) fn number_in(
    value: &Spanned<f32>,
    key: &str,
    range: &RangeInclusive<f32>,
    error_at: &ErrorAt<'_>,
) -> Result<f32, SceneError> {
    let number = *value.get_ref();
    if range.contains(&number) {
        Ok(number)
    } else {
        Err(error_at(
            Some(value.span()),
            format!(
                "`{key}` = {number} is out of range ({} to {})",
                range.start(),
                range.end()
            ),
        ))
    }
}

/// A finite number of `key` greater than 0.
pub(super) fn positive_number(
    value: &Spanned<f32>,
    key: &str,
    error_at: &ErrorAt<'_>,
) -> Result<f32, SceneError> {
    let number = *value.get_ref();
    if number > 0.0 && number.is_finite() {
        Ok(number)
    } else {
        Err(error_at(
            Some(value.span()),
            format!("`{key}` must be positive, not {number}"),
        ))
    }
}

/// A number of `key` greater than 0 and at most `most`.
pub(super) fn positive_at_most(
    value: &Spanned<f32>,
    key: &str,
    most: f32,
    error_at: &ErrorAt<'_>,
) -> Result<f32, SceneError> {
    let number = *value.get_ref();
    if number > 0.0 && number <= most {
        Ok(number)
    } else {
        Err(error_at(
            Some(value.span()),
            format!("`{key}` must be greater than 0 and at most {most}, not {number}"),
        ))
    }
}

/// A finite number of `key`.
pub(super) fn finite_number(
    value: &Spanned<f32>,
    key: &str,
    error_at: &ErrorAt<'_>,
) -> Result<f32, SceneError> {
    let number = *value.get_ref();
    if number.is_finite() {
        Ok(number)
    } else {
        Err(error_at(
            Some(value.span()),
            format!("`{key}` must be finite, not {number}"),
        ))
    }
}

/// A point or direction of `key`, every component finite.
pub(super) fn finite_vector(
    value: &Spanned<Vector3>,
    key: &str,
    error_at: &ErrorAt<'_>,
) -> Result<Vec3, SceneError> {
    let vector = Vec3::from(*value.get_ref());
    if vector.is_finite() {
        Ok(vector)
    } else {
        Err(error_at(
            Some(value.span()),
            format!("`{key}` {vector} must be finite"),
        ))
    }
}

/// A world position of `key`: finite, and no coordinate beyond
/// [`MAX_COORDINATE`], past which f64 cannot place a unit-sized object.
pub(super) fn world_position(
    value: &Spanned<Point3>,
    key: &str,
    error_at: &ErrorAt<'_>,
) -> Result<DVec3, SceneError> {
    let point = DVec3::from(value.get_ref().0);
    if !point.is_finite() {
        return Err(error_at(
            Some(value.span()),
            format!("`{key}` {point} must be finite"),
        ));
    }
    if point.abs().max_element() > MAX_COORDINATE {
        return Err(error_at(
            Some(value.span()),
            format!(
                "`{key}` {point} is too far from the origin: coordinates must be within \
                 ±2^50 (about 1.13e15), beyond which f64 cannot place a point to better \
                 than half a unit"
            ),
        ));
    }
    Ok(point)
}

/// A colour or intensity of `key`: finite and not negative in any channel.
pub(super) fn colour(
    value: &Spanned<Vector3>,
    key: &str,
    error_at: &ErrorAt<'_>,
) -> Result<Vec3, SceneError> {
    let vector = Vec3::from(*value.get_ref());
    if vector.is_finite() && vector.min_element() >= 0.0 {
        Ok(vector)
    } else {
        Err(error_at(
            Some(value.span()),
            format!("`{key}` {vector} must be finite and not negative"),
        ))
    }
}

/// `colour` of an optional key, `default` when absent.
pub(super) fn colour_or(
    value: &Option<Spanned<Vector3>>,
    key: &str,
    default: Vec3,
    error_at: &ErrorAt<'_>,
) -> Result<Vec3, SceneError> {
    value
        .as_ref()
        .map_or(Ok(default), |value| colour(value, key, error_at))
}
