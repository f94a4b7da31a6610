//! The render frame: where f32 coordinates are measured from.
//!
//! A scene is held in f64 (object positions, the camera, light positions).
//! Each render picks one exact world point O near the camera and runs
//! intersection and shading in f32 coordinates relative to O: each
//! object's placement relative to O is formed in f64 and rounded to f32
//! once, so a sphere 1e9 from the world origin with the camera 5 units away
//! is, for the renderer, a sphere about 5 units away. Precision then
//! depends on the distance to the camera, not to the world origin.
//!
//! O is the camera position snapped to a grid of [`FRAME_GRID`] units
//! (per axis), not the camera position itself: a scene whose camera is
//! within half a cell of the origin keeps O = 0, so it renders exactly as
//! in absolute coordinates (the same bytes), and a camera moving inside one
//! cell (an animation) keeps the same frame, so its geometry does not
//! shimmer from frame to frame with the rounding. The price is that f32
//! coordinates near the camera are up to half a cell (16 units per axis)
//! long: an f32 spacing of 2e-6 there, against 5e-7 at 5 units.

use glam::DVec3;

/// The grid the frame origin snaps to, per axis (a power of two, so the
/// snap is exact in f64 at every distance).
pub const FRAME_GRID: f64 = 32.0;

/// The largest coordinate magnitude a scene position may have:
/// 2⁵⁰ ≈ 1.13e15, where f64 spaces values 0.25 apart. Beyond it f64 cannot
/// place a point more finely than half a unit (at 2⁵³ ≈ 9e15 not even the
/// integers), so a unit-sized object or a camera a few units from what it
/// looks at can no longer be placed: the scene loader rejects such a
/// position rather than render a rounded-away scene.
pub const MAX_COORDINATE: f64 = 1_125_899_906_842_624.0;

/// The frame origin of a render whose camera is at `camera_position`: the
/// camera position snapped to [`FRAME_GRID`] per axis (zero near the world
/// origin).
pub fn frame_origin(camera_position: DVec3) -> DVec3 {
    let snapped = (camera_position / FRAME_GRID).round() * FRAME_GRID;
    if snapped.is_finite() {
        snapped
    } else {
        DVec3::ZERO
    }
}

/// `point − origin` rounded to f32 once: a world position in the frame.
pub fn relative_to(point: DVec3, origin: DVec3) -> glam::Vec3A {
    (point - origin).as_vec3().into()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Near the origin the frame is the world (O = 0), so a scene renders
    /// with the same f32 coordinates as in absolute terms; far out O is a
    /// grid point within half a cell of the camera, exactly.
    #[test]
    fn frame_origin_is_zero_near_the_origin_and_a_grid_point_far_out() {
        assert_eq!(frame_origin(DVec3::new(0.0, 1.5, 8.2)), DVec3::ZERO);
        assert_eq!(frame_origin(DVec3::new(-15.9, 15.9, 0.0)), DVec3::ZERO);
        for distance in [1e6, 1e9, 1e12, 1e15] {
            let camera = DVec3::new(distance + 3.0, 4.0, distance - 6.5);
            let origin = frame_origin(camera);
            assert!((camera - origin).abs().max_element() <= FRAME_GRID / 2.0);
            assert_eq!(origin % FRAME_GRID, DVec3::ZERO, "{origin}");
        }
    }

    #[test]
    fn relative_positions_round_once() {
        let origin = DVec3::new(1e12, 0.0, 1e12);
        let point = origin + DVec3::new(0.125, 1.0, -5.0);
        let relative = relative_to(point, origin);
        assert_eq!(relative, glam::Vec3A::new(0.125, 1.0, -5.0));
    }
}
