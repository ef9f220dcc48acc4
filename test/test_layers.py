#!/usr/bin/python3
"""scripts/layers on trees of its own: an include down the layers passes; one up the layers, or a core directory
that is no layer, fails naming the file (a checker that compared layer names alphabetically, or looked at src/ only,
passes one of these)."""
from script_trees import tree, run as run_script


def run(root):
    return run_script("layers", root)


def main():
    down = tree({"src/core/physics/a.cpp": '#include "garment_prediction/core/mesh/b.h"\n',
                 "include/garment_prediction/core/runtime/c.h": '#include "garment_prediction/core/learn/d.h"\n'})
    r = run(down)
    assert r.returncode == 0, r.stdout
    up = tree({"include/garment_prediction/core/garment/s.h": '#include "garment_prediction/core/learn/p.h"\n'})
    r = run(up)
    assert r.returncode == 1 and "core/garment/s.h:1: garment includes learn" in r.stdout, r.stdout
    # "body" < "mesh" alphabetically, but body is above mesh.
    order = tree({"src/core/mesh/m.cpp": '#include "garment_prediction/core/body/x.h"\n'})
    r = run(order)
    assert r.returncode == 1 and "mesh includes body" in r.stdout, r.stdout
    stray = tree({"src/core/tools/t.cpp": "\n"})
    r = run(stray)
    assert r.returncode == 1 and "not one of the layers" in r.stdout, r.stdout
    print("test_layers: 4 cases ok")


if __name__ == "__main__":
    main()
