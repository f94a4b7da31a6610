//! OBJ loading never panics on any bytes, and every mesh it accepts is
//! valid (in-range indices, finite positions and normals). The bytes go through a file because
//! loading takes a path, as scenes give it.
#![no_main]

use libfuzzer_sys::fuzz_target;
use texl::render::geometry::mesh::TriangleMesh;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("texl-fuzz-obj-{}.obj", std::process::id()));
    std::fs::write(&path, data).expect("write the fuzz input");
    if let Ok(mesh) = TriangleMesh::from_obj(&path) {
        assert_eq!(mesh.validate(), Ok(()), "from_obj returned an invalid mesh");
        let normals = mesh.normals.as_deref().unwrap_or_default();
        assert!(normals.iter().all(|n| n.is_finite()), "a non-finite normal");
    }
});
