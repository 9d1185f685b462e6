"""Shared fixtures: scenes built from the paper's defaults with a few fields changed."""
import pytest

from continuum.scene import from_dict


def make_scene(**sections):
    """A validated Scene from {section: {key: value}} on top of the paper's defaults."""
    return from_dict(sections, name="test")


@pytest.fixture
def scene_factory():
    return make_scene
