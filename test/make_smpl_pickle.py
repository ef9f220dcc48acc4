#!/usr/bin/env python3
"""Writes a small model pickle with the layout of the official SMPL files (a Python 2 era dict holding numpy
arrays, chumpy arrays and a scipy csc J_regressor) without needing chumpy or scipy, plus the expected dense
arrays as HDF5 for the converter test.

    make_smpl_pickle.py model.pkl expected.h5
"""
import pickle
import sys
import types

import h5py
import numpy as np

# Modules and classes with the names SMPL's pickles reference.
chumpy = types.ModuleType("chumpy")
chumpy_ch = types.ModuleType("chumpy.ch")
scipy = types.ModuleType("scipy")
scipy_sparse = types.ModuleType("scipy.sparse")
scipy_csc = types.ModuleType("scipy.sparse.csc")


class Ch(object):
    pass


class csc_matrix(object):
    pass


Ch.__module__ = "chumpy.ch"
csc_matrix.__module__ = "scipy.sparse.csc"
chumpy_ch.Ch = Ch
scipy_csc.csc_matrix = csc_matrix
for name, mod in [("chumpy", chumpy), ("chumpy.ch", chumpy_ch), ("scipy", scipy), ("scipy.sparse", scipy_sparse),
                  ("scipy.sparse.csc", scipy_csc)]:
    sys.modules[name] = mod


def ch(a):
    c = Ch()
    c.__dict__.update({"x": a, "_dirty_vars": set()})
    return c


def csc(dense):
    m = csc_matrix()
    data, indices, indptr = [], [], [0]
    for col in range(dense.shape[1]):
        rows = np.nonzero(dense[:, col])[0]
        data.extend(dense[rows, col])
        indices.extend(rows)
        indptr.append(len(data))
    m.__dict__.update({"data": np.array(data), "indices": np.array(indices, dtype=np.int32),
                       "indptr": np.array(indptr, dtype=np.int32), "_shape": dense.shape, "format": "csc",
                       "maxprint": 50})
    return m


def main():
    rng = np.random.RandomState(7)
    V = 40
    v_template = rng.uniform(-1, 1, (V, 3))
    f = np.array([[i, i + 1, i + 2] for i in range(V - 2)], dtype=np.uint32)
    weights = np.zeros((V, 24))
    for i in range(V):
        joints = rng.choice(24, 4, replace=False)
        weights[i, joints] = rng.uniform(0.1, 1.0, 4)
    weights /= weights.sum(axis=1, keepdims=True)
    J_regressor = np.zeros((24, V))
    for j in range(24):
        J_regressor[j, rng.choice(V, 3, replace=False)] = 1.0 / 3
    posedirs = rng.uniform(-0.01, 0.01, (V, 3, 207))
    shapedirs = rng.uniform(-0.02, 0.02, (V, 3, 300))  # newer SMPL files have 300 shape directions
    parents = np.array([4294967295, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21],
                       dtype=np.int64)
    kintree = np.stack([parents, np.arange(24)])
    model = {"v_template": ch(v_template), "f": f, "J_regressor": csc(J_regressor), "weights": ch(weights),
             "posedirs": ch(posedirs), "shapedirs": ch(shapedirs), "kintree_table": kintree,
             "J": ch(J_regressor.dot(v_template)), "bs_type": "lrotmin", "bs_style": "lbs"}
    with open(sys.argv[1], "wb") as out:
        pickle.dump(model, out, protocol=2)
    with h5py.File(sys.argv[2], "w", libver=("v108", "latest")) as h5:
        h5["v_template"] = v_template
        h5["f"] = f.astype(np.int32)
        h5["J_regressor"] = J_regressor
        h5["weights"] = weights
        h5["posedirs"] = posedirs
        h5["shapedirs"] = shapedirs[:, :, :10]


if __name__ == "__main__":
    main()
