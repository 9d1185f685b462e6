"""Bad [continuum] input ends with one line naming the key (no dolfinx needed)."""
import pytest

from continuum.scene import SceneError, from_dict


@pytest.mark.parametrize("key,value,fragment", [
    ("friction_rule", "bogus", "[continuum] friction_rule = 'bogus'"),
    ("penalty", -1.0, "[continuum] penalty = -1.0"),
    ("element_order", 3, "[continuum] element_order = 3"),
    ("slide_distance", "1 s", "[continuum] slide_distance"),
    ("nonsense", 1, "[continuum] nonsense: unknown key"),
])
def test_bad_continuum_key_is_one_line(key, value, fragment):
    with pytest.raises(SceneError) as exc:
        from_dict({"continuum": {key: value}})
    msg = str(exc.value)
    assert fragment in msg and "\n" not in msg


def test_defaults_are_the_documented_choices():
    c = from_dict({}).continuum
    assert (c.element_order, c.modulus, c.penalty, c.friction_rule) == (2, "composite", 100.0, "pointwise")
