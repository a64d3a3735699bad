"""The sylva Python module against analytic answers and against the CLI on the same files.

Run by ctest (python.pytest) with PYTHONPATH=build/python and SYLVA_CLI = the built CLI; the working
directory is the source tree, so ../shared/data is the shared datasets when present.
"""
import json
import os
import random
import subprocess
from pathlib import Path

import numpy as np
import pytest

import sylva

CLI = os.environ.get("SYLVA_CLI", "build/bin/sylva")
CWFID = Path("../shared/data/cwfid")


def run_cli(*args):
    done = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done


def test_version_matches_the_cli():
    assert run_cli("--version").stdout.strip() == f"sylva {sylva.__version__}"


def test_index_of_arrays_is_the_formula():
    red = np.full((4, 5), 40, np.uint8)
    nir = np.full((4, 5), 200, np.uint8)
    img = sylva.MultispectralImage.from_arrays(red=red, nir=nir, max=255)
    assert img.shape == (4, 5)
    assert img.bands == ["red", "nir"]
    ndvi = sylva.index(img, "ndvi")
    assert ndvi.dtype == np.float32 and ndvi.shape == (4, 5)
    np.testing.assert_allclose(ndvi, (200 - 40) / (200 + 40), rtol=1e-6)
    # Inputs are copied: changing the array afterwards does not change the image.
    red[:] = 0
    assert float(img.band("red")[0, 0]) == 40.0


def test_band_views_share_the_image_memory():
    img = sylva.MultispectralImage.from_arrays(red=np.arange(12, dtype=np.float32).reshape(3, 4), max=11)
    a, b = img.band("red"), img.band("red")
    assert np.shares_memory(a, b)
    assert a[2, 3] == 11.0


def test_superpixels_of_two_flat_halves_are_two_regions():
    red = np.zeros((20, 30), np.float32)
    red[:, 15:] = 200
    img = sylva.MultispectralImage.from_arrays(red=red, green=red, blue=red)
    labels = sylva.superpixels(img, sigma=0.0, k=100, min_size=10)
    assert labels.dtype == np.int32
    assert set(np.unique(labels)) == {0, 1}
    assert len(set(labels[:, :15].ravel())) == 1 and labels[0, 0] != labels[0, 29]


def test_errors_carry_the_cli_text():
    with pytest.raises(sylva.Error, match=r"^missing\.png: "):
        sylva.read_image(["missing.png"], "rgb")
    with pytest.raises(sylva.Error, match="index"):
        sylva.detector("index:nope")
    img = sylva.MultispectralImage.from_arrays(red=np.ones((3, 3)))
    with pytest.raises(sylva.Error, match="nir"):
        sylva.index(img, "ndvi")
    with pytest.raises(sylva.Error):
        sylva.MultispectralImage.from_arrays(red=np.ones((3, 3)), nir=np.ones((4, 3)))


def _cli_and_python_masks(tmp_path, files, layout, spec):
    out = tmp_path / "cli"
    run_cli("detect", "vegetation", "--input", *files, "--layout", layout, "--method", spec, "--out", out, "-q")
    (mask_file,) = out.glob("*_mask.png")  # one input image, one mask (its id drops the slot suffix)
    cli_mask = sylva.imread(mask_file)
    py_mask = sylva.detector(spec).detect(sylva.read_image(files, layout))["mask"]
    return cli_mask, py_mask


def test_detect_is_bit_identical_to_the_cli_on_a_synthetic_scene(tmp_path):
    run_cli("synth", "--count", "1", "--seed", "3", "--out", tmp_path / "scene", "-q")
    files = [tmp_path / "scene" / "good_001_rgb.png", tmp_path / "scene" / "good_001_nir.png"]
    for spec in ("index:ndvi@0.3", "spreading"):
        cli_mask, py_mask = _cli_and_python_masks(tmp_path / spec.replace(":", "_"), files, "rgb+nir", spec)
        assert py_mask.dtype == np.uint8 and py_mask.shape == cli_mask.shape
        assert np.array_equal(py_mask, cli_mask), spec


@pytest.mark.skipif(not CWFID.is_dir(), reason="../shared/data/cwfid is missing")
def test_spreading_on_cwfid_is_bit_identical_to_the_cli(tmp_path):
    files = [CWFID / "images" / "002_image.png"]
    spec = "spreading@params=data/params/spreading_cwfid.json"
    cli_mask, py_mask = _cli_and_python_masks(tmp_path, files, "cwfid", spec)
    assert np.array_equal(py_mask, cli_mask)
    assert 0.02 < (py_mask > 0).mean() < 0.5  # a real field image: some, not all, vegetation


def _write_oakland(path, seed):
    """Ground plane, two poles and a foliage blob (the CLI tests' tiny Oakland file)."""
    rng = random.Random(seed)
    lines = ["#File format: x y z label_id confidence"]
    for i in range(80):
        for j in range(80):
            lines.append(f"{-2 + 0.05 * i + rng.gauss(0, 0.004)} {-2 + 0.05 * j} {rng.gauss(0, 0.004)} 1202 2")
    for px in (1.0, -1.0):
        for k in range(5, 150):
            lines.append(f"{px + rng.gauss(0, 0.004)} {1.0 + rng.gauss(0, 0.004)} {0.02 * k} 1103 2")
    for _ in range(2500):
        lines.append(f"{-1.5 + rng.random()} {-1.5 + rng.random()} {1.5 + rng.random()} 1300 2")
    path.write_text("\n".join(lines) + "\n")


def test_structure_classifier_matches_the_cli(tmp_path):
    oak = tmp_path / "oak"
    oak.mkdir()
    _write_oakland(oak / "a.xyz_label_conf", 1)
    _write_oakland(oak / "b.xyz_label_conf", 2)
    run_cli("train", "structure", "--dataset", f"oakland:{oak}", "--samples-per-class", "500", "--trees", "8",
            "--out", tmp_path / "model", "-q")
    run_cli("classify", "cloud", "--method", "structure", "--model", tmp_path / "model", "--input",
            oak / "a.xyz_label_conf", "--out", tmp_path / "classes", "-q")
    model = sylva.StructureClassifier.load(tmp_path / "model")
    assert model.method == "structure"
    points = sylva.read_cloud(oak / "a.xyz_label_conf")
    assert points.shape == (80 * 80 + 2 * 145 + 2500, 4)
    labels = model.classify(points)
    cli = sylva.read_labels(tmp_path / "classes" / "a.label").astype(np.int64)
    cli[cli == 65535] = -1
    assert np.array_equal(labels, cli)
    # And it is right on the obvious parts: the ground plane is one class, the foliage another.
    names = model.classes
    ground = labels[: 80 * 80]
    assert names[np.bincount(ground[ground >= 0]).argmax()] == "surface"
    foliage = labels[-2500:]
    assert names[np.bincount(foliage[foliage >= 0]).argmax()] == "scatter"
    report = json.loads((tmp_path / "classes" / "report.json").read_text())
    assert report["classes"] == names


@pytest.mark.skipif(not Path("../shared/data/rellis3d-example").is_dir(), reason="../shared/data/rellis3d-example is missing")
def test_a_shipped_model_by_name_classifies_like_the_cli(tmp_path):
    scan = Path("../shared/data/rellis3d-example/000104.bin")
    run_cli("classify", "cloud", "--method", "structure", "--model", "oakland-structure", "--input", scan,
            "--out", tmp_path / "c", "--no-ply", "-q")
    model = sylva.StructureClassifier.load("oakland-structure")
    assert model.classes == ["scatter", "linear", "surface"]
    labels = model.classify(sylva.read_cloud(scan))
    cli = sylva.read_labels(tmp_path / "c" / "000104.label").astype(np.int64)
    cli[cli == 65535] = -1
    assert np.array_equal(labels, cli)
    assert (labels == -1).sum() == 53364  # the scan's "no return" points


def test_synth_scene_equals_the_cli_and_its_calibration_projects_points_onto_their_class(tmp_path):
    scene = sylva.synth_scene("corn-field", seed=5, size=(160, 120))
    run_cli("synth", "scene", "--preset", "corn-field", "--seed", "5", "--size", "160x120",
            "--out", tmp_path / "cli", "-q")
    cli = tmp_path / "cli"
    assert np.array_equal(scene["vegetation"], sylva.imread(cli / "camera_0000_truth.png"))
    assert np.array_equal(scene["image"].band("red"), sylva.imread(cli / "camera_0000_rgb.png")[..., 2])
    assert np.array_equal(scene["points"], sylva.read_cloud(cli / "lidar_0000.bin"))
    assert np.array_equal(scene["point_classes"], sylva.read_labels(cli / "lidar_0000.label") & 0xFFFF)
    # Points seen by the camera land on pixels of their own class (the rig is right, and the
    # camera and lidar see the same scene); occlusion edges and depth-buffer ties make a few miss.
    xyz1 = np.c_[scene["points"][:, :3], np.ones(len(scene["points"]))]
    cam = (scene["lidar_to_camera"] @ xyz1.T)[:3]
    ahead = cam[2] > 0.5
    uvw = scene["camera_matrix"] @ cam[:, ahead]
    u, v = np.floor(uvw[0] / uvw[2]).astype(int), np.floor(uvw[1] / uvw[2]).astype(int)
    inside = (u >= 0) & (u < 160) & (v >= 0) & (v < 120)
    assert inside.sum() > 500
    agree = scene["classes"][v[inside], u[inside]] == scene["point_classes"][ahead][inside]
    assert agree.mean() > 0.8, agree.mean()
    assert scene["class_names"][4] == "grass"


def test_synth_scene_with_one_sensor_and_its_errors():
    lidar_only = sylva.synth_scene("campus", seed=2, sensors="lidar", size=(64, 48))
    assert "image" not in lidar_only and "camera_matrix" not in lidar_only
    assert lidar_only["points"].shape[1] == 4 and len(lidar_only["points"]) == len(lidar_only["point_classes"])
    with pytest.raises(sylva.Error, match="no-such-preset"):
        sylva.synth_scene("no-such-preset")
    with pytest.raises(sylva.Error, match="size"):
        sylva.synth_scene(size=(0, 10))


def test_fusion_classifier_on_arrays_matches_the_cli(tmp_path):
    sims = tmp_path / "sims"
    run_cli("synth", "scene", "--preset", "corn-field", "--seed", "21", "--size", "160x120",
            "--out", sims / "corn-field_21", "-q")
    run_cli("train", "fusion", "--dataset", f"sim:{sims}", "--split", "all", "--out", tmp_path / "m.json", "-q")
    run_cli("detect", "vegetation", "--method", "fusion", "--model", tmp_path / "m.json",
            "--dataset", f"sim:{sims}", "--out", tmp_path / "cli", "-q")
    scene = sylva.synth_scene("corn-field", seed=21, size=(160, 120))
    model = sylva.FusionClassifier.load(tmp_path / "m.json")
    result = model.classify(scene["image"], scene["points"], scene["camera_matrix"], scene["lidar_to_camera"])
    cli_mask = tmp_path / "cli" / "corn-field_21" / "0000_mask.png"
    assert np.array_equal(result["mask"], sylva.imread(cli_mask))
    assert result["known"].any() and len(result["point_labels"]) == len(scene["points"])
    with pytest.raises(sylva.Error, match="camera_matrix"):
        model.classify(scene["image"], scene["points"], np.eye(2), scene["lidar_to_camera"])


def test_frame_dataset_gives_the_frames_synth_scene_gives(tmp_path):
    run_cli("synth", "scene", "--preset", "campus", "--seed", "4", "--size", "96x72", "--frames", "2",
            "--out", tmp_path / "run", "-q")
    frames = sylva.FrameDataset(f"sim:{tmp_path / 'run'}")
    assert len(frames) == 2 and frames.kind == "sim" and len(frames.ids) == 2
    first, direct = frames[0], sylva.synth_scene("campus", seed=4, size=(96, 72))
    for key in ("vegetation", "classes", "points", "point_classes", "camera_matrix", "lidar_to_camera"):
        assert np.array_equal(first[key], direct[key]), key
    assert frames[-1]["id"] == frames.ids[1]
    with pytest.raises(IndexError):
        frames[2]
    with pytest.raises(sylva.Error, match="missing"):
        sylva.FrameDataset(f"sim:{tmp_path / 'missing'}")


SEMANTICKITTI = Path("../shared/data/semantickitti-mini")


@pytest.mark.skipif(not SEMANTICKITTI.is_dir(), reason="../shared/data/semantickitti-mini is missing")
def test_frame_dataset_reads_semantickitti_with_its_calibration():
    frames = sylva.FrameDataset(f"semantickitti:{SEMANTICKITTI}")
    f = frames[0]
    assert f["points"].shape[1] == 4 and len(f["point_classes"]) == len(f["points"])
    assert f["point_class_names"][70] == "vegetation"
    # Points in front of the camera project into the image for a good share of the scan.
    xyz1 = np.c_[f["points"][:, :3], np.ones(len(f["points"]))]
    cam = (f["lidar_to_camera"] @ xyz1.T)[:3]
    uvw = f["camera_matrix"] @ cam[:, cam[2] > 1]
    rows, cols = f["image"].shape
    u, v = uvw[0] / uvw[2], uvw[1] / uvw[2]
    inside = (u >= 0) & (u < cols) & (v >= 0) & (v < rows)
    assert inside.mean() > 0.3, inside.mean()
