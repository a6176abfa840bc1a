# This file is part of volbake; see vb.h for version/license details
"""The checks tests/cli/engines/threejs*.sh share on the out.json of
tests/tools/threejs_render.mjs (differences in 1/255 per channel over the object)."""
import json

TORUS, BLOB = 1.0, 2.5  # mean bounds; the torus's max is 4


def load(path, width):
    """The results by name, printed one a line; every upload and draw went without a GL
    error and the page logged nothing but the favicon's 404."""
    o = json.load(open(path))
    r = {x["name"]: x for x in o["results"]}
    for name, x in r.items():
        line = "%-*s mean %7.3f  max %3d  (1/255; %d pixels, %d without a tangent" % (
            width, name, x["mean"], x["max"], x["pixels"], x["flagged"])
        if "meanCovered" in x:
            line += "; mean %.3f over the rest" % x["meanCovered"]
        print(line + ")")
    assert all(x["glError"] == 0 for x in r.values()), [(n, x["glError"]) for n, x in r.items()]
    bad = [m for m in o["console"] if "404" not in m]  # the page asks for a favicon
    assert not bad, bad
    return o, r


def bounds(r, controls_may_have_holes=False):
    """Every case within its bound (torus or blob, by its name); a negative control ("control"
    in its name) at least 5x past it, so that the check tells a wrong frame or layout apart."""
    for name, x in r.items():
        assert x["pixels"] > 5000, (name, x)
        assert controls_may_have_holes and "control" in name or x["flagged"] == 0, (name, x)
        bound = TORUS if name.startswith("torus") else BLOB
        if "control" in name:
            assert x["mean"] >= 5 * bound, (name, x)
        elif name.startswith("torus"):
            assert x["mean"] <= TORUS and x["max"] <= 4, (name, x)
        else:
            assert x["mean"] <= BLOB, (name, x)


def renderer(o, timing):
    print("renderer: %s; %s" % (o["info"]["version"], timing))
