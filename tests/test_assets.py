"""The shipped URDFs are exactly what tools/gen_urdf.py generates from the robot specs."""

import importlib.util
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]


def _generator():
    spec = importlib.util.spec_from_file_location("gen_urdf", REPO / "tools" / "gen_urdf.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("robot", ["lab_ddmr", "power_wheelchair"])
def test_regenerating_the_urdfs_reproduces_assets_byte_for_byte(robot, tmp_path):
    _generator().main(tmp_path)
    assert (tmp_path / f"{robot}.urdf").read_bytes() == (
        REPO / "assets" / f"{robot}.urdf"
    ).read_bytes()
