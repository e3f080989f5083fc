"""The session's scene cache: a loop of optical-only changes builds the scene once, and a
geometry change builds it again."""

import sylva


def test_a_thousand_point_optical_loop_builds_the_scene_once(optical):
    exp = sylva.Experiment.from_yaml(optical)
    s = sylva.Session("cpu", threads=1)
    values = []
    for i in range(1000):
        exp["materials.leaf.optics.nir.reflectance"] = 0.30 + 0.0002 * i
        r = s.run(exp)
        values.append(r.summary.value.iloc[1])
    cache = r.metadata["cache"]
    assert cache == {"scene_built": False, "scene_builds": 1, "renders": 1000,
                     "accel_builds": 1}
    assert s.counts() == {"scene_builds": 1, "renders": 1000, "accel_builds": 1}
    # The leaves' NIR reflectance took effect (1 spp: the values are noisy, not monotonic).
    assert len(set(values)) > 100
    # A point equals a fresh session's run of the same experiment.
    fresh = sylva.Session("cpu", threads=1).run(exp)
    assert fresh.metadata["cache"]["scene_builds"] == 1
    assert fresh.summary.equals(r.summary)


def test_a_geometry_change_builds_the_scene_again(optical):
    exp = sylva.Experiment.from_yaml(optical)
    s = sylva.Session("cpu", threads=1)
    assert s.run(exp).metadata["cache"]["scene_built"] is True
    exp["illumination.sun.zenith"] = 40
    assert s.run(exp).metadata["cache"]["scene_built"] is False
    exp["scene.objects[0].leaf_cloud.lai"] = 2
    md = s.run(exp).metadata
    assert md["cache"]["scene_built"] is True
    assert md["cache"]["scene_builds"] == 2
    assert md["cache"]["accel_builds"] == 2
