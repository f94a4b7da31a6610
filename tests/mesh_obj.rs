//! OBJ loading: the committed example files, and clear errors for bad ones.

use std::path::{Path, PathBuf};

use glam::Vec3;
use texl::render::geometry::mesh::{Bvh, MeshError, TriangleMesh};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// Writes `contents` to a fresh file under the system temp directory.
fn temporary_obj(name: &str, contents: &str) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("texl-mesh-obj-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let path = directory.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

#[test]
fn cube_with_quads_and_uvs_loads_triangulated_with_computed_normals() {
    let cube = TriangleMesh::from_obj(example("mesh_cube.obj")).unwrap();
    cube.validate().unwrap();
    // 6 quads → 12 triangles; a cube of side 2 has area 24.
    assert_eq!(cube.triangle_count(), 12);
    assert!((cube.surface_area() - 24.0).abs() < 1e-5);
    assert!(cube.centroid().length() < 1e-6);
    let bounds = cube.bounds();
    assert_eq!(
        (bounds.min, bounds.max),
        (Vec3::splat(-1.0), Vec3::splat(1.0))
    );
    let uvs = cube.uvs.as_ref().expect("the file has vt");
    assert!(uvs.iter().all(|uv| uv.x == 0.0 || uv.x == 1.0));
    // No vn in the file: smooth normals were computed; a corner's normal
    // averages its faces, so it points along the diagonal out of the cube.
    let normals = cube.normals.as_ref().expect("normals computed");
    for (p, n) in cube.positions.iter().zip(normals) {
        assert!(
            (n.length() - 1.0).abs() < 1e-5 && n.dot(*p) > 0.0,
            "{p} {n}"
        );
    }
    // The winding in the file faces outwards, and a ray finds the +x face.
    let bvh = Bvh::build(&cube);
    let hit = bvh
        .intersect(
            &cube,
            Vec3::new(5.0, 0.1, 0.2),
            Vec3::NEG_X,
            0.0,
            f32::INFINITY,
        )
        .unwrap();
    assert!((hit.t - 4.0).abs() < 1e-5);
    let surface = cube.surface_at(&hit);
    assert!(surface.ng.abs_diff_eq(Vec3::X, 1e-6), "{surface:?}");
}

#[test]
fn pyramid_keeps_its_file_normals_normalised_and_has_no_uvs() {
    let pyramid = TriangleMesh::from_obj(example("mesh_pyramid.obj")).unwrap();
    assert_eq!(pyramid.triangle_count(), 6);
    assert!(pyramid.uvs.is_none());
    let normals = pyramid.normals.as_ref().unwrap();
    let sloped = Vec3::new(0.0, -1.0, 1.0).normalize();
    assert!(
        normals.iter().any(|n| n.abs_diff_eq(sloped, 1e-6)),
        "{normals:?}"
    );
    assert!(normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-6));
    // Base area 4 plus four sides of area √2 each.
    assert!((pyramid.surface_area() - (4.0 + 4.0 * 2f32.sqrt())).abs() < 1e-5);
}

#[test]
fn bad_obj_files_give_clear_errors() {
    let missing = example("no_such_mesh.obj");
    let error = TriangleMesh::from_obj(&missing).unwrap_err();
    assert!(matches!(error, MeshError::ObjLoad { .. }));
    let message = error.to_string();
    assert!(
        // The operating system's reason, not tobj's "open file failed".
        message.contains("no_such_mesh.obj") && message.contains("No such file or directory"),
        "{message}"
    );

    let out_of_range = temporary_obj("out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
    let error = TriangleMesh::from_obj(&out_of_range).unwrap_err();
    assert!(error.to_string().contains("out_of_range.obj"), "{error}");

    let garbage = temporary_obj("garbage.obj", "v 0 zero 0\n");
    assert!(matches!(
        TriangleMesh::from_obj(&garbage),
        Err(MeshError::ObjLoad { .. })
    ));

    let only_points = temporary_obj("points.obj", "v 0 0 0\nv 1 0 0\np 1 2\n");
    assert_eq!(
        TriangleMesh::from_obj(&only_points).unwrap_err(),
        MeshError::NoTriangles {
            path: only_points.clone()
        }
    );
}

#[test]
fn validate_names_the_bad_index_or_attribute() {
    let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let error = TriangleMesh::new(positions.clone(), None, None, vec![[0, 1, 3]]).unwrap_err();
    assert_eq!(
        error,
        MeshError::IndexOutOfRange {
            triangle: 0,
            index: 3,
            vertex_count: 3
        }
    );
    let error = TriangleMesh::new(
        positions.clone(),
        Some(vec![Vec3::Z]),
        None,
        vec![[0, 1, 2]],
    )
    .unwrap_err();
    assert_eq!(
        error,
        MeshError::AttributeLength {
            attribute: "normals",
            expected: 3,
            found: 1
        }
    );
    let error = TriangleMesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::NAN],
        None,
        None,
        vec![[0, 1, 2]],
    )
    .unwrap_err();
    assert_eq!(error, MeshError::NonFinitePosition { vertex: 2 });
}

/// The OBJ line and message of a file `from_obj` must refuse.
fn obj_error(name: &str, contents: &str) -> (Option<usize>, String) {
    match TriangleMesh::from_obj(temporary_obj(name, contents)) {
        Err(MeshError::ObjLoad { line, message, .. }) => (line, message),
        other => panic!("{name}: expected an OBJ load error, got {other:?}"),
    }
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nvn 0 1 0\n";

#[test]
fn obj_texcoord_index_out_of_range_is_an_error_on_its_line() {
    // tobj adds a negative index to the count so far: -4 after three `vt`s
    // overflowed its offset arithmetic.
    let (line, message) = obj_error(
        "texcoord_relative.obj",
        &format!("{TRIANGLE}v 1 1 0\nf 1/1 4/2 3/3 2/-4\n"),
    );
    assert_eq!(line, Some(10), "{message}");
    assert!(
        message.contains("texture-coordinate index -4") && message.contains("`f 1/1 4/2 3/3 2/-4`"),
        "{message}"
    );
    let (line, message) = obj_error("texcoord_zero.obj", &format!("{TRIANGLE}f 1/0 2/1 3/1\n"));
    assert_eq!(line, Some(9), "{message}");
    assert!(message.contains("texture-coordinate index 0"), "{message}");
}

#[test]
fn obj_normal_index_that_wraps_tobjs_offset_is_an_error_not_another_normal() {
    // 3 × (this − 1) wraps to 2 in 64 bits: without the check tobj read the
    // second normal for it and accepted the mesh.
    let (line, message) = obj_error(
        "normal_wraps.obj",
        &format!("{TRIANGLE}f 1//6148914691236517207 2//1 3//1\n"),
    );
    assert_eq!(line, Some(9), "{message}");
    assert!(
        message.contains("normal index 6148914691236517207") && message.contains("2 `vn`"),
        "{message}"
    );
    let (line, message) = obj_error(
        "normal_relative.obj",
        &format!("{TRIANGLE}f 1//-3 2//1 3//1\n"),
    );
    assert_eq!(line, Some(9), "{message}");
    assert!(message.contains("normal index -3"), "{message}");
    // In-range relative and absolute indices still load.
    let mesh = TriangleMesh::from_obj(temporary_obj(
        "relative_ok.obj",
        &format!("{TRIANGLE}f -3/-3/-2 -2/-2/-2 -1/-1/-2\n"),
    ))
    .unwrap();
    assert_eq!(mesh.triangle_count(), 1);
}

/// OBJ inputs the `obj` fuzz target once failed on: each loads to a valid
/// mesh or is refused with an error on an OBJ line.
#[test]
fn fuzz_obj_regressions_load_or_fail_cleanly() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions/obj");
    let mut replayed = 0;
    for entry in std::fs::read_dir(&dir).expect("fuzz/regressions/obj") {
        let path = entry.expect("entry").path();
        match TriangleMesh::from_obj(&path) {
            Ok(mesh) => mesh.validate().unwrap(),
            Err(MeshError::ObjLoad { line, message, .. }) => {
                assert!(line.is_some(), "{}: {message}", path.display())
            }
            Err(other) => panic!("{}: {other}", path.display()),
        }
        replayed += 1;
    }
    assert!(
        replayed >= 1,
        "no OBJ fuzz regressions in {}",
        dir.display()
    );
}
