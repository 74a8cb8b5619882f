"""microscatter.microgeom against the microgeom CLI (same library calls)."""

import numpy as np
import pytest

import microscatter as ms
from conftest import bits_equal


@pytest.fixture(scope="module")
def cli_mesh(tmp_path_factory, run_cli):
    path = tmp_path_factory.mktemp("microgeom") / "ridged.ply"
    run_cli("microgeom", "generate", "ridged", "--theta-r", 20, "--pitch", 10, "--size",
            "40x30", "--resolution", 3, "-o", path)
    return path


def test_generate_gives_the_cli_mesh_bit_for_bit(cli_mesh):
    got = ms.microgeom.generate("ridged", ridge_angle_deg=20, pitch_um=10, width_um=40,
                                height_um=30, resolution_um=3)
    ref = ms.microgeom.read_mesh(str(cli_mesh))
    assert got.vertices.dtype == np.float32 and got.faces.dtype == np.uint32
    assert np.array_equal(got.vertices, ref.vertices)
    assert np.array_equal(got.faces, ref.faces)
    assert got.tile_um == ref.tile_um and got.periodic and ref.periodic


def test_metrics_match_cli_info(cli_mesh, cli_json):
    ref = cli_json("microgeom", "info", cli_mesh)
    got = ms.microgeom.metrics(ms.microgeom.read_mesh(str(cli_mesh)))
    assert got["vertices"] == ref["vertices"] and got["triangles"] == ref["triangles"]
    for key in ["area_um2", "projected_area_um2", "upward_projected_area_um2",
                "bounding_sphere_radius_um", "smallest_feature_um"]:
        assert bits_equal(got[key], ref[key]), key
    assert bits_equal(got["heights"]["sq_um"], ref["sq_um"])
    assert bits_equal(got["heights"]["sa_um"], ref["sa_um"])
    assert bits_equal([got["min_edge_um"], got["max_edge_um"]], ref["edge_length_um"])
    assert got["is_heightfield"] == ref["heightfield"]


def test_mesh_from_numpy_round_trips(tmp_path):
    vertices = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0.5], [0, 1, 0]], dtype=np.float64)
    faces = np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64)
    mesh = ms.microgeom.Mesh(vertices, faces)
    assert np.array_equal(mesh.vertices, vertices.astype(np.float32))
    assert np.array_equal(mesh.faces, faces)
    assert mesh.tile_um == (0.0, 0.0, 2.0, 1.0) and not mesh.periodic
    # The arrays are read-only views of the mesh, which they keep alive.
    v = ms.microgeom.Mesh(vertices, faces).vertices
    assert not v.flags.writeable and not v.flags.owndata
    assert np.array_equal(v, mesh.vertices)
    path = tmp_path / "quad.ply"
    ms.microgeom.write_mesh(str(path), mesh)
    back = ms.microgeom.read_mesh(str(path))
    assert np.array_equal(back.vertices, mesh.vertices)
    assert np.array_equal(back.faces, mesh.faces)
    area = ms.microgeom.metrics(mesh)["area_um2"]
    # Two triangles of the plane through (0,0,0), (2,0,0), (2,1,0.5), (0,1,0).
    a = 0.5 * np.linalg.norm(np.cross(vertices[1] - vertices[0], vertices[2] - vertices[0]))
    b = 0.5 * np.linalg.norm(np.cross(vertices[2] - vertices[0], vertices[3] - vertices[0]))
    assert np.isclose(area, a + b)


def test_heightmap_from_numpy():
    heights = np.array([[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]])
    mesh = ms.microgeom.from_heightmap(heights, pitch_um=0.5, pitch_y_um=2.0)
    assert mesh.vertex_count == 6 and mesh.triangle_count == 4
    # Vertex k is pixel k; row 0 is the top of the picture (largest y).
    expect = [[i * 0.5, (1 - j) * 2.0, heights[j, i]] for j in range(2) for i in range(3)]
    assert np.array_equal(mesh.vertices, np.array(expect, dtype=np.float32))
    periodic = ms.microgeom.from_heightmap(heights, 0.5, periodic=True)
    assert periodic.periodic and periodic.vertex_count == 12
    stats = ms.microgeom.metrics(ms.microgeom.from_heightmap(np.zeros((4, 4)), 1.0))["heights"]
    assert stats["sq_um"] == 0.0


def test_bad_input_is_a_value_error_naming_it():
    with pytest.raises(ValueError, match="^vertices: expected shape"):
        ms.microgeom.Mesh(np.zeros((3, 2)), [[0, 1, 2]])
    with pytest.raises(ValueError, match="^faces: face 0 refers to vertex 7 of 3"):
        ms.microgeom.Mesh(np.zeros((3, 3)), [[0, 1, 7]])
    with pytest.raises(ValueError, match="^faces: expected integer"):
        ms.microgeom.Mesh(np.zeros((3, 3)), np.array([[0.0, 1.0, 2.0]]))
    with pytest.raises(ValueError, match="^heights_um: element 1 is nan"):
        ms.microgeom.from_heightmap(np.array([[0.0, np.nan], [0, 0]]), 1.0)
    with pytest.raises(ValueError, match="^heights_um: expected a 2-D"):
        ms.microgeom.from_heightmap(np.zeros(4), 1.0)
    with pytest.raises(ValueError, match="unknown parameter 'pitch'"):
        ms.microgeom.generate("ridged", pitch=3)
    with pytest.raises(ValueError, match="pitch"):
        ms.microgeom.generate("ridged", pitch_um=-1)
    with pytest.raises(ValueError):
        ms.microgeom.generate("no-such-kind")
    with pytest.raises(OSError, match="no-such-file.ply"):
        ms.microgeom.read_mesh("/no-such-file.ply")
    assert "sinusoid" in ms.microgeom.kinds()
