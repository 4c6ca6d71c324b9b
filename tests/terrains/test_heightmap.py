"""terrains.heightmap: reading .npy / 16-bit .png heightmaps and meshes, and the errors that
name the problem (unreadable file, wrong resolution, a kind of file we do not read)."""

from __future__ import annotations

import numpy as np
import pytest

from terrains.heightmap import HeightMap, TerrainError, load_heightmap, rasterise_mesh


def test_npy_round_trip(tmp_path):
    H = np.arange(12, dtype=float).reshape(3, 4) * 0.01
    f = tmp_path / "h.npy"
    np.save(f, H)
    hm = load_heightmap(f, 0.02, (1.0, -1.0))
    assert hm.shape == (3, 4)
    assert np.array_equal(hm.heights, H)
    X, Y = hm.cell_xy()
    assert X[0, 0] == 1.0 and Y[0, 0] == -1.0
    assert X[0, 3] == pytest.approx(1.06) and Y[2, 0] == pytest.approx(-0.96)  # row = y
    assert hm.bounds_xy() == pytest.approx((0.99, -1.01, 1.07, -0.95))


def test_png_16_bit(tmp_path):
    from PIL import Image

    counts = np.array([[0, 1000], [2000, 65535]], dtype=np.uint16)
    f = tmp_path / "h.png"
    Image.fromarray(counts).save(f)
    hm = load_heightmap(f, 0.01)
    assert np.allclose(hm.heights, counts * 0.001)
    hm = load_heightmap(f, 0.01, z_scale=0.0001, z_offset=-1.0)
    assert np.allclose(hm.heights, counts * 0.0001 - 1.0)


def test_png_8_bit_refused(tmp_path):
    from PIL import Image

    f = tmp_path / "rgb.png"
    Image.fromarray(np.zeros((4, 4, 3), dtype=np.uint8)).save(f)
    with pytest.raises(TerrainError, match="16-bit greyscale"):
        load_heightmap(f, 0.01)


def test_mesh_file(tmp_path):
    import trimesh

    box = trimesh.creation.box(extents=[0.5, 0.4, 0.1])  # top at z = 0.05
    f = tmp_path / "box.stl"
    box.export(f)
    hm = load_heightmap(f, 0.01)
    assert hm.shape == (40, 50)
    assert np.allclose(hm.heights[np.isfinite(hm.heights)], 0.05)
    assert np.isfinite(hm.heights).sum() >= 48 * 38
    for suffix in (".obj", ".ply"):
        g = tmp_path / f"box{suffix}"
        box.export(g)
        assert np.nanmax(load_heightmap(g, 0.02).heights) == pytest.approx(0.05)


def test_heightmap_to_mesh_and_back():
    rng = np.random.default_rng(0)
    hm = HeightMap(rng.uniform(0, 0.05, (20, 30)), 0.01, (0.3, 0.2))
    back = rasterise_mesh(hm.to_mesh(), hm.resolution, hm.origin)
    inner = (slice(0, 19), slice(0, 29))  # the last row and column lie on the mesh border
    assert np.allclose(back.heights[inner], hm.heights[inner], atol=1e-12)


@pytest.mark.parametrize(
    "content, suffix, message",
    [
        (b"not an array", ".npy", "cannot read h.npy"),
        (b"not an image", ".png", "cannot read h.png"),
        (b"solid nothing\nendsolid", ".stl", "h.stl"),
        (b"", ".obj", "h.obj"),
        (b"x", ".tif", "unknown kind of file"),
    ],
)
def test_unreadable_files(tmp_path, content, suffix, message):
    f = tmp_path / f"h{suffix}"
    f.write_bytes(content)
    with pytest.raises(TerrainError, match=message) as e:
        load_heightmap(f, 0.01)
    assert e.value.field == "file"


def test_bad_arrays(tmp_path):
    f = tmp_path / "h.npy"
    np.save(f, np.zeros((2, 3, 4)))
    with pytest.raises(TerrainError, match="3-D array"):
        load_heightmap(f, 0.01)
    np.save(f, np.array(["a", "b"]))
    with pytest.raises(TerrainError, match="numbers"):
        load_heightmap(f, 0.01)
    np.save(f, np.full((3, 3), np.inf))
    with pytest.raises(TerrainError, match="infinite"):
        load_heightmap(f, 0.01)


def test_missing_file(tmp_path):
    with pytest.raises(TerrainError, match="no file"):
        load_heightmap(tmp_path / "nothing.npy", 0.01)


@pytest.mark.parametrize("resolution", [0.0, -0.01, float("nan"), float("inf")])
def test_bad_resolution(tmp_path, resolution):
    f = tmp_path / "h.npy"
    np.save(f, np.zeros((3, 3)))
    with pytest.raises(TerrainError) as e:
        load_heightmap(f, resolution)
    assert e.value.field == "resolution"


def test_heightmap_needs_its_resolution(tmp_path):
    f = tmp_path / "h.npy"
    np.save(f, np.zeros((3, 3)))
    with pytest.raises(TerrainError, match="resolution: h.npy is a heightmap"):
        load_heightmap(f)


def test_mesh_raster_too_fine(tmp_path):
    import trimesh

    with pytest.raises(TerrainError, match="resolution"):
        rasterise_mesh(trimesh.creation.box(extents=[10, 10, 1]), 0.001)


def test_resolution_bounds(tmp_path):
    f = tmp_path / "h.npy"
    np.save(f, np.zeros((3, 3)))
    for bad in (5e-324, 1e-4, 11.0):
        with pytest.raises(TerrainError, match="outside"):
            load_heightmap(f, bad)
